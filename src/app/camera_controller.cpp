#include "app/camera_controller.h"

#include <Eigen/Dense>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>

namespace morphotex::app {

void CameraController::reset(const Eigen::MatrixXd& V) {
  const Eigen::RowVector3d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
  const Eigen::RowVector3d mid = 0.5 * (lo + hi);
  target_ = glm::vec3(mid.x(), mid.y(), mid.z());
  radius_ = static_cast<float>(std::max(1e-6, 0.5 * (hi - lo).norm()));
  distance_ = 2.6f * radius_;
  yaw_ = 0.0f;
  pitch_ = 0.0f;
}

void CameraController::look_along(const Eigen::Vector3d& view) {
  // eye() puts the eye at offset (sin yaw cos pitch, sin pitch, cos yaw cos pitch): the opposite of view.
  pitch_ = std::clamp(static_cast<float>(std::asin(std::clamp(-view.y(), -1.0, 1.0))), -1.55f, 1.55f);
  yaw_ = static_cast<float>(std::atan2(-view.x(), -view.z()));
}

void CameraController::orbit(float dx, float dy) {
  yaw_ -= dx * 0.008f;
  pitch_ = std::clamp(pitch_ - dy * 0.008f, -1.55f, 1.55f);
}

void CameraController::pan(float dx, float dy, float viewport_height) {
  const glm::mat4 view = model_view();
  const glm::vec3 right(view[0][0], view[1][0], view[2][0]);
  const glm::vec3 up(view[0][1], view[1][1], view[2][1]);
  const float scale = 2.0f * distance_ * std::tan(glm::radians(22.5f)) / std::max(1.0f, viewport_height);
  target_ -= right * dx * scale - up * dy * scale;
}

void CameraController::zoom(float wheel_steps) {
  distance_ = std::clamp(distance_ * std::pow(0.88f, wheel_steps), 0.05f * radius_, 50.0f * radius_);
}

glm::vec3 CameraController::eye() const {
  const glm::vec3 offset(std::sin(yaw_) * std::cos(pitch_), std::sin(pitch_), std::cos(yaw_) * std::cos(pitch_));
  return target_ + distance_ * offset;
}

glm::mat4 CameraController::model_view() const { return glm::lookAt(eye(), target_, glm::vec3(0, 1, 0)); }

glm::mat4 CameraController::projection(float aspect) const {
  return glm::perspective(glm::radians(45.0f), aspect, 0.01f * radius_, distance_ + 10.0f * radius_);
}

void CameraController::photo_matrices(const core::AffineCamera& camera, double width, double height,
                                      const Eigen::MatrixXd& V, glm::mat4& model_view, glm::mat4& projection) {
  const Eigen::Vector3d d = camera.view_direction();
  const Eigen::VectorXd depth = V * d;
  const double near_depth = depth.minCoeff(), far_depth = depth.maxCoeff();
  const double span = std::max(1e-9, far_depth - near_depth);
  // Rows: x_ndc = 2 (m0 . v + c0) / W - 1, y_ndc = 1 - 2 (m1 . v + c1) / H,
  // z_ndc from depth in [near - 5%, far + 5%]; w = 1 (orthographic).
  glm::mat4 P(1.0f);
  auto set_row = [&](int r, double a, double b, double c, double t) {
    P[0][r] = static_cast<float>(a);
    P[1][r] = static_cast<float>(b);
    P[2][r] = static_cast<float>(c);
    P[3][r] = static_cast<float>(t);
  };
  set_row(0, 2 * camera.M(0, 0) / width, 2 * camera.M(0, 1) / width, 2 * camera.M(0, 2) / width,
          2 * camera.c(0) / width - 1);
  set_row(1, -2 * camera.M(1, 0) / height, -2 * camera.M(1, 1) / height, -2 * camera.M(1, 2) / height,
          1 - 2 * camera.c(1) / height);
  const double lo = near_depth - 0.05 * span, hi = far_depth + 0.05 * span;
  set_row(2, 2 * d(0) / (hi - lo), 2 * d(1) / (hi - lo), 2 * d(2) / (hi - lo), -(hi + lo) / (hi - lo));
  set_row(3, 0, 0, 0, 1);
  // Lighting happens in "view" space: use a rotation whose z is towards the camera.
  const Eigen::Vector3d right = Eigen::Vector3d(camera.M.row(0)).normalized();
  const Eigen::Vector3d toward = -d;
  const Eigen::Vector3d up = toward.cross(right).normalized();
  glm::mat4 R(1.0f);
  for (int k = 0; k < 3; ++k) {
    R[k][0] = static_cast<float>(right(k));
    R[k][1] = static_cast<float>(up(k));
    R[k][2] = static_cast<float>(toward(k));
  }
  model_view = R;
  projection = P * glm::inverse(R);
}

} // namespace morphotex::app
