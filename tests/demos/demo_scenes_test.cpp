// The demo scenes in examples/ on the real fetched meshes and photos, through
// the real `morphotex` executable: each converges, the deformation brings the
// features closer to their pixels than texturing alone, and the texture does
// not fold over itself.
#include "io/mesh_io.h"

#include <gtest/gtest.h>
#include <Eigen/Geometry>
#include <Eigen/SVD>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <cmath>
#include <functional>
#include <string>

#include <unistd.h>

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
  // A folder of its own per process and flags: ctest runs the demos' tests side by side.
  const fs::path out = fs::temp_directory_path() / ("morphotex_demo_" + demo + "_" + std::to_string(getpid()) + "_" +
                                                    std::to_string(std::hash<std::string>{}(flags)));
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
    // A scene of several photos names its first photo's image in "photos".
    const json& photo = scene.contains("photos") ? scene["photos"][0] : scene;
    for (const fs::path& entry : {fs::path(scene["mesh"].get<std::string>()), fs::path(photo["image"].get<std::string>())}) {
      const fs::path asset = examples / entry;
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

  // The texture at the features, through the per-vertex cameras, is closer
  // deformed than texture only.
  EXPECT_LT(deformed.at("texture_reprojection_error").at("mean").get<double>(),
            baseline.at("texture_reprojection_error").at("mean").get<double>());

  // The outline reshapes the contour but leaves the features on their
  // pixels: their mean error at most 10 % above the features alone, the IoU
  // higher (demos whose photo has a subject).
  if (!deformed.contains("silhouette_iou")) return;
  const json features_only = solve(GetParam(), "--outline 0");
  ASSERT_TRUE(features_only.contains("reprojection_error"));
  const double without = features_only["reprojection_error"]["mean"].get<double>();
  EXPECT_LE(after, 1.1 * without) << after << " px with the outline, " << without << " px with the features alone";
  EXPECT_GT(deformed["silhouette_iou"].get<double>(), features_only.at("silhouette_iou").get<double>());
}

// A demo with its photo's mirror: the far side wears the mirror, so that most
// of the surface takes a photo and the fill covers the rest.
class DemoWithMirror : public DemoScene {};

TEST_P(DemoWithMirror, MostOfTheSurfaceWearsAPhotoAndNothingIsBare) {
  const json report = solve(GetParam(), "--fill");
  ASSERT_TRUE(report.contains("textured_area"));
  EXPECT_EQ(report["photos"].size(), 2u);
  EXPECT_GE(report["textured_area"].get<double>(), 0.70);
  EXPECT_LE(report["untextured_area"].get<double>(), 0.03);
}

INSTANTIATE_TEST_SUITE_P(Examples, DemoWithMirror, ::testing::Values("elephant", "bull"),
                         [](const auto& info) { return info.param; });

// The result sits where the input sat: the rigid motion its shape shared with
// the fitted global camera went into the camera (the elephant came out turned
// by 21 degrees, the bull by 24), and what the photo sees is as it was.
TEST_P(DemoScene, TheResultSitsWhereTheInputSat) {
  const fs::path out = fs::temp_directory_path() / ("morphotex_demo_frame_" + GetParam());
  fs::remove_all(out);
  const std::string command = binary() + " solve " + (examples / (GetParam() + ".json")).string() + " --out " +
                              out.string() + " --no-preview > " + out.string() + ".log 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0);
  const json scene = json::parse(std::ifstream(examples / (GetParam() + ".json")));
  const morphotex::core::Mesh mesh = morphotex::io::load_mesh((examples / scene["mesh"].get<std::string>()).string());
  const Eigen::MatrixXd& input = mesh.V;
  const Eigen::MatrixXd result = morphotex::io::load_mesh((out / "result.obj").string()).V;
  ASSERT_EQ(input.rows(), result.rows());
  // The best rigid fit of the result onto the input, each vertex weighted by
  // its area (a third of its faces'; Kabsch): what turn is left.
  Eigen::VectorXd w = Eigen::VectorXd::Zero(input.rows());
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = input.row(mesh.F(f, 0)), b = input.row(mesh.F(f, 1)), c = input.row(mesh.F(f, 2));
    const double area = 0.5 * (b - a).cross(c - a).norm();
    for (int k = 0; k < 3; ++k) w(mesh.F(f, k)) += area / 3;
  }
  const Eigen::RowVector3d ca = (w.transpose() * result) / w.sum(), cb = (w.transpose() * input) / w.sum();
  const Eigen::MatrixXd A = result.rowwise() - ca, B = input.rowwise() - cb;
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(B.transpose() * w.asDiagonal() * A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Eigen::Matrix3d R = svd.matrixU() * svd.matrixV().transpose();
  if (R.determinant() < 0) {
    Eigen::Matrix3d U = svd.matrixU();
    U.col(2) *= -1;
    R = U * svd.matrixV().transpose();
  }
  const double left = Eigen::AngleAxisd(R).angle() * 180 / 3.14159265358979323846;
  EXPECT_LT(left, 2.0) << "degrees of turn left between the input and the result";
  const json report = json::parse(std::ifstream(out / "report.json"));
  ASSERT_TRUE(report.contains("frame")) << "report.json says what was taken out";
  EXPECT_GE(report["frame"]["rotation_taken_out_degrees"].get<double>(), 0.0);
  fs::remove_all(out);
  fs::remove(out.string() + ".log");
}

INSTANTIATE_TEST_SUITE_P(Examples, DemoScene, ::testing::Values("elephant", "bull", "camel", "bottle", "man"),
                         [](const auto& info) { return info.param; });

} // namespace

namespace {

class DemoLandmarks : public DemoScene {};

/// Relative difference of two JSON numbers or structures (0 when equal).
double difference(const json& a, const json& b) {
  if (a.is_number() && b.is_number()) return std::abs(a.get<double>() - b.get<double>());
  if (a.type() != b.type() || a.size() != b.size()) return 1e9;
  if (a.is_array()) {
    double d = 0;
    for (std::size_t k = 0; k < a.size(); ++k) d = std::max(d, difference(a[k], b[k]));
    return d;
  }
  if (a.is_object()) {
    double d = 0;
    for (auto it = a.begin(); it != a.end(); ++it) d = std::max(d, b.contains(it.key()) ? difference(*it, b[it.key()]) : 1e9);
    return d;
  }
  return a == b ? 0 : 1e9;
}

} // namespace

// The committed scenes are what their landmark files (examples/landmarks) produce.
TEST_P(DemoLandmarks, SceneIsGeneratedFromItsLandmarkFile) {
  const std::string tool = MORPHOTEX_LANDMARKS_BIN;
  const fs::path regenerated = examples / ("." + GetParam() + ".regenerated.json");
  const std::string command = tool + " scene " + (examples / "landmarks" / (GetParam() + ".txt")).string() +
                              " " + regenerated.string() + " > /dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const json fresh = json::parse(std::ifstream(regenerated));
  fs::remove(regenerated);
  const json committed = json::parse(std::ifstream(examples / (GetParam() + ".json")));
  EXPECT_LT(difference(fresh, committed), 1e-9) << "regenerate examples/" << GetParam() << ".json from its landmarks";
}

INSTANTIATE_TEST_SUITE_P(Examples, DemoLandmarks, ::testing::Values("elephant", "bull", "camel", "bottle", "man"),
                         [](const auto& info) { return info.param; });
