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
  /// The share of the viewport left free on every side when framing: the
  /// model fills the rest, whatever the direction it is seen from.
  static constexpr float kFrameMargin = 0.06f;

  /// Looks along -z at the bounding box of V (a loose fit: the bounding sphere).
  void reset(const Eigen::MatrixXd& V);
  /// Keeps the viewing direction and moves the target and distance so that
  /// V's projection fills a viewport of this aspect (width / height), less
  /// `margin` of the viewport on every side, centred.
  void frame(const Eigen::MatrixXd& V, float aspect, float margin = kFrameMargin);
  /// For a turntable of `directions` views, one turn of 2 pi / directions
  /// each from the current one: the target at V's bounding-box centre (the
  /// turn's axis) and the one distance at which every view fits the viewport.
  void frame_turntable(const Eigen::MatrixXd& V, float aspect, int directions, float margin = kFrameMargin);
  void orbit(float dx, float dy);  ///< pixels of mouse motion
  void pan(float dx, float dy, float viewport_height);
  void zoom(float wheel_steps);
  /// Turntable: yaw by the given angle in radians.
  void turn(float radians) { yaw_ += radians; }
  void set_yaw_pitch(float yaw, float pitch) { yaw_ = yaw; pitch_ = pitch; }
  void set_pitch(float pitch) { pitch_ = std::clamp(pitch, -1.55f, 1.55f); }
  /// Orbits to look along `view` (unit, from the eye into the scene).
  void look_along(const Eigen::Vector3d& view);
  /// The model's vertical (a scene's "up"; +y unless said): the orbit turns
  /// about it and keeps it up on the screen. With yaw and pitch 0 the eye is
  /// on +z for +y up (looking along -z), on -y for +z up (Blender's front).
  void set_up(const Eigen::Vector3d& up);

  /// The model-view and projection for a viewport of the given aspect.
  [[nodiscard]] glm::mat4 model_view() const;
  [[nodiscard]] glm::mat4 projection(float aspect) const;

  /// Matrices that reproduce the affine camera: pixel (x, y) of a photo of
  /// width x height maps to the viewport's normalised coordinates, depth
  /// along the viewing direction spans V's extent.
  static void photo_matrices(const core::AffineCamera& camera, double width, double height, const Eigen::MatrixXd& V,
                             glm::mat4& model_view, glm::mat4& projection);

  [[nodiscard]] glm::vec3 eye() const;
  [[nodiscard]] float yaw() const { return yaw_; }
  [[nodiscard]] float pitch() const { return pitch_; }

  /// The vertical field of view, radians.
  static constexpr float kFieldOfView = 0.785398163f; // 45 degrees

private:
  /// The least distance from the target at which V fits the viewport, margin included.
  [[nodiscard]] float fitting_distance(const Eigen::MatrixXd& V, float aspect, float margin) const;

  /// The orbit's frame: the eye is at sin(yaw) cos(pitch) side + sin(pitch) up + cos(yaw) cos(pitch) front.
  struct Frame {
    Eigen::Vector3d side = Eigen::Vector3d::UnitX(), up = Eigen::Vector3d::UnitY(), front = Eigen::Vector3d::UnitZ();
  };
  Frame frame_;
  [[nodiscard]] Eigen::Vector3d toward_eye() const;

  glm::vec3 target_{0.0f};
  float distance_ = 3.0f, radius_ = 1.0f;
  float yaw_ = 0.0f, pitch_ = 0.0f;
};

} // namespace morphotex::app
