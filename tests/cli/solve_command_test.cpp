// Drives the real `morphotex` executable: bad input gets one clear line on
// stderr, a non-zero exit and no output folder; good input writes the contract.
#include "cli/cli_harness.h"
#include "core/operators.h"
#include "core/shapes.h"
#include "core/solver.h"
#include "core/test_meshes.h"
#include "io/image.h"
#include "io/mesh_io.h"
#include "io/scene.h"

#include <Eigen/Core>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <nlohmann/json.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

namespace fs = std::filesystem;
using nlohmann::json;

using morphotex::testing::Outcome;
using morphotex::testing::run;
using morphotex::testing::slurp;
using SolveCommand = morphotex::testing::CliTest;

TEST_F(SolveCommand, WritesResultWithVertexCountAndOrder) {
  const fs::path out = work_ / "out";
  const Outcome r = run("solve " + (work_ / "scene" / "scene.json").string() + " --out " + out.string() + " --no-deform",
                    work_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("iteration  1  E"), std::string::npos) << r.out;
  // The input mesh's vertices, in order, against result.obj's.
  std::ifstream off(work_ / "scene" / "mesh.off");
  std::string header;
  int nv = 0, nf = 0, ne = 0;
  off >> header >> nv >> nf >> ne;
  std::vector<Eigen::Vector3d> input(nv);
  for (auto& p : input) off >> p.x() >> p.y() >> p.z();
  std::ifstream obj(out / "result.obj");
  std::string line;
  std::vector<Eigen::Vector3d> output;
  int vt = 0, vn = 0, faces = 0, photo_groups = 0;
  while (std::getline(obj, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      Eigen::Vector3d p;
      ls >> p.x() >> p.y() >> p.z();
      output.push_back(p);
    } else if (tag == "vt") {
      ++vt;
    } else if (tag == "vn") {
      Eigen::Vector3d n;
      ls >> n.x() >> n.y() >> n.z();
      EXPECT_NEAR(n.norm(), 1.0, 1e-4) << line;
      ++vn;
    } else if (tag == "f") {
      ++faces;
      std::string corner;
      while (ls >> corner) { // v/vt/vn, all three the same index
        const auto first = corner.find('/'), second = corner.rfind('/');
        ASSERT_NE(first, second) << corner;
        EXPECT_EQ(corner.substr(0, first), corner.substr(first + 1, second - first - 1)) << "vt index must equal v index";
        EXPECT_EQ(corner.substr(0, first), corner.substr(second + 1)) << "vn index must equal v index";
      }
    } else if (tag == "usemtl") {
      std::string name;
      ls >> name;
      photo_groups += name == "photo";
    }
  }
  ASSERT_EQ(static_cast<int>(output.size()), nv);
  EXPECT_EQ(vt, nv);
  EXPECT_EQ(vn, nv);
  EXPECT_EQ(faces, nf);
  EXPECT_GE(photo_groups, 1);
  for (int v = 0; v < nv; ++v) ASSERT_LT((output[v] - input[v]).norm(), 1e-5) << "vertex " << v;
  EXPECT_NE(slurp(out / "result.mtl").find("map_Kd photo.png"), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "photo.png"));
  const json report = json::parse(slurp(out / "report.json"));
  EXPECT_EQ(report["N"], nv);
  EXPECT_EQ(report["P"], scene_["features"].size());
  EXPECT_TRUE(report["converged"].get<bool>());
  ASSERT_GE(report["iterations"].size(), 1u);
  for (const char* key : {"geodesic", "cameras", "deform", "visibility", "total"})
    EXPECT_TRUE(report["iterations"][0]["ms"].contains(key)) << key;
}

