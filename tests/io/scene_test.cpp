#include "core/error.h"
#include "core/synthetic_scene.h"
#include "io/image.h"
#include "io/mesh_io.h"
#include "io/scene.h"
#include "io/subject_mask.h"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <iterator>
#include <random>
#include <regex>

#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace morphotex;

namespace {

fs::path fresh_folder(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("morphotex_io_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

} // namespace

TEST(MeshIo, RoundTripKeepsVertexOrder) {
  const fs::path dir = fresh_folder("mesh");
  const auto scene = core::make_bent_tube_scene({.segments = 16, .rings = 8});
  for (const char* ext : {".off", ".obj", ".ply", ".stl"}) {
    const std::string path = (dir / (std::string("tube") + ext)).string();
    io::save_mesh(path, scene.problem.mesh);
    const core::Mesh back = io::load_mesh(path);
    ASSERT_EQ(back.vertex_count(), scene.problem.mesh.vertex_count()) << ext;
    ASSERT_EQ(back.face_count(), scene.problem.mesh.face_count()) << ext;
    // STL is a triangle soup: its vertices are numbered in order of first use.
    if (std::string(ext) != ".stl") {
      EXPECT_LT((back.V - scene.problem.mesh.V).cwiseAbs().maxCoeff(), 1e-5) << ext;
    }
  }
  fs::remove_all(dir);
}

TEST(MeshIo, QuadsAreSplitIntoTriangles) {
  const fs::path dir = fresh_folder("quads");
  std::ofstream(dir / "quad.off") << "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
  const core::Mesh m = io::load_mesh((dir / "quad.off").string());
  EXPECT_EQ(m.face_count(), 2);
  fs::remove_all(dir);
}

TEST(SceneIo, SaveAndLoadRoundTrip) {
  const fs::path dir = fresh_folder("scene");
  const auto synthetic = core::make_bent_tube_scene({.segments = 24, .rings = 16, .width = 320, .height = 240});
  io::save_mesh((dir / "m.off").string(), synthetic.problem.mesh);
  io::Image photo{320, 240, synthetic.rgba, true};
  io::save_png((dir / "p.png").string(), photo);
  io::Scene scene;
  scene.mesh_entry = "m.off";
  scene.image_entry = "p.png";
  for (const auto& f : synthetic.problem.features) scene.features.push_back({f.point.vertices(0), {}, {1, 0, 0}, f.pixel, ""});
  scene.features[1] = {{}, 3, Eigen::Vector3d(0.25, 0.25, 0.5), Eigen::Vector2d(100.5, 120.25), "left eye"};
  core::SolverParams tuned;
  tuned.alpha = 0.7;
  tuned.beta = 1.5;
  tuned.epsilon = 0.003;
  tuned.iterations = 33;
  tuned.outline = 0.8;
  tuned.outline_max_pairs = 200;
  tuned.deform_mode = core::DeformMode::SrArap;
  io::keep_params(tuned, scene); // what the viewer's save keeps
  io::save_scene((dir / "s.json").string(), scene);
  const io::Scene back = io::load_scene((dir / "s.json").string());
  ASSERT_EQ(back.features.size(), scene.features.size());
  EXPECT_EQ(*back.features[0].vertex, *scene.features[0].vertex);
  EXPECT_EQ(*back.features[1].face, 3);
  EXPECT_EQ(back.features[1].bary, scene.features[1].bary);
  EXPECT_EQ(back.features[1].pixel, scene.features[1].pixel);
  EXPECT_EQ(back.features[1].name, "left eye");
  EXPECT_EQ(back.features[0].name, "");
  EXPECT_DOUBLE_EQ(*back.params.value("alpha"), 0.7);
  core::SolverParams restored;
  io::apply_scene_params(back, restored);
  EXPECT_DOUBLE_EQ(restored.beta, 1.5);
  EXPECT_DOUBLE_EQ(restored.epsilon, 0.003);
  EXPECT_EQ(restored.iterations, 33);
  EXPECT_DOUBLE_EQ(restored.outline, 0.8);
  EXPECT_EQ(restored.outline_max_pairs, 200);
  EXPECT_EQ(restored.deform_mode, core::DeformMode::SrArap) << "the mode is kept with the scene";
  EXPECT_TRUE(back.image.has_alpha);
  // Spelled as the command line's --deform; anything else is refused by name.
  std::string text;
  {
    std::ifstream in(dir / "s.json");
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  EXPECT_NE(text.find("\"deform\": \"sr-arap\""), std::string::npos) << text;
  const std::string bad = std::regex_replace(text, std::regex("\"sr-arap\""), "\"rigid\"");
  try {
    (void)io::parse_scene((dir / "s.json").string(), bad);
    ADD_FAILURE() << "an unknown mode was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("params.deform"), std::string::npos) << e.what();
  }
  const core::Problem problem = io::to_problem(back);
  EXPECT_EQ(problem.alpha.size(), 320u * 240u);
  EXPECT_EQ(problem.features[1].point.vertices, synthetic.problem.mesh.F.row(3).transpose());
  fs::remove_all(dir);
}

TEST(SceneIo, SceneBeingAuthoredLoadsWithoutASolvableFeatureSet) {
  const fs::path dir = fresh_folder("authoring");
  const auto synthetic = core::make_bent_tube_scene({.segments = 16, .rings = 8, .width = 200, .height = 150});
  io::save_mesh((dir / "m.off").string(), synthetic.problem.mesh);
  io::save_png((dir / "p.png").string(), io::Image{200, 150, synthetic.rgba, true});
  std::ofstream(dir / "s.json") << R"({"mesh": "m.off", "image": "p.png", "features": [{"vertex": 3, "pixel": [10, 10]}]})";
  EXPECT_THROW((void)io::load_scene((dir / "s.json").string()), InputError);
  const io::Scene scene = io::load_scene((dir / "s.json").string(), false);
  EXPECT_EQ(scene.features.size(), 1u);
  // Index ranges are still checked.
  std::ofstream(dir / "bad.json") << R"({"mesh": "m.off", "image": "p.png", "features": [{"vertex": 99999, "pixel": [10, 10]}]})";
  EXPECT_THROW((void)io::load_scene((dir / "bad.json").string(), false), InputError);
  fs::remove_all(dir);
}

TEST(SceneIo, KnownCameraRoundTripsAndReachesTheSolver) {
  const fs::path dir = fresh_folder("camera");
  const auto synthetic = core::make_bent_tube_scene({.segments = 16, .rings = 8, .width = 200, .height = 150});
  io::save_mesh((dir / "m.off").string(), synthetic.problem.mesh);
  io::save_png((dir / "p.png").string(), io::Image{200, 150, synthetic.rgba, true});
  std::ofstream(dir / "s.json")
      << R"({"mesh": "m.off", "image": "p.png", "features": [],
             "camera": {"M": [[100, 0, 0], [0, -100, 0]], "c": [100, 75]}})";
  io::Scene scene = io::load_scene((dir / "s.json").string(), false);
  ASSERT_TRUE(scene.params.camera.has_value());
  EXPECT_DOUBLE_EQ(scene.params.camera->M(1, 1), -100);
  EXPECT_DOUBLE_EQ(scene.params.camera->c(0), 100);
  core::SolverParams params;
  io::apply_scene_params(scene, params);
  ASSERT_TRUE(params.known_camera.has_value());
  EXPECT_DOUBLE_EQ(params.known_camera->M(0, 0), 100);
  io::save_scene((dir / "again.json").string(), scene);
  EXPECT_DOUBLE_EQ(io::load_scene((dir / "again.json").string(), false).params.camera->c(1), 75);

  // A camera with parallel rows sees nothing: refused, naming it.
  std::ofstream(dir / "flat.json")
      << R"({"mesh": "m.off", "image": "p.png", "features": [],
             "camera": {"M": [[1, 0, 0], [2, 0, 0]], "c": [0, 0]}})";
  try {
    (void)io::load_scene((dir / "flat.json").string(), false);
    ADD_FAILURE() << "a degenerate camera was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("flat.json: camera"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(ImageIo, TransparentBackgroundTakesTheNearestSubjectColour) {
  const fs::path dir = fresh_folder("bleed");
  // A red subject on the left half over a transparent white background.
  io::Image image{8, 4, std::vector<std::uint8_t>(8 * 4 * 4, 255), true};
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) {
      std::uint8_t* p = &image.rgba[4 * (y * 8 + x)];
      if (x < 4) p[0] = 200, p[1] = 10, p[2] = 20, p[3] = 255;
      else p[3] = 0;
    }
  io::save_png((dir / "cut.png").string(), image);
  const io::Image back = io::load_image((dir / "cut.png").string());
  ASSERT_TRUE(back.has_alpha);
  const std::uint8_t* far = &back.rgba[4 * (2 * 8 + 7)];
  EXPECT_EQ(far[0], 200);
  EXPECT_EQ(far[1], 10);
  EXPECT_EQ(far[3], 0); // still transparent: the silhouette is unchanged
  fs::remove_all(dir);
}

