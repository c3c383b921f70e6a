#pragma once

#include "core/mesh.h"
#include "core/surface_point.h"

#include <Eigen/Core>

#include <cstdint>
#include <utility>
#include <vector>

namespace morphotex::core {

/// A mirror plane: the points x with normal . x = offset.
struct SymmetryPlane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitX(); ///< unit length
  double offset = 0;

  [[nodiscard]] Eigen::Vector3d reflect(const Eigen::Vector3d& x) const {
    return x - 2 * (normal.dot(x) - offset) * normal;
  }
};

/// How well a plane maps a mesh onto itself.
struct Symmetry {
  SymmetryPlane plane;
  /// Root mean square distance from each vertex's reflection to the surface,
  /// weighted by vertex area, in bounding-box diagonals.
  double rms = 0;
  /// Share of the surface area whose reflection lies within kMirrorReach of the surface.
  double matched = 0;
};

/// A reflection that lands farther than this from the surface (in
/// bounding-box diagonals) has no symmetric point there: the pose differs
/// from its mirror image at that point (a raised leg, a turned head).
inline constexpr double kMirrorReach = 0.01;

/// Closest points on a triangle mesh's surface, through a k-d tree of its
/// vertices and the faces around the nearest few.
class SurfaceLocator {
public:
  explicit SurfaceLocator(const Mesh& mesh);

  struct Hit {
    int face = -1;
    Eigen::Vector3d bary = Eigen::Vector3d(1, 0, 0); ///< on the face's vertices in order
    double distance = 0;
  };
  [[nodiscard]] Hit closest(const Eigen::Vector3d& x) const;
  [[nodiscard]] int nearest_vertex(const Eigen::Vector3d& x) const;
  [[nodiscard]] double diagonal() const { return diagonal_; }

private:
  void build(int lo, int hi);
  void nearest(const Eigen::Vector3d& x, int lo, int hi, int k, std::vector<std::pair<double, int>>& best) const;

  Eigen::MatrixXd V_;
  Eigen::MatrixXi F_;
  std::vector<int> order_;         ///< vertices, arranged as an implicit k-d tree
  std::vector<std::int8_t> axis_;  ///< split axis of the node at each position
  std::vector<int> faces_start_, faces_; ///< faces around each vertex (CSR)
  double diagonal_ = 1;
};

/// Finds the mesh's mirror symmetry: planes through the area centroid normal
/// to each principal axis, each refined by ICP over vertex pairs (a vertex and
/// the surface point nearest its reflection, the farthest quarter of pairs
/// left out), and the one that maps the surface best kept.
[[nodiscard]] Symmetry detect_symmetry(const Mesh& mesh);

/// The plane near `guess` that maps the mesh onto itself best: `guess`
/// refined by the same ICP (for a plane known roughly, a side view's direction).
[[nodiscard]] Symmetry refine_symmetry(const Mesh& mesh, const SymmetryPlane& guess);

/// How well `plane` maps the mesh onto itself (Symmetry::rms, matched).
[[nodiscard]] Symmetry measure_symmetry(const Mesh& mesh, const SymmetryPlane& plane);

/// The surface point symmetric to `point` across `plane`: the surface point
/// nearest its reflection. `distance` receives how far that is from the
/// reflection (in mesh units), which says whether the pose is symmetric there.
[[nodiscard]] SurfacePoint mirror_point(const Mesh& mesh, const SurfaceLocator& locator, const SymmetryPlane& plane,
                                        const SurfacePoint& point, double* distance = nullptr, int* face = nullptr);

/// A point's mirror image on a mesh whose pose need not be symmetric
/// everywhere (a raised leg, a turned head): where the reflection of a
/// point lands on the surface it is the nearest surface point (extrinsic);
/// elsewhere it is the point whose geodesic distances to the mirror images of
/// anchors match the point's own distances to the anchors (intrinsic: anchors
/// are spread over the part of the surface that the reflection does map).
class MirrorMap {
public:
  MirrorMap(const Mesh& mesh, const SymmetryPlane& plane);

  struct Image {
    SurfacePoint point; ///< on `face`, its barycentric weights in the face's vertex order
    int face = -1;
    bool intrinsic = false; ///< found by the geodesic distances, not the reflection
    /// How far the reflection lands from the surface, in bounding-box diagonals.
    double reflection_gap = 0;
  };
  [[nodiscard]] Image operator()(const SurfacePoint& point) const;
  /// The intrinsic image alone, wherever the point is (for measuring it
  /// against the extrinsic one where both exist).
  [[nodiscard]] SurfacePoint intrinsic_image(const SurfacePoint& point, int* face = nullptr) const;
  [[nodiscard]] int anchor_count() const { return static_cast<int>(anchors_.size()); }

private:
  Mesh mesh_;
  SymmetryPlane plane_;
  SurfaceLocator locator_;
  std::vector<int> anchors_;
  /// #V by 2 * anchors: geodesic distances from each anchor, then from each anchor's mirror image.
  Eigen::MatrixXd distances_;
  std::vector<int> faces_start_, faces_; ///< faces around each vertex (CSR)
};

} // namespace morphotex::core