TEST_F(SolveCommand, DeformedResultKeepsCountAndReplacesEarlierResult) {
  const fs::path out = work_ / "out";
  const std::string scene = (work_ / "scene" / "scene.json").string();
  ASSERT_EQ(run("solve " + scene + " --out " + out.string() + " --no-deform", work_).code, 0);
  const Outcome r = run("solve " + scene + " --out " + out.string() + " --alpha 0.6 --iterations 5 --threads 1", work_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json report = json::parse(slurp(out / "report.json"));
  EXPECT_DOUBLE_EQ(report["params"]["alpha"].get<double>(), 0.6);
  EXPECT_EQ(report["params"]["deform"], "asap") << "the default mode";
  EXPECT_LE(report["iterations"].size(), 5u);
  // A failing run into the same folder leaves the earlier result whole.
  json bad = scene_;
  bad["features"][0]["vertex"] = 10000000;
  const Outcome failed = run("solve " + write_scene(bad).string() + " --out " + out.string(), work_);
  EXPECT_NE(failed.code, 0);
  EXPECT_TRUE(fs::exists(out / "result.obj"));
  EXPECT_DOUBLE_EQ(json::parse(slurp(out / "report.json"))["params"]["alpha"].get<double>(), 0.6);
}

// A scene saved by the viewer keeps its deformation mode; --deform still wins.
TEST_F(SolveCommand, TheScenesDeformationModeIsUsedUnlessTheFlagSaysOtherwise) {
  json tuned = scene_;
  tuned["params"]["deform"] = "laplacian";
  const std::string scene = write_scene(tuned).string();
  const fs::path out = work_ / "out";
  ASSERT_EQ(run("solve " + scene + " --out " + out.string() + " --iterations 2 --no-preview", work_).code, 0);
  EXPECT_EQ(json::parse(slurp(out / "report.json"))["params"]["deform"], "laplacian");
  ASSERT_EQ(run("solve " + scene + " --out " + out.string() + " --iterations 2 --no-preview --deform sr-arap", work_).code, 0);
  EXPECT_EQ(json::parse(slurp(out / "report.json"))["params"]["deform"], "sr-arap");
  tuned["params"]["deform"] = "rigid";
  const Outcome bad = run("solve " + write_scene(tuned).string() + " --out " + out.string(), work_);
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("params.deform"), std::string::npos) << bad.err;
}

TEST_F(SolveCommand, GlbFlagWritesABinaryGltfBesideTheObjAndTheOutlineTermIsReported) {
  const fs::path out = work_ / "out";
  const std::string scene = (work_ / "scene" / "scene.json").string();
  const Outcome r =
      run("solve " + scene + " --out " + out.string() + " --glb --silhouette 0.5 --iterations 3 --no-preview", work_);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string glb = slurp(out / "result.glb");
  ASSERT_GE(glb.size(), 20u);
  EXPECT_EQ(glb.substr(0, 4), "glTF"); // the binary glTF magic
  EXPECT_TRUE(fs::exists(out / "result.obj"));
  const json report = json::parse(slurp(out / "report.json"));
  EXPECT_DOUBLE_EQ(report["params"]["silhouette"].get<double>(), 0.5);
  EXPECT_TRUE(report.contains("silhouette_iou"));
  EXPECT_GT(report["iterations"][0]["silhouette_pairs"].get<int>(), 0);
  // The folder, glb included, is ours: a later run replaces it.
  ASSERT_EQ(run("solve " + scene + " --out " + out.string() + " --iterations 1 --no-preview", work_).code, 0);
  EXPECT_FALSE(fs::exists(out / "result.glb"));
}