TEST(SubjectMask, PolygonsCoverThePixelsWhoseCentresTheyHold) {
  // A 10 x 10 square from (10, 10): exactly the pixels 10..19 in both axes.
  const std::vector<io::MaskPolygon> square{{{10, 10}, {20, 10}, {20, 20}, {10, 20}}};
  const std::vector<std::uint8_t> m = io::rasterize_polygons(square, 40, 30);
  int count = 0;
  for (int y = 0; y < 30; ++y)
    for (int x = 0; x < 40; ++x) {
      const bool in = m[static_cast<std::size_t>(y) * 40 + x] == 255;
      count += in;
      EXPECT_EQ(in, x >= 10 && x < 20 && y >= 10 && y < 20) << x << ", " << y;
    }
  EXPECT_EQ(count, 100);
  // A triangle reaching past the photo's border is clipped, its area kept inside.
  const std::vector<io::MaskPolygon> triangle{{{-50, 0}, {100, 0}, {100, 150}}};
  const auto t = io::rasterize_polygons(triangle, 100, 100);
  const long covered = std::count(t.begin(), t.end(), 255);
  // Inside the photo it leaves out the corner y > x + 50: 100^2 - 50^2 / 2.
  EXPECT_NEAR(double(covered), 8750.0, 60.0);
}

