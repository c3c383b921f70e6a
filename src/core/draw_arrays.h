#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <vector>

namespace morphotex::core {

/// A shape's arrays as a renderer uploads them: single precision, row major.
/// Made off the UI thread (the viewer's worker), so that adopting a snapshot
/// converts nothing. An array equal to the one made before it is that same
/// shared vector: an uploader that keeps what it sent skips it (texture only,
/// the positions and normals never change; a converged visibility, the flags).
struct DrawArrays {
  std::shared_ptr<const std::vector<float>> positions; ///< #V x 3
  std::shared_ptr<const std::vector<float>> normals;   ///< #V x 3
  std::shared_ptr<const std::vector<float>> cameras;   ///< #V x 8 packed per-vertex cameras
  std::shared_ptr<const std::vector<std::uint8_t>> textured; ///< #F
  std::shared_ptr<const std::vector<float>> stretch;          ///< #F

  [[nodiscard]] bool empty() const { return !positions; }

  /// From a shape's double arrays, sharing the arrays of `previous` (may be
  /// null) that are equal to the new ones.
  [[nodiscard]] static DrawArrays make(const Eigen::MatrixXd& V, const Eigen::MatrixXd& normals,
                                       const Eigen::MatrixXd& cameras, const std::vector<std::uint8_t>& textured,
                                       const std::vector<float>& stretch, const DrawArrays* previous);
};

/// A photo's face flags for drawing with per-fragment edges: 1 where the face
/// wears the photo, 2 where it is free (`free`: no photo textures it) and
/// shares a vertex with one that does, so that the photo may reach into it
/// per fragment up to where the photo stops seeing the surface; 0 elsewhere.
/// \param wears #F, nonzero where the face wears the photo
/// \param free #F, nonzero where no photo textures the face
[[nodiscard]] std::vector<std::uint8_t> fragment_edge_flags(const Eigen::MatrixXi& F,
                                                            const std::vector<std::uint8_t>& wears,
                                                            const std::vector<std::uint8_t>& free);

} // namespace morphotex::core