TEST_F(SolveCommand, SilhouetteMaxPairsCapsTheOutlinePairsOfEveryStep) {
  const fs::path out = work_ / "out";
  const std::string scene = (work_ / "scene" / "scene.json").string();
  const Outcome r = run("solve " + scene + " --out " + out.string() +
                            " --silhouette-max-pairs 5 --iterations 3 --no-preview", work_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json report = json::parse(slurp(out / "report.json"));
  EXPECT_EQ(report["params"]["silhouette_max_pairs"].get<int>(), 5);
  for (const auto& step : report["iterations"]) {
    EXPECT_GT(step["silhouette_pairs"].get<int>(), 0);
    EXPECT_LE(step["silhouette_pairs"].get<int>(), 5);
  }
  const Outcome bad = run("solve " + scene + " --out " + out.string() + " --silhouette-max-pairs 0", work_);
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("most pairs per step"), std::string::npos) << bad.err;
  // The scene's own, unless the flag says otherwise.
  json tuned = scene_;
  tuned["params"]["silhouette_max_pairs"] = 3;
  const std::string saved = write_scene(tuned).string();
  ASSERT_EQ(run("solve " + saved + " --out " + out.string() + " --iterations 2 --no-preview", work_).code, 0);
  EXPECT_EQ(json::parse(slurp(out / "report.json"))["params"]["silhouette_max_pairs"].get<int>(), 3);
  ASSERT_EQ(run("solve " + saved + " --out " + out.string() + " --iterations 2 --no-preview --silhouette-max-pairs 7",
                work_).code, 0);
  EXPECT_EQ(json::parse(slurp(out / "report.json"))["params"]["silhouette_max_pairs"].get<int>(), 7);
}

TEST_F(SolveCommand, PreviewSizeIsThePictureSize) {
  const fs::path out = work_ / "out";
  const std::string scene = (work_ / "scene" / "scene.json").string();
  ASSERT_EQ(run("solve " + scene + " --out " + out.string() + " --no-deform --preview-size 640x200", work_).code, 0);
  const std::string png = slurp(out / "preview.png");
  ASSERT_GE(png.size(), 24u);
  const auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned char>(png[at]) << 24) | (static_cast<unsigned char>(png[at + 1]) << 16) |
           (static_cast<unsigned char>(png[at + 2]) << 8) | static_cast<unsigned char>(png[at + 3]);
  };
  EXPECT_EQ(be32(16), 640); // IHDR width
  EXPECT_EQ(be32(20), 200); // IHDR height
  const Outcome bad = run("solve " + scene + " --out " + out.string() + " --preview-size 640", work_);
  EXPECT_EQ(bad.code, 1);
  EXPECT_NE(bad.err.find("--preview-size"), std::string::npos) << bad.err;
}

TEST_F(SolveCommand, RefusesMissingFiles) {
  expect_refused(work_ / "nope.json", "nope.json: scene file not found");
  json doc = scene_;
  doc["mesh"] = "missing.off";
  expect_refused(write_scene(doc), "missing.off: mesh not found");
  doc = scene_;
  doc["image"] = "missing.png";
  expect_refused(write_scene(doc), "missing.png: photo not found");
}

TEST_F(SolveCommand, RefusesUnreadablePhotoAndMesh) {
  std::ofstream(work_ / "scene" / "broken.png") << "this is not a picture";
  json doc = scene_;
  doc["image"] = "broken.png";
  expect_refused(write_scene(doc), "broken.png: not a PNG, JPEG, BMP or TGA photo");
  std::ofstream(work_ / "scene" / "broken.off") << "OFF\n3 1 0\n0 0 0\n1 0\n";
  doc = scene_;
  doc["mesh"] = "broken.off";
  expect_refused(write_scene(doc), "broken.off");
}

TEST_F(SolveCommand, RefusesEmptyAndNonManifoldMeshes) {
  std::ofstream(work_ / "scene" / "empty.off") << "OFF\n0 0 0\n";
  json doc = scene_;
  doc["mesh"] = "empty.off";
  expect_refused(write_scene(doc), "empty");
  // Three triangles on the edge (0, 1).
  std::ofstream(work_ / "scene" / "fin.off")
      << "OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n";
  doc["mesh"] = "fin.off";
  expect_refused(write_scene(doc), "non-manifold edge (0, 1)");
  std::ofstream(work_ / "scene" / "nan.off") << "OFF\n4 2 0\n0 0 0\n1 0 0\nnan 1 0\n1 1 0\n3 0 1 2\n3 2 1 3\n";
  doc["mesh"] = "nan.off";
  expect_refused(write_scene(doc), "nan.off: line 5: vertex 2: 'nan' is not a finite number");
}

