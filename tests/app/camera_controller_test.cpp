#include "app/camera_controller.h"

#include <gtest/gtest.h>

#include <numbers>

using morphotex::app::CameraController;

namespace {

Eigen::MatrixXd unit_box() {
  Eigen::MatrixXd V(2, 3);
  V << -1, -1, -1, 1, 1, 1;
  return V;
}

} // namespace

TEST(CameraController, LookAlongPutsTheEyeOppositeTheViewingDirection) {
  CameraController camera;
  camera.reset(unit_box());
  for (const Eigen::Vector3d& view : {Eigen::Vector3d(0, 0, -1), Eigen::Vector3d(1, -1, 0.5).normalized(),
                                     Eigen::Vector3d(-0.3, 0.2, 0.9).normalized()}) {
    camera.look_along(view);
    const glm::vec3 eye = glm::normalize(camera.eye()); // the target is the box's centre, the origin
    EXPECT_NEAR(eye.x, -view.x(), 1e-5);
    EXPECT_NEAR(eye.y, -view.y(), 1e-5);
    EXPECT_NEAR(eye.z, -view.z(), 1e-5);
  }
  // Turning about the vertical keeps the height of the eye.
  camera.look_along(Eigen::Vector3d(1, -1, 0.5).normalized());
  const float before = camera.eye().y;
  camera.turn(1.0f);
  EXPECT_NEAR(camera.eye().y, before, 1e-5);
}

namespace {

/// The projected extent of V in normalised device coordinates.
struct NdcBounds {
  float x0 = 1e9f, y0 = 1e9f, x1 = -1e9f, y1 = -1e9f;
};

NdcBounds project(const CameraController& camera, const Eigen::MatrixXd& V, float aspect) {
  const glm::mat4 m = camera.projection(aspect) * camera.model_view();
  NdcBounds b;
  for (Eigen::Index i = 0; i < V.rows(); ++i) {
    const glm::vec4 c = m * glm::vec4(V(i, 0), V(i, 1), V(i, 2), 1.0);
    b.x0 = std::min(b.x0, c.x / c.w), b.x1 = std::max(b.x1, c.x / c.w);
    b.y0 = std::min(b.y0, c.y / c.w), b.y1 = std::max(b.y1, c.y / c.w);
  }
  return b;
}

/// A long, thin, off-centre point cloud: a camel's body more than a box.
Eigen::MatrixXd long_body() {
  Eigen::MatrixXd V(200, 3);
  for (int i = 0; i < 200; ++i) {
    const double t = i / 199.0;
    V.row(i) << 3 + 4 * t, 1 + 0.6 * std::sin(7 * t), -2 + 0.4 * std::cos(11 * t);
  }
  return V;
}

} // namespace

TEST(CameraController, FrameFillsTheViewportLessTheMarginFromAnyDirection) {
  const Eigen::MatrixXd V = long_body();
  for (const float aspect : {1.6f, 0.7f})
    for (const float yaw : {0.0f, 0.8f, 1.5708f, 2.5f}) {
      CameraController camera;
      camera.reset(V);
      camera.set_yaw_pitch(yaw, 0.3f);
      camera.frame(V, aspect);
      const NdcBounds b = project(camera, V, aspect);
      const float limit = 1 - 2 * CameraController::kFrameMargin;
      // Inside the margin on every side, touching it on one axis, and centred.
      EXPECT_GE(b.x0, -limit - 1e-3f);
      EXPECT_LE(b.x1, limit + 1e-3f);
      EXPECT_GE(b.y0, -limit - 1e-3f);
      EXPECT_LE(b.y1, limit + 1e-3f);
      EXPECT_NEAR(std::max(b.x1 - b.x0, b.y1 - b.y0), 2 * limit, 0.02f) << "aspect " << aspect << " yaw " << yaw;
      EXPECT_NEAR(b.x0 + b.x1, 0.0f, 0.02f);
      EXPECT_NEAR(b.y0 + b.y1, 0.0f, 0.02f);
    }
}

TEST(CameraController, ATurntableFitsEveryViewAtOneDistance) {
  const Eigen::MatrixXd V = long_body();
  CameraController camera;
  camera.reset(V);
  camera.set_yaw_pitch(0.4f, 0.2f);
  camera.frame_turntable(V, 1.5f, 6);
  const float limit = 1 - 2 * CameraController::kFrameMargin;
  float widest = 0;
  for (int k = 0; k < 6; ++k) {
    const NdcBounds b = project(camera, V, 1.5f);
    EXPECT_GE(b.x0, -limit - 1e-3f) << "view " << k;
    EXPECT_LE(b.x1, limit + 1e-3f) << "view " << k;
    EXPECT_GE(b.y0, -limit - 1e-3f) << "view " << k;
    EXPECT_LE(b.y1, limit + 1e-3f) << "view " << k;
    widest = std::max({widest, -b.x0, b.x1, -b.y0, b.y1});
    camera.turn(static_cast<float>(2 * M_PI / 6));
  }
  EXPECT_NEAR(widest, limit, 1e-2f) << "the tightest view touches the margin";
}

// A model whose vertical is z (a scene's "up": [0, 0, 1]): the front view
// looks from -y with z up on the screen, the turn keeps the eye's height in
// z, and look_along still puts the eye opposite the view.
TEST(CameraController, TheOrbitTurnsAboutTheModelsVertical) {
  CameraController camera;
  camera.set_up(Eigen::Vector3d(0, 0, 1));
  camera.reset(unit_box());
  glm::vec3 eye = glm::normalize(camera.eye());
  EXPECT_NEAR(eye.y, -1.0f, 1e-5) << "Blender's front: the eye on -y";
  const glm::mat4 view = camera.model_view();
  const glm::vec3 screen_up(view[0][1], view[1][1], view[2][1]), screen_right(view[0][0], view[1][0], view[2][0]);
  EXPECT_NEAR(screen_up.z, 1.0f, 1e-5) << "z up on the screen";
  EXPECT_NEAR(screen_right.x, 1.0f, 1e-5) << "x to the right, as in Blender's front view";
  camera.set_yaw_pitch(static_cast<float>(std::numbers::pi / 2), 0);
  EXPECT_NEAR(glm::normalize(camera.eye()).x, 1.0f, 1e-5) << "a quarter turn: the eye on +x (a right-handed frame)";
  const Eigen::Vector3d along = Eigen::Vector3d(0.4, 0.7, -0.3).normalized();
  camera.look_along(along);
  eye = glm::normalize(camera.eye());
  EXPECT_NEAR(eye.x, -along.x(), 1e-5);
  EXPECT_NEAR(eye.y, -along.y(), 1e-5);
  EXPECT_NEAR(eye.z, -along.z(), 1e-5);
  const float height = camera.eye().z;
  camera.turn(1.3f);
  EXPECT_NEAR(camera.eye().z, height, 1e-5);
  // +y (the default) again: the front from +z, as before.
  camera.set_up(Eigen::Vector3d(0, 1, 0));
  camera.set_yaw_pitch(0, 0);
  EXPECT_NEAR(glm::normalize(camera.eye()).z, 1.0f, 1e-5);
}