// A photo without alpha (as JPEG or RGB PNG) gets its subject from a mask
// file and drawn polygons; the scene writes both back.
TEST(SubjectMask, AMaskGivesAPhotoWithoutAlphaItsSubject) {
  const fs::path dir = fresh_folder("mask");
  const auto synthetic = core::make_bent_tube_scene({.segments = 16, .rings = 8, .width = 200, .height = 150});
  io::save_mesh((dir / "m.off").string(), synthetic.problem.mesh);
  // Opaque everywhere (save_png writes RGBA): the mask replaces the alpha, as for a JPEG's none.
  io::Image photo{200, 150, synthetic.rgba, false};
  for (std::size_t k = 0; k < photo.rgba.size(); k += 4) photo.rgba[k + 3] = 255;
  io::save_png((dir / "p.png").string(), photo);
  io::Image mask{200, 150, std::vector<std::uint8_t>(200 * 150 * 4, 0), false};
  for (int y = 0; y < 150; ++y)
    for (int x = 0; x < 50; ++x)
      for (int c = 0; c < 4; ++c) mask.rgba[4 * (static_cast<std::size_t>(y) * 200 + x) + c] = 255; // white left quarter
  io::save_png((dir / "mask.png").string(), mask);
  std::string features = "[";
  for (std::size_t j = 0; j < synthetic.problem.features.size(); ++j)
    features += (j ? "," : "") + std::string("{\"vertex\": ") + std::to_string(synthetic.problem.features[j].point.vertices(0)) +
                ", \"pixel\": [" + std::to_string(synthetic.problem.features[j].pixel.x()) + ", " +
                std::to_string(synthetic.problem.features[j].pixel.y()) + "]}";
  features += "]";
  const auto write = [&](const std::string& name, const std::string& mask_entry) {
    std::ofstream(dir / name) << R"({"mesh": "m.off", "image": "p.png", "features": )" << features
                              << ", \"mask\": " << mask_entry << "}";
    return (dir / name).string();
  };

  const io::Scene from_file = io::load_scene(write("file.json", R"("mask.png")"));
  ASSERT_TRUE(from_file.image.has_alpha);
  const std::vector<std::uint8_t> a = from_file.image.alpha();
  EXPECT_EQ(a[10], 255);
  EXPECT_EQ(a[100], 0);
  EXPECT_EQ(std::count(a.begin(), a.end(), 255), 50 * 150);
  EXPECT_EQ(io::to_problem(from_file).alpha.size(), 200u * 150u) << "the solver gets the mask as the silhouette";
  // The colours under the new background are the subject's, the photo's own are kept beside.
  EXPECT_EQ(from_file.photo.rgba[4 * 100], photo.rgba[4 * 100]);

  // Polygons unite with the file; written back, they read the same.
  io::Scene both = io::load_scene(
      write("both.json", R"({"file": "mask.png", "polygons": [[[100, 0], [110, 0], [110, 10], [100, 10]]]})"));
  EXPECT_EQ(std::count(both.image.rgba.begin() + 3, both.image.rgba.end(), 255) > 0, true);
  const std::vector<std::uint8_t> b = both.image.alpha();
  EXPECT_EQ(std::count(b.begin(), b.end(), 255), 50 * 150 + 100);
  io::save_scene((dir / "again.json").string(), both);
  const io::Scene again = io::load_scene((dir / "again.json").string());
  EXPECT_EQ(again.mask.file_entry, "mask.png");
  ASSERT_EQ(again.mask.polygons.size(), 1u);
  EXPECT_EQ(again.mask.polygons[0][2], Eigen::Vector2d(110, 10));
  EXPECT_EQ(again.image.alpha(), b);

  // Drawn later (the viewer): update_subject composes again.
  both.mask.polygons.clear();
  io::update_subject(both);
  EXPECT_EQ(both.image.alpha(), a);

  // Refused with the file, polygon and point named.
  const auto refused = [&](const std::string& entry, const std::string& expected) {
    try {
      (void)io::load_scene(write("bad.json", entry));
      ADD_FAILURE() << entry << " was read";
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  io::save_png((dir / "small.png").string(), io::Image{20, 15, std::vector<std::uint8_t>(20 * 15 * 4, 255), false});
  refused(R"("small.png")", "small.png: the mask is 20 x 15 pixels, but the photo is 200 x 150");
  refused(R"("none.png")", "none.png: mask not found");
  refused(R"({"polygons": [[[0, 0], [1, 0]]]})", "mask polygon 0 must be an array of at least 3 points");
  refused(R"({"polygons": [[[0, 0], [1, 0], [1, "a"]]]})", "mask polygon 0 point 2");
  refused(R"({"polygons": [[[0, -1e308], [1, 0], [1e308, 1e308]]]})", "mask polygon 0 point 0 is -1e+308 pixels");
  refused("12", "bad.json: mask must be a file name");
  fs::remove_all(dir);
}

// The scanline fill over an edge table against the even-odd rule at every
// pixel centre, on random polygons that cross themselves and the border.
TEST(MaskRaster, EdgeTableFillMatchesTheEvenOddRuleAtEveryPixelCentre) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> coordinate(-10.0, 70.0);
  const int width = 61, height = 47;
  for (int trial = 0; trial < 40; ++trial) {
    io::MaskPolygon polygon;
    const int points = 3 + trial % 9;
    for (int k = 0; k < points; ++k) {
      // Some points on pixel-centre rows and columns: the half-open rule's cases.
      const double x = trial % 3 == 0 ? std::round(coordinate(random)) + 0.5 : coordinate(random);
      const double y = trial % 4 == 0 ? std::round(coordinate(random)) + 0.5 : coordinate(random);
      polygon.emplace_back(x, y);
    }
    const std::vector<std::uint8_t> mask = io::rasterize_polygons({polygon}, width, height);
    for (int y = 0; y < height; ++y)
      for (int x = 0; x < width; ++x) {
        const double px = x + 0.5, py = y + 0.5;
        bool inside = false;
        for (std::size_t k = 0; k < polygon.size(); ++k) {
          const auto& a = polygon[k];
          const auto& b = polygon[(k + 1) % polygon.size()];
          if ((a.y() <= py) == (b.y() <= py)) continue;
          const double cross = a.x() + (py - a.y()) * (b.x() - a.x()) / (b.y() - a.y());
          if (px >= cross) inside = !inside; // crossings left of the centre: x + 0.5 in [left, right)
        }
        ASSERT_EQ(mask[static_cast<std::size_t>(y) * width + x] != 0, inside)
            << "trial " << trial << " pixel " << x << ", " << y;
      }
  }
}

// Parameters from the viewer's float sliders were saved as 0.6000000238418579.
TEST(SceneIo, ParametersFromFloatSlidersAreSavedAsTheirShortestDecimal) {
  io::Scene scene;
  scene.mesh_entry = "mesh.off";
  scene.image_entry = "photo.png";
  scene.params.values["alpha"] = static_cast<double>(0.6f);
  scene.params.values["beta"] = static_cast<double>(1.7f);
  scene.params.values["epsilon"] = 0.01; // a double typed by hand stays as it is
  const std::string text = io::scene_to_json(scene).dump();
  EXPECT_NE(text.find("\"alpha\":0.6,"), std::string::npos) << text;
  EXPECT_NE(text.find("\"beta\":1.7,"), std::string::npos) << text;
  EXPECT_NE(text.find("\"epsilon\":0.01"), std::string::npos) << text;
  EXPECT_EQ(static_cast<float>(io::scene_to_json(scene)["params"]["alpha"].get<double>()), 0.6f);
}

TEST(SceneIo, SeveralPhotosRoundTripAndOnePhotoIsWrittenAsAlways) {
  const fs::path dir = fresh_folder("photos");
  const auto front = core::make_bent_tube_scene({.segments = 24, .rings = 16, .width = 320, .height = 240});
  auto side_options = core::SyntheticSceneOptions{.segments = 24, .rings = 16, .width = 200, .height = 160};
  side_options.yaw_degrees = 90;
  const auto side = core::make_bent_tube_scene(side_options);
  io::save_mesh((dir / "m.off").string(), front.problem.mesh);
  io::save_png((dir / "front.png").string(), io::Image{320, 240, front.rgba, true});
  io::save_png((dir / "side.png").string(), io::Image{200, 160, side.rgba, true});
  const auto features = [](const core::Problem& p) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& f : p.features)
      list.push_back({{"vertex", f.point.vertices(0)}, {"pixel", {f.pixel.x(), f.pixel.y()}}});
    return list;
  };
  nlohmann::json doc = {
      {"mesh", "m.off"},
      {"photos",
       {{{"image", "front.png"}, {"features", features(front.problem)}},
        {{"image", "side.png"},
         {"features", features(side.problem)},
         {"camera", {{"M", {{100, 0, 0}, {0, -100, 0}}}, {"c", {100, 80}}}}}}},
      {"params", {{"alpha", 0.6}}}};
  std::ofstream(dir / "two.json") << doc.dump(1);
  const io::Scene scene = io::load_scene((dir / "two.json").string());
  ASSERT_EQ(scene.photo_count(), 2);
  EXPECT_EQ(scene.more_photos[0].image.width, 200);
  EXPECT_EQ(scene.more_photos[0].features.size(), side.problem.features.size());
  ASSERT_TRUE(scene.more_photos[0].camera);
  EXPECT_FALSE(scene.params.camera) << "photo 0 has no camera of its own";
  const core::Problem problem = io::to_problem(scene);
  ASSERT_EQ(problem.photo_count(), 2);
  EXPECT_EQ(problem.photo(1).image_height, 160);
  EXPECT_EQ(problem.photo(1).alpha.size(), 200u * 160u);
  core::SolverParams params;
  io::apply_scene_params(scene, params);
  ASSERT_EQ(params.more_photos.size(), 1u);
  EXPECT_EQ(params.photo(1).known_camera->c, Eigen::Vector2d(100, 80));
  EXPECT_DOUBLE_EQ(params.photo(1).beta, params.beta);
  EXPECT_EQ(scene.input_files().size(), 4u); // scene, mesh, two photos

  // Saved with its photos, read back the same.
  io::save_scene((dir / "again.json").string(), scene);
  const nlohmann::json saved = nlohmann::json::parse(std::ifstream(dir / "again.json"));
  EXPECT_FALSE(saved.contains("image"));
  ASSERT_EQ(saved["photos"].size(), 2u);
  EXPECT_EQ(saved["photos"][1]["image"], "side.png");
  EXPECT_TRUE(saved["photos"][1].contains("camera"));
  const io::Scene back = io::load_scene((dir / "again.json").string());
  EXPECT_EQ(back.more_photos[0].features.size(), scene.more_photos[0].features.size());

  // One photo in "photos" is saved in the single-photo form, key for key.
  nlohmann::json one = doc;
  one["photos"].erase(1);
  std::ofstream(dir / "one.json") << one.dump();
  io::save_scene((dir / "one-saved.json").string(), io::load_scene((dir / "one.json").string()));
  nlohmann::json single = {{"mesh", "m.off"}, {"image", "front.png"}, {"features", features(front.problem)},
                           {"params", {{"alpha", 0.6}}}};
  std::ofstream(dir / "single.json") << single.dump();
  io::save_scene((dir / "single-saved.json").string(), io::load_scene((dir / "single.json").string()));
  std::ifstream a(dir / "one-saved.json"), b(dir / "single-saved.json");
  const std::string text_a{std::istreambuf_iterator<char>(a), {}}, text_b{std::istreambuf_iterator<char>(b), {}};
  EXPECT_EQ(text_a, text_b);
  EXPECT_EQ(text_a.find("photos"), std::string::npos);

  // Errors name the photo; the two forms do not mix.
  const auto refused = [&](nlohmann::json bad, const std::string& expected) {
    std::ofstream(dir / "bad.json") << bad.dump();
    try {
      (void)io::load_scene((dir / "bad.json").string());
      ADD_FAILURE() << "taken: " << bad.dump();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  nlohmann::json bad = doc;
  bad["photos"][1]["features"][3]["vertex"] = 100000;
  refused(bad, "photo 1, feature 3: vertex 100000 is out of range");
  bad = doc;
  bad["photos"][1]["features"][2]["pixel"] = {500, 10};
  refused(bad, "photo 1, feature 2: pixel");
  bad = doc;
  bad["image"] = "front.png";
  refused(bad, "\"image\" belongs in an entry of \"photos\"");
  bad = doc;
  bad["photos"] = nlohmann::json::array();
  refused(bad, "\"photos\" must be an array of at least one photo");
  bad = doc;
  bad["photos"][1].erase("image");
  refused(bad, "photo 1, \"image\" must be a file name");
  fs::remove_all(dir);
}

namespace {

/// The bent-tube scene's mesh and photo in `dir`, and the "features" list of its scene.
nlohmann::json write_tube(const fs::path& dir, const core::SyntheticScene& tube) {
  io::save_mesh((dir / "m.off").string(), tube.problem.mesh);
  io::save_png((dir / "front.png").string(),
               io::Image{tube.problem.image_width, tube.problem.image_height, tube.rgba, true});
  nlohmann::json list = nlohmann::json::array();
  for (const auto& f : tube.problem.features)
    list.push_back({{"vertex", f.point.vertices(0)}, {"pixel", {f.pixel.x(), f.pixel.y()}}, {"name", "f"}});
  return list;
}

} // namespace

TEST(SceneIo, AMirroredPhotoIsItsSourceFlippedWithTheFeaturesOnTheSymmetricPoints) {
  const fs::path dir = fresh_folder("mirror");
  const auto tube = core::make_bent_tube_scene({.segments = 24, .rings = 16, .width = 320, .height = 240});
  // The capsule is symmetric across every plane through its axis: the
  // scene says which one, the plane of the photo's bend (z), which the
  // photo sees from one side.
  const Eigen::MatrixXd& V = tube.problem.mesh.V;
  const Eigen::Vector3d n = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d middle = (V.colwise().maxCoeff() + V.colwise().minCoeff()).transpose() / 2;
  const double offset = n.dot(middle);
  const nlohmann::json doc = {
      {"mesh", "m.off"},
      {"photos", {{{"image", "front.png"}, {"features", write_tube(dir, tube)}}, {{"mirror_of", 0}}}},
      {"symmetry", {{"plane", {n.x(), n.y(), n.z(), offset}}}}};
  std::ofstream(dir / "mirror.json") << doc.dump(1);
  const io::Scene scene = io::load_scene((dir / "mirror.json").string());
  ASSERT_EQ(scene.photo_count(), 2);
  const io::ScenePhoto& source = scene;
  const io::ScenePhoto& mirror = scene.more_photos[0];
  ASSERT_EQ(mirror.image.width, 320);
  ASSERT_EQ(mirror.image.height, 240);
  for (const auto [x, y] : {std::pair{0, 0}, std::pair{17, 100}, std::pair{160, 120}, std::pair{319, 239}})
    for (int c = 0; c < 4; ++c)
      EXPECT_EQ(mirror.image.rgba[(y * 320 + x) * 4 + c], source.image.rgba[(y * 320 + (319 - x)) * 4 + c]);
  ASSERT_EQ(mirror.features.size(), source.features.size());
  ASSERT_TRUE(scene.symmetry);
  EXPECT_FALSE(scene.symmetry->detected);
  EXPECT_GT(scene.symmetry->symmetry.matched, 0.99);
  const core::SymmetryPlane plane{n, offset};
  const auto points = io::to_features(scene, source), images = io::to_features(scene, mirror);
  const double diag = (scene.mesh.V.colwise().maxCoeff() - scene.mesh.V.colwise().minCoeff()).norm();
  for (std::size_t j = 0; j < points.size(); ++j) {
    EXPECT_DOUBLE_EQ(images[j].pixel.x(), 320 - points[j].pixel.x());
    EXPECT_DOUBLE_EQ(images[j].pixel.y(), points[j].pixel.y());
    const Eigen::Vector3d reflected = plane.reflect(points[j].point.position(scene.mesh.V));
    EXPECT_LT((images[j].point.position(scene.mesh.V) - reflected).norm(), 0.01 * diag) << "feature " << j;
    EXPECT_EQ(mirror.features[j].name, "f");
  }
  EXPECT_EQ(scene.input_files().size(), 3u) << "a mirror reads no file of its own";
  {
    // A plane written with huge numbers is the same plane.
    nlohmann::json big = doc;
    big["symmetry"]["plane"] = {0.0, 0.0, 1e300, offset * 1e300};
    std::ofstream(dir / "big.json") << big.dump(1);
    const io::Scene read = io::parse_scene((dir / "big.json").string(), big.dump());
    ASSERT_TRUE(read.symmetry_plane);
    EXPECT_NEAR(read.symmetry_plane->normal.z(), 1.0, 1e-12);
    EXPECT_NEAR(read.symmetry_plane->offset, offset, 1e-9);
  }

  // Saved as the entry it was, read back the same.
  io::save_scene((dir / "again.json").string(), scene);
  const nlohmann::json saved = nlohmann::json::parse(std::ifstream(dir / "again.json"));
  EXPECT_EQ(saved["photos"][1], nlohmann::json({{"mirror_of", 0}}));
  ASSERT_TRUE(saved.contains("symmetry"));
  const io::Scene back = io::load_scene((dir / "again.json").string());
  ASSERT_EQ(back.more_photos[0].features.size(), mirror.features.size());
  EXPECT_EQ(back.more_photos[0].features[3].face, mirror.features[3].face);

  // The mirrored photo textures the side photo 0 cannot see.
  core::SolverParams params;
  io::apply_scene_params(scene, params);
  core::Solver solver(io::to_problem(scene), params);
  std::optional<core::Snapshot> snap;
  while (!solver.converged() && solver.iteration() < 10) snap = solver.step();
  ASSERT_TRUE(snap);
  const Eigen::Vector3d towards_photo = -snap->global_camera.view_direction().normalized();
  const Eigen::Vector3d towards_mirror = -snap->global_camera_of(1).view_direction().normalized();
  int far = 0, far_mirrored = 0, far_first = 0, near = 0, near_first = 0;
  for (Eigen::Index f = 0; f < scene.mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = snap->V.row(scene.mesh.F(f, 0)), b = snap->V.row(scene.mesh.F(f, 1)),
                          c = snap->V.row(scene.mesh.F(f, 2));
    const Eigen::Vector3d normal = (b - a).cross(c - a).normalized();
    const double facing = normal.dot(towards_photo);
    const int photo = snap->face_photo[static_cast<std::size_t>(f)];
    if (facing < -0.3 && normal.dot(towards_mirror) > 0.5) ++far, far_mirrored += photo == 1;
    if (facing < -0.3) far_first += photo == 0;
    if (facing > 0.5) ++near, near_first += photo == 0;
  }
  ASSERT_GT(far, 20);
  EXPECT_GT(far_mirrored, 0.8 * far) << far_mirrored << " of " << far << " faces turned away from photo 0 and towards its mirror";
  EXPECT_GT(near_first, 0.8 * near) << near_first << " of " << near << " faces facing photo 0";
  EXPECT_EQ(far_first, 0) << "photo 0 sees none of the faces turned away from it";
  fs::remove_all(dir);
}

TEST(SceneIo, AMirrorThatCannotBeIsRefusedSayingWhy) {
  const fs::path dir = fresh_folder("mirror_refused");
  const auto tube = core::make_bent_tube_scene({.segments = 24, .rings = 16, .width = 320, .height = 240});
  const nlohmann::json features = write_tube(dir, tube);
  const auto refused = [&](const nlohmann::json& bad, const std::string& expected) {
    std::ofstream(dir / "bad.json") << bad.dump();
    try {
      (void)io::load_scene((dir / "bad.json").string());
      ADD_FAILURE() << "taken: " << bad.dump();
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.json"), std::string::npos) << e.what();
    }
  };
  const nlohmann::json front = {{"image", "front.png"}, {"features", features}};
  refused({{"mesh", "m.off"}, {"photos", {{{"mirror_of", 0}}}}}, "photo 0, \"mirror_of\": the first photo");
  refused({{"mesh", "m.off"}, {"photos", {front, {{"mirror_of", 1}}}}}, "must name an earlier photo (0 to 0), not 1");
  refused({{"mesh", "m.off"}, {"photos", {front, {{"mirror_of", 0}}, {{"mirror_of", 1}}}}},
          "photo 2, \"mirror_of\": photo 1 is a mirror itself; mirror photo 0 instead");
  refused({{"mesh", "m.off"}, {"photos", {front, {{"mirror_of", 0}, {"image", "front.png"}}}}},
          "\"image\" comes from photo 0 in a mirrored photo");
  refused({{"mesh", "m.off"}, {"photos", {front, {{"mirror_of", 0}}}}, {"symmetry", {{"plane", {0, 0, 0, 1}}}}},
          "symmetry.plane: its normal (the first three numbers) is zero");
  // A plane across the tube's length, past its end, maps none of it onto itself.
  const Eigen::MatrixXd& V = tube.problem.mesh.V;
  const double across = V.col(0).maxCoeff() + 0.1 * (V.col(0).maxCoeff() - V.col(0).minCoeff());
  refused({{"mesh", "m.off"}, {"photos", {front, {{"mirror_of", 0}}}}, {"symmetry", {{"plane", {1, 0, 0, across}}}}},
          "the mesh is not symmetric enough: the scene's symmetry plane maps");
  fs::remove_all(dir);
}

// "up", the model's vertical, is read (any length, rounded numbers), written
// back as a unit vector, absent where not given; a zero vertical is refused.
TEST(SceneIo, TheModelsVerticalIsReadAndWrittenBack) {
  const std::string base = R"({"mesh": "m.off", "image": "p.png", "features": [])";
  const io::Scene plain = io::parse_scene("/tmp/s.json", base + "}");
  EXPECT_FALSE(plain.up);
  EXPECT_FALSE(io::scene_to_json(plain).contains("up"));
  const io::Scene tall = io::parse_scene("/tmp/s.json", base + R"(, "up": [0, 0.0, 2.5]})");
  ASSERT_TRUE(tall.up);
  EXPECT_NEAR((*tall.up - Eigen::Vector3d::UnitZ()).norm(), 0, 1e-12);
  EXPECT_EQ(io::scene_to_json(tall)["up"], nlohmann::json({0.0, 0.0, 1.0}));
  const io::Scene huge = io::parse_scene("/tmp/s.json", base + R"(, "up": [1e300, 1e300, 0]})");
  ASSERT_TRUE(huge.up);
  EXPECT_NEAR(huge.up->x(), std::sqrt(0.5), 1e-12);
  try {
    (void)io::parse_scene("/tmp/s.json", base + R"(, "up": [0, 0, 0]})");
    FAIL() << "a zero vertical was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("up"), std::string::npos) << e.what();
  }
  EXPECT_THROW((void)io::parse_scene("/tmp/s.json", base + R"(, "up": [0, 1]})"), InputError);
}