TEST_F(SolveCommand, RefusesBadFeatures) {
  json doc = scene_;
  doc["features"][2]["vertex"] = 99999999;
  expect_refused(write_scene(doc), "feature 2: vertex 99999999 is out of range");
  doc = scene_;
  doc["features"][1] = {{"face", 77777777}, {"bary", {0.2, 0.3, 0.5}}, {"pixel", {100, 100}}};
  expect_refused(write_scene(doc), "feature 1: face 77777777 is out of range");
  doc = scene_;
  doc["features"][1] = {{"face", 10}, {"bary", {0.2, 0.3, 0.6}}, {"pixel", {100, 100}}};
  expect_refused(write_scene(doc), "feature 1: barycentric coordinates sum to");
  doc = scene_;
  doc["features"][4]["pixel"] = {5000, 20};
  expect_refused(write_scene(doc), "feature 4: pixel (5000");
  doc = scene_;
  doc["features"].erase(doc["features"].begin() + 3, doc["features"].end());
  expect_refused(write_scene(doc), "at least 4 features, got 3");
  doc = scene_;
  doc["features"][6] = doc["features"][2];
  expect_refused(write_scene(doc), "features 2 and 6 are duplicates");
  doc = scene_;
  for (std::size_t j = 0; j < doc["features"].size(); ++j) doc["features"][j]["pixel"] = {100.0 + j, 200.0 + 2 * j};
  expect_refused(write_scene(doc), "lie on one line in the photo");
  doc = scene_;
  doc["features"][0]["pixel"] = {"NaN", 3};
  expect_refused(write_scene(doc), "feature 0 pixel[0] must be a number");
  std::ofstream(work_ / "scene" / "nan.json") << "{\"mesh\": \"mesh.off\", \"image\": \"photo.png\", \"features\": [NaN]}";
  expect_refused(work_ / "scene" / "nan.json", "not valid JSON");
}

TEST_F(SolveCommand, RefusesBadParameters) {
  const fs::path scene = work_ / "scene" / "scene.json";
  expect_refused(scene, "--alpha: expected a finite number, got 'nan'", "--alpha nan");
  expect_refused(scene, "--alpha: expected a number in [0, 1], got 1.5", "--alpha 1.5");
  expect_refused(scene, "epsilon must be a finite number of at least 1e-12", "--epsilon 0");
  expect_refused(scene, "--tolerance: expected a finite number, got 'nan'", "--tolerance nan");
  expect_refused(scene, "--deform: bogus not in", "--deform bogus");
  // Every number and size through one strict reading: no default silently
  // taken, no wrap-around, no trailing junk.
  expect_refused(scene, "--silhouette-margin: expected a number in [0, 1e+06], got -5", "--silhouette-margin -5");
  expect_refused(scene, "--silhouette-margin: expected a finite number, got 'nan'", "--silhouette-margin nan");
  expect_refused(scene, "--silhouette: expected a number in [0, 1e+06], got 1e308", "--silhouette 1e308");
  expect_refused(scene, "--bending: expected a finite number, got '0.1x'", "--bending 0.1x");
  expect_refused(scene, "--preview-size: expected WxH between 64x32 and 16384x16384, got '4294967360x600'",
                 "--preview-size 4294967360x600");
  expect_refused(scene, "--preview-size: expected WxH between 64x32 and 16384x16384, got '160x120junk'",
                 "--preview-size 160x120junk");
  expect_refused(scene, "--preview-size: expected WxH", "--preview-size +160x120");
}

