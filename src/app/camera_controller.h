#pragma once

#include "core/cameras.h"

#include <Eigen/Core>
#include <glm/glm.hpp>

#include <algorithm>

namespace morphotex::app {

/// Orbit / pan / zoom around a target (MeshLab and Polyscope style), or the
/// photo's own affine camera ("view from the global camera").
class CameraController {
public:
  /// Frames the bounding box of V, looking along -z.
  void reset(const Eigen::MatrixXd& V);
  void orbit(float dx, float dy);  ///< pixels of mouse motion
  void pan(float dx, float dy, float viewport_height);
  void zoom(float wheel_steps);
  /// Turntable: yaw by the given angle in radians.
  void turn(float radians) { yaw_ += radians; }
  void set_yaw_pitch(float yaw, float pitch) { yaw_ = yaw; pitch_ = pitch; }
  void set_pitch(float pitch) { pitch_ = std::clamp(pitch, -1.55f, 1.55f); }
  /// Orbits to look along `view` (unit, from the eye into the scene), world y up.
  void look_along(const Eigen::Vector3d& view);

  /// The model-view and projection for a viewport of the given aspect.
  [[nodiscard]] glm::mat4 model_view() const;
  [[nodiscard]] glm::mat4 projection(float aspect) const;

  /// Matrices that reproduce the affine camera: pixel (x, y) of a photo of
  /// width x height maps to the viewport's normalised coordinates, depth
  /// along the viewing direction spans V's extent.
  static void photo_matrices(const core::AffineCamera& camera, double width, double height, const Eigen::MatrixXd& V,
                             glm::mat4& model_view, glm::mat4& projection);

  [[nodiscard]] glm::vec3 eye() const;

private:
  glm::vec3 target_{0.0f};
  float distance_ = 3.0f, radius_ = 1.0f;
  float yaw_ = 0.0f, pitch_ = 0.0f;
};

} // namespace morphotex::app
