// The heat method against exact polyhedral geodesics (CGAL's
// Surface_mesh_shortest_path, a test-only oracle) on generated meshes.
#include "core/heat_geodesics.h"
#include "core/operators.h"
#include "core/shapes.h"
#include "core/geodesic_oracle.h"

#include "core/test_meshes.h"

#include <gtest/gtest.h>

#include <random>

using namespace morphotex::core;
using morphotex::testing::jittered_sphere;
using morphotex::testing::exact_geodesics;
using morphotex::testing::relative_errors;


TEST(GeodesicAccuracy, FineSphereWithinOnePercent) {
  const Mesh sphere = icosphere(5); // 10 k vertices
  const std::vector<int> sources = {0, 777, 5000};
  std::vector<SurfacePoint> points;
  for (int s : sources) points.push_back(SurfacePoint::at_vertex(s));
  const auto stats = relative_errors(heat_geodesic_distances(sphere.V, sphere.F, points),
                                     exact_geodesics(sphere.V, sphere.F, sources));
  EXPECT_LT(stats.mean, 0.01);
}

TEST(GeodesicAccuracy, ObtuseTrianglesDoNotSpoilTheDistances) {
  // Vertices slid along the sphere: obtuse triangles, negative cotangent weights.
  const Mesh m = jittered_sphere(4, 0.03, 11);
  const std::vector<int> sources = {3, 1200, 2400};
  std::vector<SurfacePoint> points;
  for (int s : sources) points.push_back(SurfacePoint::at_vertex(s));
  const auto stats =
      relative_errors(heat_geodesic_distances(m.V, m.F, points), exact_geodesics(m.V, m.F, sources));
  // Measured: plain cotangent Laplacian 3.0 % mean, 6.6 % p95; intrinsic Delaunay 0.9 %, 2.8 %.
  EXPECT_LT(stats.mean, 0.015);
  EXPECT_LT(stats.p95, 0.04);
}

TEST(GeodesicAccuracy, ZeroAreaFacesAreSolved) {
  // Faces of zero area, as scanned and subdivided meshes carry: a vertex moved
  // onto the segment between two others, on several faces of a sphere.
  Mesh m = icosphere(4);
  for (int f : {0, 400, 1600, 3000}) m.V.row(m.F(f, 2)) = 0.5 * (m.V.row(m.F(f, 0)) + m.V.row(m.F(f, 1)));
  ASSERT_LT(face_areas(m.V, m.F).minCoeff(), 1e-12);
  const std::vector<int> sources = {7, 2000};
  const Eigen::MatrixXd D =
      heat_geodesic_distances(m.V, m.F, {SurfacePoint::at_vertex(sources[0]), SurfacePoint::at_vertex(sources[1])});
  ASSERT_TRUE(D.allFinite());
  const auto stats = relative_errors(D, exact_geodesics(m.V, m.F, sources));
  EXPECT_LT(stats.mean, 0.03);
}