TEST_F(SolveCommand, RefusesFeaturesOnOneLineOfTheMesh) {
  // Vertices of one generator line of the tube's cylinder (segment 0 of
  // consecutive rings): capsule(1, 0.25, 48, 64) numbers rings after 12 cap rings.
  json doc = scene_;
  doc["features"] = json::array();
  for (int ring = 20; ring < 26; ++ring)
    doc["features"].push_back({{"vertex", 1 + ring * 48}, {"pixel", {100.0 + 10 * ring, 100.0 + (ring % 3) * 15}}});
  expect_refused(write_scene(doc), "all features lie on one line on the mesh");
}

TEST_F(SolveCommand, RefusesAnOutputFolderThatWouldLoseFiles) {
  // The scene's own folder holds the inputs: replacing it would delete them.
  const Outcome in_place =
      run("solve " + (work_ / "scene" / "scene.json").string() + " --out " + (work_ / "scene").string(), work_);
  EXPECT_NE(in_place.code, 0);
  EXPECT_NE(in_place.err.find("choose another output folder"), std::string::npos) << in_place.err;
  EXPECT_TRUE(fs::exists(work_ / "scene" / "mesh.off"));
  const fs::path mine = work_ / "mine";
  fs::create_directories(mine);
  std::ofstream(mine / "notes.txt") << "keep me";
  const Outcome r = run("solve " + (work_ / "scene" / "scene.json").string() + " --out " + mine.string(), work_);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.err.find("is not an earlier morphotex output"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(mine / "notes.txt"));
}

// A photo whose alpha says nothing (opaque everywhere, as a JPEG) gets its
// subject from the scene's mask: the same mask as the lost alpha gives the
// same result as the photo with its alpha.
TEST_F(SolveCommand, AMaskGivesAnOpaquePhotoTheSubjectItsAlphaHad) {
  const fs::path dir = work_ / "scene";
  const morphotex::io::Image original = morphotex::io::load_image((dir / "photo.png").string(), false);
  morphotex::io::Image opaque = original, mask = original;
  for (std::size_t k = 0; k < original.rgba.size(); k += 4) {
    opaque.rgba[k + 3] = 255;
    const std::uint8_t v = original.rgba[k + 3] >= 128 ? 255 : 0;
    mask.rgba[k] = mask.rgba[k + 1] = mask.rgba[k + 2] = v;
    mask.rgba[k + 3] = 255;
  }
  morphotex::io::save_png((dir / "opaque.png").string(), opaque);
  morphotex::io::save_png((dir / "subject.png").string(), mask);
  const auto solve = [&](const json& doc, const std::string& name) {
    std::ofstream(dir / (name + ".json")) << doc.dump();
    const Outcome r = run("solve " + (dir / (name + ".json")).string() + " --out " + (work_ / name).string(), work_);
    EXPECT_EQ(r.code, 0) << r.err;
    return json::parse(slurp(work_ / name / "report.json"));
  };
  const json with_alpha = solve(scene_, "alpha");
  json doc = scene_;
  doc["image"] = "opaque.png";
  const json without = solve(doc, "opaque");
  doc["mask"] = "subject.png";
  const json masked = solve(doc, "masked");
  // Without the subject the whole photo is the silhouette the result is compared with.
  EXPECT_LT(without["silhouette_iou"].get<double>(), with_alpha["silhouette_iou"].get<double>() - 0.2);
  EXPECT_EQ(masked["textured_faces"], with_alpha["textured_faces"]);
  ASSERT_TRUE(masked.contains("silhouette_iou"));
  EXPECT_NEAR(masked["silhouette_iou"].get<double>(), with_alpha["silhouette_iou"].get<double>(), 1e-9);
  EXPECT_NEAR(masked["reprojection_error"]["mean"].get<double>(), with_alpha["reprojection_error"]["mean"].get<double>(),
              1e-9);
  // The photo written beside the result carries the subject as its alpha.
  const morphotex::io::Image written = morphotex::io::load_image((work_ / "masked" / "photo.png").string(), false);
  ASSERT_TRUE(written.has_alpha);
  EXPECT_EQ(written.alpha(), morphotex::io::load_image((work_ / "alpha" / "photo.png").string(), false).alpha());
}

