#include "app/camera_controller.h"

#include <gtest/gtest.h>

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
