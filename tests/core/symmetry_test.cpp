// A mesh's mirror symmetry, found and used: the plane of a turned, shifted,
// lopsided-in-two-axes shape is recovered, and a point's mirror image is the
// point the reflection puts it on.
#include "core/shapes.h"
#include "core/symmetry.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>

using namespace morphotex::core;

namespace {

/// An elongated blob with a head raised at one end: symmetric across z = 0
/// only (the head breaks x and y), then turned and moved off the origin.
struct Blob {
  Mesh mesh;
  Eigen::Matrix3d turn;
  Eigen::Vector3d shift;
};

Blob lopsided_blob() {
  Blob blob;
  blob.mesh = icosphere(4);
  Eigen::MatrixXd& V = blob.mesh.V;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    Eigen::Vector3d p(3 * V(v, 0), 1.5 * V(v, 1), V(v, 2));
    const Eigen::Vector3d head(2.5, 1.2, 0);
    p.y() += 0.8 * std::exp(-(p - head).squaredNorm());
    V.row(v) = p.transpose();
  }
  blob.turn = (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized())).toRotationMatrix();
  blob.shift = Eigen::Vector3d(4, -2, 7);
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    V.row(v) = (blob.turn * V.row(v).transpose() + blob.shift).transpose();
  return blob;
}

double degrees_between(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180 / M_PI;
}

} // namespace

TEST(Symmetry, ATurnedShiftedShapesMirrorPlaneIsFoundWithinADegree) {
  const Blob blob = lopsided_blob();
  const Symmetry found = detect_symmetry(blob.mesh);
  const Eigen::Vector3d truth = blob.turn * Eigen::Vector3d::UnitZ();
  EXPECT_LT(degrees_between(found.plane.normal, truth), 1.0);
  // The plane passes through the shape's own centre of symmetry, the shift.
  EXPECT_NEAR(found.plane.normal.dot(blob.shift), found.plane.offset, 1e-3);
  EXPECT_LT(found.rms, 1e-3);
  EXPECT_GT(found.matched, 0.99);
}

TEST(Symmetry, APlaneThatIsNotTheShapesMapsItBadly) {
  const Blob blob = lopsided_blob();
  // Across the y plane the raised head lands in the air below.
  const Eigen::Vector3d n = blob.turn * Eigen::Vector3d::UnitY();
  const Symmetry wrong = measure_symmetry(blob.mesh, {n, n.dot(blob.shift)});
  EXPECT_GT(wrong.rms, 0.01);
  EXPECT_LT(wrong.matched, 0.95);
}

TEST(Symmetry, AVertexsMirrorImageIsTheVertexAcrossThePlane) {
  const Blob blob = lopsided_blob();
  const Symmetry found = detect_symmetry(blob.mesh);
  const SurfaceLocator locator(blob.mesh);
  // The icosphere's vertices come in pairs across z = 0 before the turn.
  Mesh rest = icosphere(4);
  int checked = 0;
  for (Eigen::Index v = 0; v < rest.V.rows(); v += 97) {
    if (std::abs(rest.V(v, 2)) < 0.05) continue;
    Eigen::Index twin = -1;
    for (Eigen::Index w = 0; w < rest.V.rows(); ++w)
      if ((rest.V.row(w) - Eigen::RowVector3d(rest.V(v, 0), rest.V(v, 1), -rest.V(v, 2))).norm() < 1e-9) twin = w;
    ASSERT_GE(twin, 0);
    double distance = -1;
    const SurfacePoint image =
        mirror_point(blob.mesh, locator, found.plane, SurfacePoint::at_vertex(static_cast<int>(v)), &distance);
    EXPECT_LT((image.position(blob.mesh.V) - blob.mesh.V.row(twin).transpose()).norm(), 1e-3 * locator.diagonal());
    EXPECT_LT(distance, 1e-3 * locator.diagonal());
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

TEST(Symmetry, VerticesOfNoFaceAreNeverLandedOn) {
  Blob blob = lopsided_blob();
  // Leftovers of a deleted part: vertices of no face, near the shape and far from it.
  const Eigen::Index n = blob.mesh.V.rows();
  blob.mesh.V.conservativeResize(n + 40, 3);
  const Eigen::Vector3d cluster = blob.turn * Eigen::Vector3d(0, 0, 3) + blob.shift; // off the plane, off the shape
  for (int i = 0; i < 40; ++i)
    blob.mesh.V.row(n + i) = (cluster + 0.01 * Eigen::Vector3d(i % 4, (i / 4) % 4, i / 16)).transpose();
  const Symmetry found = detect_symmetry(blob.mesh);
  EXPECT_LT(degrees_between(found.plane.normal, blob.turn * Eigen::Vector3d::UnitZ()), 1.0);
  const SurfaceLocator locator(blob.mesh);
  const MirrorMap map(blob.mesh, found.plane);
  for (const Eigen::Index v : {Eigen::Index{0}, Eigen::Index{17}, Eigen::Index{300}, n - 1}) {
    const MirrorMap::Image image = map(SurfacePoint::at_vertex(static_cast<int>(v)));
    ASSERT_GE(image.face, 0);
    ASSERT_LT(image.face, blob.mesh.F.rows());
    EXPECT_LT(image.point.vertices.maxCoeff(), n) << "a vertex of no face";
  }
  // At the leftovers themselves, the nearest surface is still the shape's.
  const SurfaceLocator::Hit hit = locator.closest(cluster);
  ASSERT_GE(hit.face, 0);
  EXPECT_NEAR(hit.distance, (cluster - blob.shift).norm() - 1.0, 0.1);
  // Their mirror image lands on the shape too.
  const MirrorMap::Image image = map(SurfacePoint::at_vertex(static_cast<int>(n)));
  EXPECT_GE(image.face, 0);
}

TEST(Symmetry, ClosestPointsLieOnTheSurface) {
  const Mesh sphere = icosphere(3);
  const SurfaceLocator locator(sphere);
  for (const Eigen::Vector3d& x : {Eigen::Vector3d(2, 0.3, -0.1), Eigen::Vector3d(0.1, 0.2, 0.3), Eigen::Vector3d(-1, -1, 1)}) {
    const SurfaceLocator::Hit hit = locator.closest(x);
    ASSERT_GE(hit.face, 0);
    EXPECT_NEAR(hit.bary.sum(), 1, 1e-12);
    EXPECT_GE(hit.bary.minCoeff(), -1e-12);
    // The unit sphere's faces sit within 2 % inside it.
    EXPECT_NEAR(hit.distance, std::abs(x.norm() - 1), 0.02);
  }
}