TEST_F(SolveCommand, AScenesSeveralPhotosGiveAMaterialAndTextureCoordinatesEachAndAReportEach) {
  fs::copy_file(work_ / "scene" / scene_["image"].get<std::string>(), work_ / "scene" / "again.png");
  json doc = {{"mesh", scene_["mesh"]},
              {"photos",
               {{{"image", scene_["image"]}, {"features", scene_["features"]}},
                {{"image", "again.png"}, {"features", scene_["features"]}}}},
              {"params", {{"iterations", 3}}}};
  const fs::path out = work_ / "out";
  const Outcome r = run("solve " + write_scene(doc).string() + " --out " + out.string() + " --glb --no-preview", work_);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("24 features in 2 photos (12 + 12)"), std::string::npos) << r.out;

  // Everything on one atlas: a face's corners take the atlas's vt, each photo's faces under its material.
  const std::string obj = slurp(out / "result.obj");
  std::istringstream lines(obj);
  std::string line;
  long vertices = 0, coordinates = 0;
  std::string material;
  std::map<std::string, int> faces_under;
  std::vector<std::array<long, 3>> photo_corners;
  while (std::getline(lines, line)) {
    if (line.rfind("v ", 0) == 0) ++vertices;
    if (line.rfind("vt ", 0) == 0) ++coordinates;
    if (line.rfind("usemtl ", 0) == 0) material = line.substr(7);
    if (line.rfind("f ", 0) == 0) {
      ++faces_under[material];
      std::istringstream corners(line.substr(2));
      std::string corner;
      while (corners >> corner) {
        const auto slash = corner.find('/'), second = corner.find('/', slash + 1);
        if (material == "untextured") {
          EXPECT_EQ(second, slash + 1) << line;
          continue;
        }
        const long v = std::stol(corner.substr(0, slash)), t = std::stol(corner.substr(slash + 1, second - slash - 1));
        photo_corners.push_back({v, t, std::stol(material.substr(5))});
      }
    }
  }
  EXPECT_GT(faces_under["photo0"], 0);
  for (const auto& [name, count] : faces_under)
    EXPECT_TRUE(name == "photo0" || name == "photo1" || name == "untextured") << name;
  for (const auto& [v, t, photo] : photo_corners) EXPECT_TRUE(t >= 1 && t <= coordinates) << v << "/" << t;
  EXPECT_GT(coordinates, 0);
  const std::string mtl = slurp(out / "result.mtl");
  EXPECT_NE(mtl.find("newmtl photo0\n"), std::string::npos) << mtl;
  EXPECT_NE(mtl.find("newmtl photo1\n"), std::string::npos) << mtl;
  EXPECT_EQ(mtl.find("map_Kd photo"), std::string::npos) << "every material on the atlas: " << mtl;
  EXPECT_NE(mtl.find("map_Kd atlas.png"), std::string::npos) << mtl;
  EXPECT_GT(morphotex::io::load_image((out / "atlas.png").string()).width, 0);
  EXPECT_TRUE(fs::exists(out / "photo0.png"));
  EXPECT_TRUE(fs::exists(out / "photo1.png"));
  EXPECT_TRUE(fs::exists(out / "result.glb"));

  const json report = json::parse(slurp(out / "report.json"));
  ASSERT_EQ(report["photos"].size(), 2u);
  EXPECT_EQ(report["P"], 12) << "the top-level fields stay photo 0's";
  double share = 0;
  for (const auto& photo : report["photos"]) {
    EXPECT_EQ(photo["P"], 12);
    EXPECT_TRUE(photo.contains("reprojection_error"));
    EXPECT_TRUE(photo.contains("global_camera"));
    share += photo["textured_area"].get<double>();
  }
  EXPECT_NEAR(share, report["textured_area"].get<double>(), 1e-9);
  EXPECT_GT(share, 0.1);
  EXPECT_EQ(report["photos"][0]["reprojection_error"], report["reprojection_error"]);
}

