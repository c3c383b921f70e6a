#pragma once

#include "core/cameras.h"
#include "core/solver.h"

#include <cstdint>
#include <vector>

namespace morphotex::core {

struct SyntheticSceneOptions {
  int segments = 48;           ///< around the tube
  int rings = 64;              ///< along the tube
  double bend_degrees = 60.0;  ///< how far the photo's pose is bent from the mesh's
  int features = 12;
  double noise_pixels = 0.5;   ///< standard deviation of the feature pixels' noise
  int width = 800, height = 600;
  unsigned seed = 1;
  /// The camera turned further about the vertical axis (a second view of the same pose: 90 sees it from the side).
  double yaw_degrees = 0;
};

/// A scene with a known answer: a straight capsule (the mesh), a photo
/// rendered from the same capsule bent by a known angle under a known
/// scaled-orthographic camera, and features from that projection plus noise.
struct SyntheticScene {
  Problem problem;                  ///< the straight mesh, the photo's size and alpha, the features
  std::vector<std::uint8_t> rgba;   ///< width x height x 4, the rendered photo (alpha = silhouette)
  Eigen::MatrixXd bent;             ///< #V by 3 the true pose
  AffineCamera camera;              ///< the true camera
  Eigen::MatrixXd true_uv;          ///< #V by 2 true photo coordinates of every vertex
  std::vector<std::uint8_t> seen;   ///< #V 1 where the vertex is visible in the photo
};

[[nodiscard]] SyntheticScene make_bent_tube_scene(const SyntheticSceneOptions& options = {});

/// The same for any mesh and a known pose of it (same vertices and faces):
/// the photo is the posed mesh under the known camera, coloured by the rest
/// shape's position; `options` gives the photo's size, the feature count,
/// noise and seed (segments, rings and bend are the tube's own).
[[nodiscard]] SyntheticScene make_posed_scene(Mesh mesh, Eigen::MatrixXd posed, const SyntheticSceneOptions& options);

} // namespace morphotex::core
