#include "core/heat_geodesics.h"
#include "core/operators.h"
#include "core/shapes.h"

#include <gtest/gtest.h>

#include <cmath>

using namespace morphotex::core;

TEST(HeatGeodesics, SphereMatchesGreatCircleDistance) {
  const Mesh sphere = icosphere(4); // 2562 vertices
  const int source = 0;
  const Eigen::MatrixXd D = heat_geodesic_distances(sphere.V, sphere.F, {SurfacePoint::at_vertex(source)});
  const Eigen::Vector3d s = sphere.V.row(source).normalized();
  double sum_rel = 0;
  int count = 0;
  for (Eigen::Index v = 0; v < sphere.V.rows(); ++v) {
    const double exact = std::acos(std::clamp(s.dot(sphere.V.row(v).normalized()), -1.0, 1.0));
    ASSERT_TRUE(std::isfinite(D(v, 0)));
    ASSERT_GE(D(v, 0), 0.0);
    if (exact < 0.3) continue; // the heat method smooths the cone at the source
    sum_rel += std::abs(D(v, 0) - exact) / exact;
    ++count;
  }
  EXPECT_EQ(D(source, 0), 0.0);
  EXPECT_LT(sum_rel / count, 0.03) << "mean relative error on the sphere";
}

TEST(HeatGeodesics, PlaneMatchesEuclideanDistanceFromFacePoint) {
  const Mesh plane = grid_plane(60, 60, 1.0, 1.0);
  // A point inside a face near the centre, with barycentric weights.
  const int face = 2 * (30 * 60 + 30);
  SurfacePoint p;
  p.vertices = plane.F.row(face).transpose();
  p.bary = Eigen::Vector3d(0.2, 0.3, 0.5);
  const Eigen::Vector3d x = p.position(plane.V);
  const Eigen::MatrixXd D = heat_geodesic_distances(plane.V, plane.F, {p});
  double sum_rel = 0;
  int count = 0;
  for (Eigen::Index v = 0; v < plane.V.rows(); ++v) {
    const double exact = (plane.V.row(v).transpose() - x).norm();
    if (exact < 0.1) continue;
    const Eigen::Vector2d q = plane.V.row(v).head<2>();
    if ((q.array() < 0.05).any() || (q.array() > 0.95).any()) continue; // boundary layer
    sum_rel += std::abs(D(v, 0) - exact) / exact;
    ++count;
  }
  // The regular diagonal split is anisotropic: a few percent is the method's accuracy here.
  EXPECT_LT(sum_rel / count, 0.05) << "mean relative error on the plane";
}

TEST(HeatGeodesics, SymmetricAndMultiSource) {
  const Mesh sphere = icosphere(3);
  const std::vector<SurfacePoint> sources = {SurfacePoint::at_vertex(3), SurfacePoint::at_vertex(200)};
  const Eigen::MatrixXd D = heat_geodesic_distances(sphere.V, sphere.F, sources);
  ASSERT_EQ(D.cols(), 2);
  // d(a, b) ~ d(b, a)
  EXPECT_NEAR(D(200, 0), D(3, 1), 0.03 * D(200, 0));
}

TEST(HeatGeodesics, OtherComponentsAreUnreachable) {
  Mesh a = icosphere(2), b = icosphere(2);
  Mesh both;
  both.V.resize(a.V.rows() * 2, 3);
  both.V << a.V, (b.V.rowwise() + Eigen::RowVector3d(5, 0, 0));
  both.F.resize(a.F.rows() * 2, 3);
  both.F << a.F, (b.F.array() + static_cast<int>(a.V.rows())).matrix();
  const Eigen::MatrixXd D = heat_geodesic_distances(both.V, both.F, {SurfacePoint::at_vertex(0)});
  EXPECT_TRUE(std::isfinite(D(1, 0)));
  EXPECT_TRUE(std::isinf(D(a.V.rows() + 1, 0)));
}

TEST(HeatGeodesics, RefactorOnNewShapeReusesAnalysis) {
  Mesh sphere = icosphere(3);
  HeatGeodesics heat;
  std::vector<int> one_component(sphere.V.rows(), 0);
  heat.factor(sphere.V, sphere.F, one_component);
  const Eigen::MatrixXd D1 = heat.distances({SurfacePoint::at_vertex(0)});
  heat.factor(2.0 * sphere.V, sphere.F, one_component); // same faces, scaled shape
  const Eigen::MatrixXd D2 = heat.distances({SurfacePoint::at_vertex(0)});
  EXPECT_NEAR((D2 - 2.0 * D1).cwiseAbs().maxCoeff(), 0.0, 1e-6);
}

TEST(HeatGeodesics, AFacePointIsAtItsStraightDistanceFromItsOwnCorners) {
  const Mesh plane = grid_plane(20, 20, 1.0, 1.0);
  SurfacePoint p;
  p.vertices = plane.F.row(211).transpose();
  p.bary = Eigen::Vector3d(0.6, 0.3, 0.1);
  const Eigen::Vector3d x = p.position(plane.V);
  const Eigen::MatrixXd D = heat_geodesic_distances(plane.V, plane.F, {p});
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(D(p.vertices(k), 0), (plane.V.row(p.vertices(k)).transpose() - x).norm(), 1e-12) << "corner " << k;
}

TEST(HeatGeodesics, ShapesThatFlipOtherEdgesKeepOneOrderingOnceSeen) {
  // A sphere and the same sphere stretched threefold: the intrinsic Delaunay
  // triangulations flip different edges, so their patterns differ.
  const Mesh sphere = icosphere(3);
  Eigen::MatrixXd stretched = sphere.V;
  stretched.col(0) *= 3.0;
  std::vector<int> one_component(sphere.V.rows(), 0);
  HeatGeodesics heat;
  for (int round = 0; round < 3; ++round)
    for (const Eigen::MatrixXd* V : std::vector<const Eigen::MatrixXd*>{&sphere.V, &stretched}) {
      heat.factor(*V, sphere.F, one_component);
      const Eigen::MatrixXd D = heat.distances({SurfacePoint::at_vertex(5)});
      // The same distances as a solver that never saw the other shape.
      const Eigen::MatrixXd fresh = heat_geodesic_distances(*V, sphere.F, {SurfacePoint::at_vertex(5)});
      ASSERT_LT((D - fresh).cwiseAbs().maxCoeff(), 1e-9 * fresh.maxCoeff()) << "round " << round;
    }
  // One analysis for the sphere, one for the union with the stretched one; none after.
  EXPECT_EQ(heat.pattern_analyses(), 2);
  // And one fill-reducing ordering for each: the Poisson system takes the heat system's.
  EXPECT_EQ(heat.orderings(), 2);
}