TEST_F(SolveCommand, APhotosOwnCameraIsUsedUnlessGlobalCameraSaysFitIt) {
  fs::copy_file(work_ / "scene" / scene_["image"].get<std::string>(), work_ / "scene" / "again.png");
  const json camera = {{"M", {{300.0, 0.0, 0.0}, {0.0, -300.0, 0.0}}}, {"c", {400.0, 300.0}}};
  json doc = {{"mesh", scene_["mesh"]},
              {"photos",
               {{{"image", scene_["image"]}, {"features", scene_["features"]}},
                {{"image", "again.png"}, {"features", scene_["features"]}, {"camera", camera}}}},
              {"params", {{"iterations", 2}}}};
  const fs::path scene = write_scene(doc);
  const Outcome given = run("solve " + scene.string() + " --out " + (work_ / "given").string() + " --no-preview", work_);
  ASSERT_EQ(given.code, 0) << given.err;
  const json a = json::parse(slurp(work_ / "given" / "report.json"));
  EXPECT_EQ(a["photos"][1]["global_camera"]["c"], camera["c"]);
  const Outcome fitted = run("solve " + scene.string() + " --out " + (work_ / "fitted").string() +
                                 " --global-camera robust --no-preview",
                             work_);
  ASSERT_EQ(fitted.code, 0) << fitted.err;
  const json b = json::parse(slurp(work_ / "fitted" / "report.json"));
  EXPECT_NE(b["photos"][1]["global_camera"]["c"], camera["c"]);
  EXPECT_EQ(b["photos"][1]["global_camera"], b["photos"][0]["global_camera"]) << "the same photo, fitted alike";
}

