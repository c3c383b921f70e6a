#include "app/camera_controller.h"

#include <Eigen/Dense>
#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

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

namespace {

/// The orbit camera's axes: `toward` from the target to the eye, `right` and `up` on the screen.
struct ViewAxes {
  Eigen::Vector3d right, up, toward;
};

/// As glm::lookAt with `up` the world's vertical.
ViewAxes view_axes(const Eigen::Vector3d& toward, const Eigen::Vector3d& up) {
  ViewAxes a;
  a.toward = toward;
  a.right = up.cross(a.toward).normalized();
  a.up = a.toward.cross(a.right);
  return a;
}

} // namespace

void CameraController::set_up(const Eigen::Vector3d& up) {
  if (!(up.norm() > 0) || !up.allFinite()) return;
  Frame f;
  f.up = up.normalized();
  // The front: +z, or -y where the vertical is near z (Blender's front view).
  const Eigen::Vector3d preferred = std::abs(f.up.z()) > 0.9 ? Eigen::Vector3d(0, -1, 0) : Eigen::Vector3d(0, 0, 1);
  f.front = (preferred - preferred.dot(f.up) * f.up).normalized();
  f.side = f.up.cross(f.front); // side x up = front: right-handed, as x, y, z
  frame_ = f;
}

Eigen::Vector3d CameraController::toward_eye() const {
  return std::sin(yaw_) * std::cos(pitch_) * frame_.side + std::sin(pitch_) * frame_.up +
         std::cos(yaw_) * std::cos(pitch_) * frame_.front;
}

float CameraController::fitting_distance(const Eigen::MatrixXd& V, float aspect, float margin) const {
  const ViewAxes axes = view_axes(toward_eye(), frame_.up);
  const double fill = std::max(0.05, 1.0 - 2.0 * margin);
  const double ty = std::tan(kFieldOfView / 2) * fill, tx = ty * std::max(1e-3f, aspect);
  const Eigen::Vector3d target(target_.x, target_.y, target_.z);
  // A point at (x, y) on the screen axes and z toward the eye is inside when
  // |x| <= tx (d - z) and |y| <= ty (d - z), d the eye's distance to the target.
  double d = 0, nearest = -1e300;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const Eigen::Vector3d p = V.row(i).transpose() - target;
    const double x = p.dot(axes.right), y = p.dot(axes.up), z = p.dot(axes.toward);
    d = std::max(d, std::max(std::abs(x) / tx, std::abs(y) / ty) + z);
    nearest = std::max(nearest, z);
  }
  return static_cast<float>(std::max(d, nearest + 0.05 * radius_)); // the eye stays outside the model
}

void CameraController::frame(const Eigen::MatrixXd& V, float aspect, float margin) {
  if (V.rows() == 0) return;
  const ViewAxes axes = view_axes(toward_eye(), frame_.up);
  const double fill = std::max(0.05, 1.0 - 2.0 * margin);
  const double ty = std::tan(kFieldOfView / 2) * fill, tx = ty * std::max(1e-3f, aspect);
  // In the view's axes about the bounding-box centre O: with the eye at
  // O + a right + c up + e toward, a point (x, y, z) is inside when
  // |x - a| <= tx (e - z) and |y - c| <= ty (e - z).
  const Eigen::RowVector3d mid = 0.5 * (V.colwise().minCoeff() + V.colwise().maxCoeff());
  Eigen::Matrix3d basis;
  basis << axes.right, axes.up, axes.toward;
  const Eigen::MatrixXd P = (V.rowwise() - mid) * basis;
  const Eigen::ArrayXd x = P.col(0), y = P.col(1), z = P.col(2);
  // Both sides of an axis touch at e = (A + B) / 2t, with A = max(x + t z) and
  // B = max(-x + t z): the distance is exact, found in one pass.
  const double e = std::max({((x + tx * z).maxCoeff() + (-x + tx * z).maxCoeff()) / (2 * tx),
                             ((y + ty * z).maxCoeff() + (-y + ty * z).maxCoeff()) / (2 * ty),
                             z.maxCoeff() + 0.05 * radius_});
  // Centred in projection: the offset at which the projected extremes are
  // opposite, by bisection (their sum falls as the offset grows).
  const Eigen::ArrayXd inverse_depth = 1.0 / (e - z);
  const double span = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  const auto centred_offset = [&](const Eigen::ArrayXd& u) {
    double lo = -span, hi = span;
    for (int k = 0; k < 40; ++k) {
      const double c = 0.5 * (lo + hi);
      const Eigen::ArrayXd s = (u - c) * inverse_depth;
      (s.maxCoeff() + s.minCoeff() > 0 ? lo : hi) = c;
    }
    return 0.5 * (lo + hi);
  };
  const Eigen::Vector3d target = mid.transpose() + centred_offset(x) * axes.right + centred_offset(y) * axes.up;
  target_ = glm::vec3(target.x(), target.y(), target.z());
  distance_ = static_cast<float>(e);
}

void CameraController::frame_turntable(const Eigen::MatrixXd& V, float aspect, int directions, float margin) {
  if (V.rows() == 0) return;
  const Eigen::RowVector3d mid = 0.5 * (V.colwise().minCoeff() + V.colwise().maxCoeff());
  target_ = glm::vec3(mid.x(), mid.y(), mid.z());
  const float first_yaw = yaw_;
  float d = 0;
  for (int k = 0; k < std::max(1, directions); ++k) {
    yaw_ = first_yaw + static_cast<float>(2 * std::numbers::pi * k / std::max(1, directions));
    d = std::max(d, fitting_distance(V, aspect, margin));
  }
  yaw_ = first_yaw;
  distance_ = d;
}

void CameraController::look_along(const Eigen::Vector3d& view) {
  // The eye's offset (toward_eye) is the opposite of view.
  pitch_ = std::clamp(static_cast<float>(std::asin(std::clamp(-view.dot(frame_.up), -1.0, 1.0))), -1.55f, 1.55f);
  yaw_ = static_cast<float>(std::atan2(-view.dot(frame_.side), -view.dot(frame_.front)));
}

void CameraController::orbit(float dx, float dy) {
  yaw_ -= dx * 0.008f;
  pitch_ = std::clamp(pitch_ - dy * 0.008f, -1.55f, 1.55f);
}

void CameraController::pan(float dx, float dy, float viewport_height) {
  const glm::mat4 view = model_view();
  const glm::vec3 right(view[0][0], view[1][0], view[2][0]);
  const glm::vec3 up(view[0][1], view[1][1], view[2][1]);
  const float scale = 2.0f * distance_ * std::tan(kFieldOfView / 2) / std::max(1.0f, viewport_height);
  target_ -= right * dx * scale - up * dy * scale;
}

void CameraController::zoom(float wheel_steps) {
  distance_ = std::clamp(distance_ * std::pow(0.88f, wheel_steps), 0.05f * radius_, 50.0f * radius_);
}

glm::vec3 CameraController::eye() const {
  const Eigen::Vector3d offset = toward_eye();
  return target_ + distance_ * glm::vec3(offset.x(), offset.y(), offset.z());
}

glm::mat4 CameraController::model_view() const {
  return glm::lookAt(eye(), target_, glm::vec3(frame_.up.x(), frame_.up.y(), frame_.up.z()));
}

glm::mat4 CameraController::projection(float aspect) const {
  return glm::perspective(kFieldOfView, aspect, 0.01f * radius_, distance_ + 10.0f * radius_);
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
