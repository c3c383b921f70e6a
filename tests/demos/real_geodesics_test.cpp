// The heat method on CGAL's real meshes (fetched by scripts/fetch-assets.sh)
// against exact polyhedral geodesics: lion, cow, camel, homer.
#include "core/heat_geodesics.h"
#include "core/operators.h"
#include "core/shapes.h"
#include "core/geodesic_oracle.h"
#include "io/mesh_io.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <numeric>

namespace fs = std::filesystem;
using namespace morphotex;

class RealMeshGeodesics : public ::testing::TestWithParam<std::string> {};

// Measured with the plain cotangent Laplacian (the release before): lion 24 %
// mean / 100 % p95 (negative lobes clamped to 0), cow 22 % / 100 %.
TEST_P(RealMeshGeodesics, WithinThreePercentMeanAndEightPercentP95) {
  const fs::path path = fs::path(MORPHOTEX_SOURCE_DIR) / "assets/fetched/cgal" / (GetParam() + ".off");
  if (!fs::exists(path)) {
    if (std::getenv("MORPHOTEX_REQUIRE_ASSETS")) FAIL() << path << " is missing: run scripts/fetch-assets.sh";
    GTEST_SKIP() << path << " is missing: run scripts/fetch-assets.sh";
  }
  core::Mesh mesh = io::load_mesh(path.string());
  mesh.V /= core::bounding_box_diagonal(mesh.V);
  std::vector<int> all(mesh.V.rows());
  std::iota(all.begin(), all.end(), 0);
  const std::vector<int> sources = core::farthest_point_samples(mesh.V, all, 6, 0);
  std::vector<core::SurfacePoint> points;
  for (int s : sources) points.push_back(core::SurfacePoint::at_vertex(s));
  const auto stats = morphotex::testing::relative_errors(core::heat_geodesic_distances(mesh.V, mesh.F, points),
                                              morphotex::testing::exact_geodesics(mesh.V, mesh.F, sources));
  RecordProperty("mean_relative_error", std::to_string(stats.mean));
  RecordProperty("p95_relative_error", std::to_string(stats.p95));
  EXPECT_LT(stats.mean, 0.03);
  EXPECT_LT(stats.p95, 0.08);
}

INSTANTIATE_TEST_SUITE_P(Cgal, RealMeshGeodesics, ::testing::Values("lion", "cow", "camel", "homer"),
                         [](const auto& info) { return info.param; });