// --fill colours what the photo does not reach: material "fill" on the atlas,
// each filled face with corners of its own there; the report says how much.
TEST_F(SolveCommand, FillColoursWhatThePhotoDoesNotReach) {
  const fs::path out = work_ / "out";
  const std::string scene = (work_ / "scene" / "scene.json").string();
  ASSERT_EQ(run("solve " + scene + " --out " + out.string() + " --iterations 2 --no-preview", work_).code, 0);
  const json plain = json::parse(slurp(out / "report.json"));
  EXPECT_FALSE(plain.contains("filled_area")) << "a single-photo report without --fill is as it was";
  EXPECT_FALSE(plain.contains("untextured_area"));
  EXPECT_FALSE(fs::exists(out / "atlas.png")) << "one photo without a fill: no atlas";
  EXPECT_NE(slurp(out / "result.mtl").find("map_Kd photo.png"), std::string::npos);

  const Outcome r = run("solve " + scene + " --out " + out.string() + " --iterations 2 --no-preview --fill --glb", work_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json report = json::parse(slurp(out / "report.json"));
  EXPECT_GT(report["filled_area"].get<double>(), 0.3) << "one photo leaves the far side to the fill";
  EXPECT_LT(report["untextured_area"].get<double>(), 1e-9);
  const morphotex::io::Image atlas = morphotex::io::load_image((out / "atlas.png").string());
  EXPECT_GT(atlas.width, 0);
  EXPECT_FALSE(fs::exists(out / "fill.png")) << "the fill is on the atlas";
  const std::string mtl = slurp(out / "result.mtl");
  EXPECT_NE(mtl.find("newmtl fill\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd atlas.png"), std::string::npos) << mtl;
  EXPECT_NE(mtl.find("newmtl photo\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\nmap_Kd atlas.png"), std::string::npos) << mtl;
  // The filled faces follow "usemtl fill" with three texture coordinates of their own each.
  std::istringstream obj(slurp(out / "result.obj"));
  std::string line, material;
  long long texcoords = 0, filled_faces = 0;
  std::set<long long> fill_coordinates, photo_coordinates;
  while (std::getline(obj, line)) {
    if (line.rfind("vt ", 0) == 0) ++texcoords;
    if (line.rfind("usemtl ", 0) == 0) material = line.substr(7);
    if (line.rfind("f ", 0) == 0 && material != "untextured") {
      long long a = 0, ta = 0, b = 0, tb = 0, c = 0, tc = 0;
      ASSERT_EQ(std::sscanf(line.c_str(), "f %lld/%lld/%*d %lld/%lld/%*d %lld/%lld/", &a, &ta, &b, &tb, &c, &tc), 6) << line;
      auto& set = material == "fill" ? fill_coordinates : photo_coordinates;
      filled_faces += material == "fill";
      set.insert({ta, tb, tc});
    }
  }
  EXPECT_GT(filled_faces, 0);
  EXPECT_EQ(static_cast<long long>(fill_coordinates.size()), 3 * filled_faces);
  for (long long t : fill_coordinates) EXPECT_EQ(photo_coordinates.count(t), 0u) << "vt " << t << " shared";
  EXPECT_EQ(texcoords, static_cast<long long>(fill_coordinates.size() + photo_coordinates.size()));
  EXPECT_EQ(slurp(out / "result.glb").substr(0, 4), "glTF");
}

// The deformation's anchor raise is found by the solve, not before it: the
// command printed and recorded only the warnings it had before the first step.
TEST_F(SolveCommand, AWarningTheSolveFindsIsPrintedAndRecorded) {
  // Needles (as in core/slivers_test.cpp) under a bending weight 1000 times the default, whose rows outweigh the anchor.
  morphotex::core::Mesh mesh = morphotex::testing::capped_sphere(1, 7, 1e-3);
  for (int k = 0; k < 3; ++k) mesh = morphotex::core::midpoint_subdivide(mesh);
  morphotex::io::save_mesh((work_ / "scene" / "needles.off").string(), mesh);
  json doc = json::parse(slurp(work_ / "scene" / "scene.json"));
  doc["mesh"] = "needles.off";
  doc["features"] = json::array();
  const Eigen::MatrixXd N = morphotex::core::vertex_normals(mesh.V, mesh.F);
  std::vector<int> front;
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    if (N(v, 2) > 0.3) front.push_back(static_cast<int>(v));
  for (int v : morphotex::core::farthest_point_samples(mesh.V, front, 24)) {
    const Eigen::Vector3d p = mesh.V.row(v).transpose();
    doc["features"].push_back({{"vertex", v},
                               {"pixel", {400 + 200 * (p.x() + 0.05 * std::sin(3 * p.y())),
                                          300 - 200 * (p.y() + 0.05 * std::cos(2 * p.x()))}}});
  }
  std::ofstream(work_ / "scene" / "needles.json") << doc.dump(2);
  const fs::path out = work_ / "out";
  const std::string scene = (work_ / "scene" / "needles.json").string();
  // Whether this machine's factorisation needs the raise at all depends on rounding: ask the solver itself.
  {
    const morphotex::io::Scene loaded = morphotex::io::load_scene(scene);
    morphotex::core::SolverParams params;
    morphotex::io::apply_scene_params(loaded, params);
    params.bending = 10;
    morphotex::core::Solver solver(morphotex::io::to_problem(loaded), params);
    (void)solver.step();
    bool raised = false;
    for (const std::string& w : solver.warnings()) raised |= w.find("anchor was raised") != std::string::npos;
    if (!raised) GTEST_SKIP() << "the factorisation held without a raise on this machine";
  }
  const Outcome r = run("solve " + scene + " --out " + out.string() + " --iterations 3 --bending 10", work_);
  ASSERT_EQ(r.code, 0) << r.err;
  const json report = json::parse(slurp(out / "report.json"));
  std::string recorded;
  for (const auto& w : report["warnings"]) recorded += w.get<std::string>() + "\n";
  EXPECT_NE(recorded.find("its anchor was raised"), std::string::npos) << recorded;
  EXPECT_NE(r.out.find("warning: the deformation's system was not positive definite at vertex "), std::string::npos)
      << r.out;
}
