// The demo scenes in examples/ on the real fetched meshes and photos, through
// the real `morphotex` executable: each converges, the deformation brings the
// features closer to their pixels than texturing alone, and the texture does
// not fold over itself.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::string binary() {
  const char* path = std::getenv("MORPHOTEX_BIN");
  return path ? path : "morphotex";
}

const fs::path examples = fs::path(MORPHOTEX_SOURCE_DIR) / "examples";

/// Solves the scene into a fresh folder and returns its report.
json solve(const std::string& demo, const std::string& flags) {
  const fs::path out = fs::temp_directory_path() / ("morphotex_demo_" + demo + (flags.empty() ? "" : "_baseline"));
  fs::remove_all(out);
  const std::string command = binary() + " solve " + (examples / (demo + ".json")).string() + " --out " +
                              out.string() + " --no-preview " + flags + " > " + out.string() + ".log 2>&1";
  const int status = std::system(command.c_str());
  std::ifstream log(out.string() + ".log");
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_EQ(status, 0) << text;
  std::ifstream report(out / "report.json");
  if (!report) return json();
  json r = json::parse(report);
  fs::remove_all(out);
  fs::remove(out.string() + ".log");
  return r;
}

class DemoScene : public ::testing::TestWithParam<std::string> {
protected:
  void SetUp() override {
    // The scenes name fetched assets (scripts/fetch-assets.sh): the README's
    // test command fetches them and sets MORPHOTEX_REQUIRE_ASSETS, so there a
    // missing asset fails instead of skipping.
    const json scene = json::parse(std::ifstream(examples / (GetParam() + ".json")));
    for (const char* key : {"mesh", "image"}) {
      const fs::path asset = examples / scene[key].get<std::string>();
      if (fs::exists(asset)) continue;
      if (std::getenv("MORPHOTEX_REQUIRE_ASSETS")) FAIL() << asset << " is missing: run scripts/fetch-assets.sh";
      GTEST_SKIP() << asset << " is missing: run scripts/fetch-assets.sh";
    }
  }
};

TEST_P(DemoScene, ConvergesAndDeformationBeatsTexturingAlone) {
  const json deformed = solve(GetParam(), "");
  const json baseline = solve(GetParam(), "--no-deform");
  ASSERT_TRUE(deformed.contains("reprojection_error"));
  ASSERT_TRUE(baseline.contains("reprojection_error"));

  EXPECT_TRUE(deformed["converged"].get<bool>()) << "after " << deformed["iterations"].size() << " iterations";
  const int features = deformed["P"].get<int>();
  EXPECT_GE(features, 20);
  EXPECT_LE(features, 90);

  // One camera explains the photo once the shape is posed like it.
  const double before = baseline["reprojection_error"]["mean"].get<double>();
  const double after = deformed["reprojection_error"]["mean"].get<double>();
  EXPECT_LT(after, 0.5 * before) << "mean reprojection error " << after << " px vs " << before << " px without deformation";
  EXPECT_LT(after, 3.0) << "mean reprojection error in pixels";

  // No fold in the photo among the textured faces, and the photo covers the
  // side it was taken from.
  EXPECT_EQ(deformed["flipped_textured_faces"].get<int>(), 0);
  const double textured = deformed["textured_faces"].get<double>() / deformed["faces"].get<double>();
  EXPECT_GT(textured, 0.2) << "share of faces that get the photo";
}

INSTANTIATE_TEST_SUITE_P(Examples, DemoScene, ::testing::Values("elephant", "bull", "camel", "bottle"),
                         [](const auto& info) { return info.param; });

} // namespace
