#pragma once

#include "core/cameras.h"
#include "core/deformation.h"
#include "core/mesh.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace morphotex::core {

/// The input shape as every term sees it: normalised to a unit bounding-box
/// diagonal about its centre (so that tolerances and weights mean the same
/// on any mesh), with the operators and adjacency built once for the
/// solver's life.
struct ShapeFrame {
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double diag = 1;
  Eigen::MatrixXd V0;            ///< normalised rest shape: (V - centre) / diag
  Eigen::MatrixXi F;
  ShapeOperators operators;
  Eigen::VectorXd mass_fraction; ///< vertex area / total area
  Components components;
  std::vector<Eigen::Vector4i> edges;          ///< v0, v1, face, other face (-1: boundary)
  std::vector<int> neighbours_start, neighbours; ///< each vertex's neighbours (CSR), in the order of `edges`
  std::vector<std::string> warnings;           ///< clamped slivers, vertices of no face

  [[nodiscard]] static ShapeFrame build(const Mesh& mesh);

  [[nodiscard]] Eigen::MatrixXd to_normalised(const Eigen::MatrixXd& V) const;
  [[nodiscard]] Eigen::MatrixXd to_mesh_units(const Eigen::MatrixXd& V) const;
  /// Packed cameras (#V by 8) of normalised units to pixels as cameras of mesh units.
  [[nodiscard]] Eigen::MatrixXd cameras_to_mesh_units(const Eigen::MatrixXd& cameras) const;
  [[nodiscard]] AffineCamera camera_to_mesh_units(const AffineCamera& camera) const;
  [[nodiscard]] AffineCamera camera_from_mesh_units(const AffineCamera& camera) const;
};

} // namespace morphotex::core
