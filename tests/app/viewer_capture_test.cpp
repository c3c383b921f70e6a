// The real viewer under Xvfb with Mesa's software OpenGL: scripted capture,
// and real input events (xdotool) that pick a point on the mesh and on the photo.
#include "io/image.h"
#include "io/scene.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <fstream>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;
using namespace morphotex;

namespace {

std::string binary() { return std::getenv("MORPHOTEX_BIN") ? std::getenv("MORPHOTEX_BIN") : "morphotex"; }

int sh(const std::string& command) { return WEXITSTATUS(std::system(command.c_str())); }

fs::path fresh(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("morphotex_viewer_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// Fraction of pixels close to a colour of the photo's subject (orange, gold, dark stripes).
struct Coverage {
  double photo = 0, untextured = 0, background = 0;
};

Coverage measure(const io::Image& shot) {
  Coverage c;
  const std::size_t n = static_cast<std::size_t>(shot.width) * shot.height;
  for (std::size_t k = 0; k < n; ++k) {
    const int r = shot.rgba[4 * k], g = shot.rgba[4 * k + 1], b = shot.rgba[4 * k + 2];
    if (std::abs(r - 41) < 6 && std::abs(g - 43) < 6 && std::abs(b - 48) < 6) c.background += 1;
    else if (r > g + 25 && g > b + 15) c.photo += 1; // warm photo colours
    else if (std::abs(r - g) < 12 && std::abs(g - b) < 14 && r > 60) c.untextured += 1; // neutral grey
  }
  c.photo /= n;
  c.untextured /= n;
  c.background /= n;
  return c;
}

/// The bounding box of the pixels that are not the viewer's background colour.
struct Box {
  int x0 = 1 << 30, y0 = 1 << 30, x1 = -1, y1 = -1;
  [[nodiscard]] double height_share(const io::Image& im) const { return (y1 - y0 + 1) / double(im.height); }
  [[nodiscard]] double width_share(const io::Image& im) const { return (x1 - x0 + 1) / double(im.width); }
};

Box model_box(const io::Image& shot) {
  Box b;
  for (int y = 0; y < shot.height; ++y)
    for (int x = 0; x < shot.width; ++x) {
      const std::uint8_t* p = &shot.rgba[4 * (std::size_t(y) * shot.width + x)];
      if (std::abs(p[0] - 41) < 5 && std::abs(p[1] - 43) < 5 && std::abs(p[2] - 48) < 5) continue;
      b.x0 = std::min(b.x0, x), b.x1 = std::max(b.x1, x), b.y0 = std::min(b.y0, y), b.y1 = std::max(b.y1, y);
    }
  return b;
}

/// Runs a bash script with the given variables set, after starting its own X
/// server (1600x900) on a free display :$D; the script starts the viewer as
/// $VPID, and both are killed when it ends.
int run_under_xvfb(const std::string& variables, const std::string& script) {
  const std::string preamble = R"(
    set -e
    D=$((90 + RANDOM % 100))
    while [ -e /tmp/.X$D-lock ] || [ -e /tmp/.X11-unix/X$D ]; do D=$((D + 1)); done
    Xvfb :$D -screen 0 1600x900x24 >/dev/null 2>&1 & XPID=$!
    trap 'kill $VPID $XPID 2>/dev/null || true' EXIT
    sleep 1
  )";
  std::string quoted;
  for (char ch : preamble + script) quoted += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
  return sh(variables + " bash -c '" + quoted + "'");
}

std::string slurp(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

} // namespace

// The model wears every photo at once: turned away from photo 0, the
// generated tube shows its mirror image's colours where one photo leaves it grey.
TEST(ViewerCapture, TheFarSideWearsTheMirroredPhoto) {
  const fs::path dir = fresh("capture_mirror");
  ASSERT_EQ(sh(binary() + " demo " + (dir / "scene").string() + " >/dev/null"), 0);
  const fs::path single = dir / "scene" / "scene.json";
  nlohmann::json doc = nlohmann::json::parse(std::ifstream(single));
  const io::Scene loaded = io::load_scene(single.string());
  const Eigen::MatrixXd& V = loaded.mesh.V;
  nlohmann::json photo = {{"image", doc["image"]}, {"features", doc["features"]}};
  doc.erase("image");
  doc.erase("features");
  doc["photos"] = {photo, {{"mirror_of", 0}}};
  // The tube is bent in its z = middle plane, which the photo sees from one side.
  doc["symmetry"] = {{"plane", {0, 0, 1, (V.col(2).maxCoeff() + V.col(2).minCoeff()) / 2}}};
  const fs::path mirrored = dir / "scene" / "mirrored.json";
  std::ofstream(mirrored) << doc.dump(1);
  const auto shot = [&](const fs::path& scene, const std::string& name) {
    const std::string png = (dir / name).string();
    EXPECT_EQ(sh("xvfb-run -a -s '-screen 0 1280x1024x24' " + binary() + " view " + scene.string() +
                 " --solve --size 480x320 --view global --orbit 180 --no-fill --screenshot " + png + " >/dev/null"),
              0);
    return measure(io::load_image(png));
  };
  const Coverage one = shot(single, "one.png"), two = shot(mirrored, "two.png");
  EXPECT_GT(one.untextured, 0.03) << "one photo leaves the far side grey";
  EXPECT_LT(two.untextured, 0.5 * one.untextured) << "grey with the mirror " << two.untextured;
  EXPECT_GT(two.photo, 2 * one.photo) << "photo colours with the mirror " << two.photo << " against " << one.photo;
  // Tinted by photo: from photo 0's side orange faces (photo 0's), from the far side blue ones (its mirror's).
  const auto tinted = [&](const std::string& turn, const std::string& name) {
    const std::string png = (dir / name).string();
    EXPECT_EQ(sh("xvfb-run -a -s '-screen 0 1280x1024x24' " + binary() + " view " + mirrored.string() +
                 " --solve --size 480x320 --view global " + turn + " --photo-regions --screenshot " + png +
                 " >/dev/null"),
              0);
    const io::Image im = io::load_image(png);
    std::pair<int, int> orange_blue{0, 0};
    for (std::size_t k = 0; k < static_cast<std::size_t>(im.width) * im.height; ++k) {
      const int r = im.rgba[4 * k], b = im.rgba[4 * k + 2];
      if (r > b + 60) ++orange_blue.first;
      if (b > r + 60) ++orange_blue.second;
    }
    return orange_blue;
  };
  const auto front = tinted("", "front-regions.png"), back = tinted("--orbit 180", "back-regions.png");
  EXPECT_GT(front.first, 3 * front.second) << "orange " << front.first << ", blue " << front.second;
  EXPECT_GT(back.second, 3 * back.first) << "orange " << back.first << ", blue " << back.second;
  fs::remove_all(dir);
}

TEST(ViewerCapture, ScriptedCaptureShowsTheTexturedModel) {
  const fs::path dir = fresh("capture");
  ASSERT_EQ(sh(binary() + " demo " + (dir / "scene").string() + " >/dev/null"), 0);
  const std::string scene = (dir / "scene" / "scene.json").string();
  const std::string run = "xvfb-run -a -s '-screen 0 1280x1024x24' " + binary() + " view " + scene + " --solve --size 640x400";
  ASSERT_EQ(sh(run + " --view global --screenshot " + (dir / "global.png").string() + " >/dev/null"), 0);
  ASSERT_EQ(sh(run + " --view back --no-fill --screenshot " + (dir / "side.png").string() + " >/dev/null"), 0);
  ASSERT_EQ(sh(run + " --view back --screenshot " + (dir / "filled.png").string() + " >/dev/null"), 0);
  const io::Image global = io::load_image((dir / "global.png").string());
  const io::Image side = io::load_image((dir / "side.png").string());
  const io::Image filled = io::load_image((dir / "filled.png").string());
  ASSERT_EQ(global.width, 640);
  ASSERT_EQ(global.height, 400);
  const Coverage g = measure(global), s = measure(side);
  // Seen as the photo sees it, the photo covers most of the model...
  EXPECT_GT(g.photo, 0.05) << "photo colours " << g.photo;
  EXPECT_GT(g.background, 0.3);
  // ...and from behind, the far half shows the untextured colour, not a mirrored photo.
  EXPECT_GT(s.untextured, 0.03) << "untextured " << s.untextured;
  EXPECT_LT(s.photo, 0.5 * g.photo) << "photo colours from behind " << s.photo;
  // With the fill (the default), nothing of it is grey: the photo's colours carry on around.
  const Coverage b = measure(filled);
  EXPECT_LT(b.untextured, 0.2 * s.untextured) << "untextured with the fill " << b.untextured;
  EXPECT_GT(b.photo, s.photo);
  // Transparent background: alpha 0 where nothing is drawn, opaque on the model.
  ASSERT_EQ(sh(run + " --transparent --screenshot " + (dir / "clear.png").string() + " >/dev/null"), 0);
  const io::Image clear = io::load_image((dir / "clear.png").string());
  ASSERT_TRUE(clear.has_alpha);
  std::size_t transparent = 0, opaque = 0;
  for (std::size_t k = 0; k < clear.rgba.size() / 4; ++k) (clear.rgba[4 * k + 3] == 0 ? transparent : opaque) += 1;
  EXPECT_EQ(clear.rgba[3], 0) << "top-left corner";
  EXPECT_GT(opaque, clear.rgba.size() / 4 / 20);
  EXPECT_GT(transparent, clear.rgba.size() / 4 / 3);
  ASSERT_EQ(sh(run + " --turntable 3 --screenshot " + (dir / "turn.png").string() + " >/dev/null"), 0);
  for (const char* name : {"turn_000.png", "turn_001.png", "turn_002.png"}) EXPECT_TRUE(fs::exists(dir / name)) << name;
  fs::remove_all(dir);
}

// `view MESH PHOTO --screenshot PHOTO` overwrote the input photo; a size that
// wrapped (4294967456x120 read as 160x120) or had junk after it was taken.
TEST(ViewerCapture, ScreenshotsNeverReplaceAnInputAndSizesAreReadStrictly) {
  const fs::path dir = fresh("outputs");
  ASSERT_EQ(sh(binary() + " demo " + (dir / "scene").string() + " >/dev/null"), 0);
  const fs::path photo = dir / "scene" / "photo.png", mesh = dir / "scene" / "mesh.off";
  const std::uintmax_t photo_bytes = fs::file_size(photo);
  const std::string err = (dir / "err.txt").string();
  const std::string view = "xvfb-run -a -s '-screen 0 1280x1024x24' " + binary() + " view ";
  EXPECT_EQ(sh(view + mesh.string() + " " + photo.string() + " --screenshot " + photo.string() + " 2>" + err), 1);
  std::ifstream in(err);
  const std::string message((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(message.find("is the input"), std::string::npos) << message;
  EXPECT_EQ(fs::file_size(photo), photo_bytes);
  const std::string scene = (dir / "scene" / "scene.json").string();
  EXPECT_EQ(sh(view + scene + " --screenshot " + scene + " 2>/dev/null"), 1);
  EXPECT_EQ(sh(view + scene + " --screenshot " + (dir / "missing" / "shot.png").string() + " 2>" + err), 1);
  std::ifstream missing(err);
  const std::string said((std::istreambuf_iterator<char>(missing)), std::istreambuf_iterator<char>());
  EXPECT_NE(said.find("no folder " + (dir / "missing").string()), std::string::npos) << said;
  EXPECT_EQ(said.find(".tmp-"), std::string::npos) << "names a temporary file: " << said;
  EXPECT_EQ(sh(view + scene + " --size 4294967456x120 --screenshot " + (dir / "a.png").string() + " 2>/dev/null"), 1);
  EXPECT_EQ(sh(view + scene + " --size 160x120junk --screenshot " + (dir / "b.png").string() + " 2>/dev/null"), 1);
  EXPECT_EQ(sh(view + scene + " --orbit nan --screenshot " + (dir / "c.png").string() + " 2>/dev/null"), 1);
  EXPECT_FALSE(fs::exists(dir / "a.png") || fs::exists(dir / "b.png") || fs::exists(dir / "c.png"));
  fs::remove_all(dir);
}

// Every scripted view frames the model: it fills most of the picture, never
// touches its border, and a turntable starts from the view asked for.
TEST(ViewerCapture, ViewsAndTurntablesFrameTheModelWithAMargin) {
  const fs::path dir = fresh("framing");
  ASSERT_EQ(sh(binary() + " demo " + (dir / "scene").string() + " >/dev/null"), 0);
  const std::string scene = (dir / "scene" / "scene.json").string();
  const std::string run = "xvfb-run -a -s '-screen 0 1280x1024x24' " + binary() + " view " + scene + " --solve --size 640x400";
  ASSERT_EQ(sh(run + " --view side --screenshot " + (dir / "side.png").string() + " >/dev/null"), 0);
  ASSERT_EQ(sh(run + " --view side --turntable 4 --screenshot " + (dir / "turn.png").string() + " >/dev/null"), 0);
  const auto check = [](const io::Image& shot, const std::string& what) {
    const Box b = model_box(shot);
    ASSERT_GE(b.x1, 0) << what << ": no model";
    EXPECT_GE(std::max(b.height_share(shot), b.width_share(shot)), 0.6) << what;
    // The margin: a few per cent of the picture free on every side.
    EXPECT_GT(b.x0, shot.width / 50) << what;
    EXPECT_GT(b.y0, shot.height / 50) << what;
    EXPECT_LT(b.x1, shot.width - shot.width / 50) << what;
    EXPECT_LT(b.y1, shot.height - shot.height / 50) << what;
  };
  const io::Image side = io::load_image((dir / "side.png").string());
  check(side, "--view side");
  for (int k = 0; k < 4; ++k) check(io::load_image((dir / ("turn_00" + std::to_string(k) + ".png")).string()),
                                    "turntable frame " + std::to_string(k));
  // The turntable's first frame looks from the side, as --view side does (one
  // distance for all frames, so it may be framed a little looser).
  const io::Image first = io::load_image((dir / "turn_000.png").string());
  const Box a = model_box(side), b = model_box(first);
  EXPECT_NEAR((a.x0 + a.x1) / 2.0, (b.x0 + b.x1) / 2.0, side.width * 0.1) << "centred alike";
  EXPECT_NEAR(double(b.x1 - b.x0) / (b.y1 - b.y0), double(a.x1 - a.x0) / (a.y1 - a.y0), 0.15) << "the same side";
  fs::remove_all(dir);
}

// A transparent capture has straight (not premultiplied) edges: composited
// over the viewer's own background it gives back the opaque capture, so on a
// white page the outline shows no fringe of the viewer's dark background.
TEST(ViewerCapture, TransparentCapturesHaveNoDarkFringe) {
  const fs::path dir = fresh("fringe");
  ASSERT_EQ(sh(binary() + " demo " + (dir / "scene").string() + " >/dev/null"), 0);
  const std::string run = "xvfb-run -a -s '-screen 0 1280x1024x24' " + binary() + " view " +
                          (dir / "scene" / "scene.json").string() + " --solve --size 640x400 --view side";
  ASSERT_EQ(sh(run + " --transparent --screenshot " + (dir / "clear.png").string() + " >/dev/null"), 0);
  ASSERT_EQ(sh(run + " --screenshot " + (dir / "opaque.png").string() + " >/dev/null"), 0);
  const io::Image clear = io::load_image((dir / "clear.png").string());
  const io::Image opaque = io::load_image((dir / "opaque.png").string());
  ASSERT_TRUE(clear.has_alpha);
  ASSERT_EQ(clear.rgba.size(), opaque.rgba.size());
  const int background[3] = {41, 43, 48};
  int edge = 0, off = 0;
  double worst = 0;
  for (std::size_t k = 0; k < clear.rgba.size(); k += 4) {
    const int a = clear.rgba[k + 3];
    // load_image gives pixels below half alpha the subject's nearest colour (for photos): skip them.
    if (a < 128 || a == 255) continue;
    ++edge;
    double error = 0;
    for (int c = 0; c < 3; ++c)
      error = std::max(error, std::abs(clear.rgba[k + c] * a / 255.0 + background[c] * (255 - a) / 255.0 - opaque.rgba[k + c]));
    worst = std::max(worst, error);
    if (error > 6) ++off;
  }
  ASSERT_GT(edge, 50) << "the model's outline is antialiased";
  EXPECT_LT(off, edge / 50) << off << " of " << edge << " edge pixels are not the model's own colour (worst " << worst << ")";
  fs::remove_all(dir);
}

// `view PHOTO MESH` (either order) starts a new scene beside the mesh; a pair
// made there is autosaved; "Quit without saving" (Ctrl+Q, then D) removes the
// autosave and writes nothing, and the scene already in that folder is left alone.
TEST(ViewerInput, ANewSceneFromAMeshAndAPhotoThenQuitWithoutSavingLeavesNothing) {
  const fs::path dir = fresh("new_scene");
  ASSERT_EQ(sh(binary() + " demo " + (dir / "scene").string() + " >/dev/null"), 0);
  const std::string demo_scene = slurp(dir / "scene" / "scene.json");
  const std::string script = R"(
    DISPLAY=:$D $BIN view $SCENE_DIR/photo.png $SCENE_DIR/mesh.off >$LOG 2>&1 & VPID=$!
    sleep 8
    export DISPLAY=:$D
    xdotool mousemove 698 447 key r       # the front view: the tube crosses the middle
    sleep 1
    xdotool click 1                       # the mesh
    sleep 1
    xdotool mousemove 1333 447 click 1    # the photo panel
    sleep 1
    cp $SCENE_DIR/mesh.autosave.json $OUT/autosave.json
    xdotool key ctrl+q                    # unsaved: the dialog asks
    sleep 1
    xdotool key d                         # quit without saving
    for i in $(seq 20); do kill -0 $VPID 2>/dev/null || break; sleep 0.5; done
    if kill -0 $VPID 2>/dev/null; then touch $OUT/still-running; fi
  )";
  ASSERT_EQ(run_under_xvfb("BIN=" + binary() + " SCENE_DIR=" + (dir / "scene").string() +
                           " LOG=" + (dir / "viewer.log").string() + " OUT=" + dir.string(),
                       script),
            0)
      << slurp(dir / "viewer.log");
  ASSERT_TRUE(fs::exists(dir / "autosave.json")) << slurp(dir / "viewer.log");
  const auto autosave = nlohmann::json::parse(slurp(dir / "autosave.json"));
  EXPECT_EQ(autosave["features"].size(), 1u) << "a new scene starts with no pairs";
  EXPECT_EQ(autosave["mesh"], "mesh.off");
  EXPECT_EQ(autosave["image"], "photo.png");
  EXPECT_FALSE(fs::exists(dir / "still-running")) << "D in the quit dialog quits";
  EXPECT_FALSE(fs::exists(dir / "scene" / "mesh.autosave.json")) << "quitting without saving discards the autosave";
  EXPECT_FALSE(fs::exists(dir / "scene" / "mesh.json")) << "nothing was saved";
  EXPECT_EQ(slurp(dir / "scene" / "scene.json"), demo_scene) << "the folder's own scene is left alone";
  fs::remove_all(dir);
}

TEST(ViewerInput, ClickMeshThenPhotoAddsAFeatureAndUndoRemovesIt) {
  const fs::path dir = fresh("input");
  ASSERT_EQ(sh(binary() + " demo " + (dir / "scene").string() + " >/dev/null"), 0);
  const fs::path scene = dir / "scene" / "scene.json";
  const auto count = [&] {
    std::ifstream in(scene);
    return nlohmann::json::parse(in)["features"].size();
  };
  ASSERT_EQ(count(), 12u);
  // The window opens at 1600x900 at the origin.
  const std::string script = R"(
    DISPLAY=:$D $BIN view $SCENE >$LOG 2>&1 & VPID=$!
    sleep 8
    export DISPLAY=:$D
    xdotool mousemove 698 447 key r       # reset to the front view: the tube crosses the middle
    sleep 1
    xdotool click 1                       # the mesh, in the middle of the 3D view
    sleep 1
    xdotool mousemove 1333 447 click 1    # the photo panel
    sleep 1
    cp $(dirname $SCENE)/scene.autosave.json $OUT/autosave.json   # written on every edit
    xdotool key ctrl+s
    sleep 1
    cp $SCENE $OUT/after_add.json
    xdotool key ctrl+z
    sleep 1
    xdotool key ctrl+s
    sleep 1
    cp $SCENE $OUT/after_undo.json
  )";
  ASSERT_EQ(run_under_xvfb("BIN=" + binary() + " SCENE=" + scene.string() + " LOG=" + (dir / "viewer.log").string() +
                               " OUT=" + dir.string(),
                           script),
            0);
  std::ifstream added(dir / "after_add.json"), undone(dir / "after_undo.json");
  const auto a = nlohmann::json::parse(added), u = nlohmann::json::parse(undone);
  ASSERT_EQ(a["features"].size(), 13u) << "viewer log: " << slurp(dir / "viewer.log");
  const auto& f = a["features"][12];
  EXPECT_TRUE(f.contains("face") && f.contains("bary")) << f.dump();
  EXPECT_NEAR(f["bary"][0].get<double>() + f["bary"][1].get<double>() + f["bary"][2].get<double>(), 1.0, 1e-9);
  EXPECT_EQ(u["features"].size(), 12u);
  // The save keeps the parameters with the scene (the generated scene had none: the defaults).
  ASSERT_TRUE(a.contains("params")) << a.dump();
  EXPECT_DOUBLE_EQ(a["params"]["alpha"].get<double>(), core::SolverParams{}.alpha);
  EXPECT_DOUBLE_EQ(a["params"]["epsilon"].get<double>(), core::SolverParams{}.epsilon);
  EXPECT_EQ(a["params"]["iterations"].get<int>(), core::SolverParams{}.iterations);
  std::ifstream autosave(dir / "autosave.json");
  EXPECT_EQ(nlohmann::json::parse(autosave)["features"].size(), 13u);
  EXPECT_FALSE(fs::exists(dir / "scene" / "scene.autosave.json")) << "a save removes the autosave";
  fs::remove_all(dir);
}

// With two photos, a click on photo 1's tab brings it to the front: a pair
// made then (mesh, then photo) is photo 1's, saved with it; an undo made with
// photo 0 in front takes it back from photo 1.
TEST(ViewerInput, APairMadeWithTheSecondPhotoInFrontIsThatPhotosAndUndoTakesItBack) {
  const fs::path dir = fresh("photo_tabs");
  ASSERT_EQ(sh(binary() + " demo " + (dir / "scene").string() + " >/dev/null"), 0);
  const fs::path scene = dir / "scene" / "scene.json";
  {
    auto doc = nlohmann::json::parse(slurp(scene));
    nlohmann::json front{{"image", doc["image"]}, {"features", doc["features"]}};
    nlohmann::json second{{"image", doc["image"]}, {"features", nlohmann::json::array()}};
    for (int j = 0; j < 8; ++j) second["features"].push_back(doc["features"][j]);
    doc.erase("image");
    doc.erase("features");
    doc["photos"] = {front, second};
    std::ofstream(scene) << doc.dump(1);
  }
  // The window opens at 1600x900 at the origin; the tabs are at the photo panel's top.
  const std::string script = R"(
    DISPLAY=:$D $BIN view $SCENE >$LOG 2>&1 & VPID=$!
    sleep 8
    export DISPLAY=:$D
    xdotool mousemove 1390 55 click 1     # photo 1's tab
    sleep 1
    xdotool mousemove 698 447 key r       # the front view: the tube crosses the middle
    sleep 1
    xdotool click 1                       # the mesh
    sleep 1
    xdotool mousemove 1333 447 click 1    # the photo panel: photo 1
    sleep 1
    xdotool key ctrl+s
    sleep 1
    cp $SCENE $OUT/after_add.json
    xdotool mousemove 1150 55 click 1     # photo 0's tab
    sleep 1
    xdotool key ctrl+z
    sleep 1
    xdotool key ctrl+s
    sleep 1
    cp $SCENE $OUT/after_undo.json
  )";
  ASSERT_EQ(run_under_xvfb("BIN=" + binary() + " SCENE=" + scene.string() + " LOG=" + (dir / "viewer.log").string() +
                               " OUT=" + dir.string(),
                           script),
            0);
  const auto a = nlohmann::json::parse(slurp(dir / "after_add.json"));
  const auto u = nlohmann::json::parse(slurp(dir / "after_undo.json"));
  ASSERT_TRUE(a.contains("photos")) << a.dump();
  EXPECT_EQ(a["photos"][0]["features"].size(), 12u) << "photo 0 keeps its pairs; viewer log: " << slurp(dir / "viewer.log");
  EXPECT_EQ(a["photos"][1]["features"].size(), 9u) << "the new pair is photo 1's";
  EXPECT_EQ(u["photos"][0]["features"].size(), 12u);
  EXPECT_EQ(u["photos"][1]["features"].size(), 8u) << "the undo took it back from photo 1";
  EXPECT_NE(slurp(dir / "viewer.log").find("undone: photo 1"), std::string::npos) << slurp(dir / "viewer.log");
  fs::remove_all(dir);
}

// What the status bar says also goes to stderr: a click that misses the mesh,
// a photo click with no mesh point picked, a solve stopped by its iteration
// limit. A slider typed into (Ctrl+click) is saved with the scene by Ctrl+S
// and restored when it is opened again.
TEST(ViewerInput, MissesAndTheIterationLimitAreSaidAndParametersAreKeptWithTheScene) {
  const fs::path dir = fresh("said");
  ASSERT_EQ(sh(binary() + " demo " + (dir / "scene").string() + " >/dev/null"), 0);
  const fs::path scene = dir / "scene" / "scene.json";
  {
    auto doc = nlohmann::json::parse(slurp(scene));
    doc["params"]["iterations"] = 3;
    doc["params"]["tolerance"] = 0; // never converged: the limit ends it
    std::ofstream(scene) << doc.dump(1);
  }
  const std::string script = R"(
    DISPLAY=:$D $BIN view $SCENE >$LOG 2>&1 & VPID=$!
    sleep 8
    export DISPLAY=:$D
    xdotool mousemove 698 447 key r       # the front view: the tube crosses the middle
    sleep 1
    xdotool mousemove 420 120 click 1     # the view's top-left corner: no surface
    sleep 1
    xdotool mousemove 1333 447 click 1    # the photo, with no mesh point picked
    sleep 1
    xdotool mousemove 100 78 keydown ctrl click 1 keyup ctrl   # alpha: typed in
    sleep 0.5
    xdotool key ctrl+a type 0.25
    xdotool keydown Return; sleep 0.2; xdotool keyup Return   # held over a frame, as a hand does
    sleep 1
    xdotool mousemove 698 447 key ctrl+s
    sleep 1
    cp $SCENE $OUT/saved.json
    kill $VPID; wait $VPID 2>/dev/null || true
    DISPLAY=:$D $BIN view $SCENE >$LOG.2 2>&1 & VPID=$!
    sleep 6
    xdotool mousemove 698 447 key ctrl+s  # saves what the sliders say after the reopening
    sleep 1
    cp $SCENE $OUT/reopened.json
  )";
  ASSERT_EQ(run_under_xvfb("BIN=" + binary() + " SCENE=" + scene.string() + " LOG=" + (dir / "viewer.log").string() +
                               " OUT=" + dir.string(),
                           script),
            0);
  const std::string log = slurp(dir / "viewer.log");
  EXPECT_NE(log.find("stopped at the iteration limit (3), not converged"), std::string::npos) << log;
  EXPECT_NE(log.find("no surface there: click on the mesh"), std::string::npos) << log;
  EXPECT_NE(log.find("click the mesh first"), std::string::npos) << log;
  const auto saved = nlohmann::json::parse(slurp(dir / "saved.json"));
  EXPECT_DOUBLE_EQ(saved["params"]["alpha"].get<double>(), 0.25) << saved["params"].dump();
  EXPECT_EQ(saved["params"]["iterations"].get<int>(), 3);
  const auto reopened = nlohmann::json::parse(slurp(dir / "reopened.json"));
  EXPECT_DOUBLE_EQ(reopened["params"]["alpha"].get<double>(), 0.25) << "restored on opening";
  EXPECT_EQ(reopened["params"]["iterations"].get<int>(), 3);
  fs::remove_all(dir);
}

// A killed viewer loses nothing: the edits made before are brought back from
// the autosave when the scene is opened again, features and drawn outlines.
TEST(ViewerInput, EditsOfAKilledViewerAreRestoredWhenTheSceneOpensAgain) {
  const fs::path dir = fresh("restore");
  ASSERT_EQ(sh(binary() + " demo " + (dir / "scene").string() + " >/dev/null"), 0);
  const fs::path scene = dir / "scene" / "scene.json";
  const std::string script = R"(
    DISPLAY=:$D $BIN view $SCENE >$LOG 2>&1 & VPID=$!
    sleep 8
    export DISPLAY=:$D
    tap() { xdotool mousemove $1 $2; sleep 0.2; xdotool mousedown 1; sleep 0.1; xdotool mouseup 1; sleep 0.3; }
    xdotool mousemove 698 447 key r
    sleep 1
    tap 698 447; tap 1333 447             # a new pair
    tap 1083 55                           # an outline around the photo's middle
    tap 1273 387; tap 1393 387; tap 1393 507
    xdotool keydown Return; sleep 0.2; xdotool keyup Return
    sleep 1
    kill -9 $VPID; wait $VPID 2>/dev/null || true
    DISPLAY=:$D $BIN view $SCENE >$LOG.2 2>&1 & VPID=$!
    sleep 8
    xdotool mousemove 698 447 key ctrl+s
    sleep 1
  )";
  ASSERT_EQ(run_under_xvfb("BIN=" + binary() + " SCENE=" + scene.string() + " LOG=" + (dir / "viewer.log").string(),
                           script),
            0);
  const std::string log = slurp(dir / "viewer.log.2");
  EXPECT_NE(log.find("restored unsaved edits from"), std::string::npos) << log;
  const auto saved = nlohmann::json::parse(slurp(scene));
  EXPECT_EQ(saved["features"].size(), 13u) << saved.dump();
  ASSERT_TRUE(saved.contains("mask")) << saved.dump();
  EXPECT_EQ(saved["mask"]["polygons"].size(), 1u);
  fs::remove_all(dir);
}

// After G (the photo's view) the first wheel notch jumped back to the orbit
// camera of before; F12 in the photo's view framed the whole photo, so the
// model filled a fraction of the picture.
TEST(ViewerInput, LeavingThePhotosViewStartsFromItAndF12FramesTheModel) {
  const fs::path dir = fresh("leave_global");
  ASSERT_EQ(sh(binary() + " demo " + (dir / "scene").string() + " >/dev/null"), 0);
  const fs::path scene = dir / "scene" / "scene.json";
  const std::string script = R"(
    DISPLAY=:$D $BIN view $SCENE >$LOG 2>&1 & VPID=$!
    sleep 8
    export DISPLAY=:$D
    xdotool mousemove 698 447 key F12
    sleep 2
    xdotool key r
    sleep 0.5
    xdotool mousedown 1
    for x in 720 760 800 840 880 900; do xdotool mousemove $x 447; sleep 0.05; done
    xdotool mouseup 1
    sleep 0.5
    xdotool key g
    sleep 0.5
    xdotool click 5
    sleep 0.5
    xdotool key F12
    sleep 2
  )";
  ASSERT_EQ(run_under_xvfb("BIN=" + binary() + " SCENE=" + scene.string() + " LOG=" + (dir / "viewer.log").string(),
                           script),
            0);
  std::vector<fs::path> shots;
  for (const auto& e : fs::directory_iterator(dir / "scene" / "screenshots")) shots.push_back(e.path());
  std::sort(shots.begin(), shots.end());
  ASSERT_EQ(shots.size(), 2u) << slurp(dir / "viewer.log");
  const io::Image photo_view = io::load_image(shots[0].string()), after_wheel = io::load_image(shots[1].string());
  const Box a = model_box(photo_view), b = model_box(after_wheel);
  EXPECT_GT(std::max(a.width_share(photo_view), a.height_share(photo_view)), 0.75) << "the model framed, not the photo";
  // One notch out from the photo's view: the model seen the same way, a little smaller.
  const double aspect_a = double(a.x1 - a.x0) / (a.y1 - a.y0), aspect_b = double(b.x1 - b.x0) / (b.y1 - b.y0);
  EXPECT_NEAR(aspect_b / aspect_a, 1.0, 0.25) << "the view jumped: aspect " << aspect_a << " -> " << aspect_b;
  fs::remove_all(dir);
}

// A turntable existed only on the command line: Shift+F12 (View > Turntable)
// saves 36 frames around the model from the view shown, then puts the view back.
TEST(ViewerInput, ShiftF12SavesATurntableAndPutsTheViewBack) {
  const fs::path dir = fresh("turntable");
  ASSERT_EQ(sh(binary() + " demo " + (dir / "scene").string() + " >/dev/null"), 0);
  const fs::path scene = dir / "scene" / "scene.json";
  const std::string script = R"(
    DISPLAY=:$D $BIN view $SCENE >$LOG 2>&1 & VPID=$!
    sleep 8
    export DISPLAY=:$D
    xdotool mousemove 698 447 key r
    sleep 0.5
    xdotool key F12
    sleep 1.5
    xdotool key shift+F12
    sleep 20
    xdotool key F12
    sleep 1.5
  )";
  ASSERT_EQ(run_under_xvfb("BIN=" + binary() + " SCENE=" + scene.string() + " LOG=" + (dir / "viewer.log").string(),
                           script),
            0);
  std::vector<fs::path> turntable, single;
  for (const auto& e : fs::directory_iterator(dir / "scene" / "screenshots"))
    (e.path().string().find("-turntable_") != std::string::npos ? turntable : single).push_back(e.path());
  std::sort(turntable.begin(), turntable.end());
  std::sort(single.begin(), single.end());
  ASSERT_EQ(turntable.size(), 36u) << slurp(dir / "viewer.log");
  EXPECT_NE(turntable.front().filename().string().find("_000.png"), std::string::npos);
  // Frames a quarter turn apart see the model from another side.
  const Box first = model_box(io::load_image(turntable[0].string())), quarter = model_box(io::load_image(turntable[9].string()));
  EXPECT_GT(std::abs((first.x1 - first.x0) - (quarter.x1 - quarter.x0)), 5) << "every frame the same view";
  // The view is back as it was: the screenshots before and after are the same picture.
  ASSERT_EQ(single.size(), 2u);
  const Box before = model_box(io::load_image(single[0].string())), after = model_box(io::load_image(single[1].string()));
  EXPECT_EQ(before.x0, after.x0);
  EXPECT_EQ(before.x1, after.x1);
  EXPECT_EQ(before.y0, after.y0);
  EXPECT_EQ(before.y1, after.y1);
  fs::remove_all(dir);
}

// The photo panel's outline tool: clicks around the subject, Enter closes
// the outline, Ctrl+S saves it as the scene's mask; Ctrl+Z takes it back.
TEST(ViewerInput, ASubjectOutlineDrawnOnThePhotoIsSavedAsTheScenesMask) {
  const fs::path dir = fresh("mask");
  ASSERT_EQ(sh(binary() + " demo " + (dir / "scene").string() + " >/dev/null"), 0);
  const fs::path scene = dir / "scene" / "scene.json";
  const std::string script = R"(
    DISPLAY=:$D $BIN view $SCENE >$LOG 2>&1 & VPID=$!
    sleep 8
    export DISPLAY=:$D
    tap() { xdotool mousemove $1 $2; sleep 0.2; xdotool mousedown 1; sleep 0.1; xdotool mouseup 1; sleep 0.3; }
    tap 1083 55                           # "draw subject", above the photo
    tap 1273 387; tap 1393 387; tap 1393 507; tap 1273 507   # a square around the photo's middle
    xdotool keydown Return; sleep 0.2; xdotool keyup Return
    sleep 1
    xdotool mousemove 698 447 key ctrl+s
    sleep 1
    cp $SCENE $OUT/drawn.json
    xdotool key ctrl+z
    sleep 1
    xdotool key ctrl+s
    sleep 1
    cp $SCENE $OUT/undone.json
  )";
  ASSERT_EQ(run_under_xvfb("BIN=" + binary() + " SCENE=" + scene.string() + " LOG=" + (dir / "viewer.log").string() +
                               " OUT=" + dir.string(),
                           script),
            0);
  const std::string log = slurp(dir / "viewer.log");
  EXPECT_NE(log.find("subject outline 1 added"), std::string::npos) << log;
  const auto drawn = nlohmann::json::parse(slurp(dir / "drawn.json"));
  ASSERT_TRUE(drawn.contains("mask")) << drawn.dump() << "\n" << log;
  ASSERT_EQ(drawn["mask"]["polygons"].size(), 1u);
  const auto& square = drawn["mask"]["polygons"][0];
  ASSERT_EQ(square.size(), 4u);
  // Its corners on the photo: 120 screen pixels apart, and the photo's middle inside.
  const io::Scene opened = io::load_scene(scene.string(), false);
  const double side = square[1][0].get<double>() - square[0][0].get<double>();
  EXPECT_GT(side, 50.0);
  EXPECT_NEAR(square[2][1].get<double>() - square[1][1].get<double>(), side, 2.0);
  EXPECT_FALSE(nlohmann::json::parse(slurp(dir / "undone.json")).contains("mask")) << "undone, then saved";
  // The saved mask read back: the subject is the square.
  auto doc = drawn;
  std::ofstream(dir / "scene" / "drawn.json") << doc.dump();
  const io::Scene with_mask = io::load_scene((dir / "scene" / "drawn.json").string(), false);
  const auto alpha = with_mask.image.alpha();
  const long inside = std::count(alpha.begin(), alpha.end(), 255);
  EXPECT_NEAR(double(inside), side * side, 4 * side);
  EXPECT_EQ(opened.image.width, with_mask.image.width);
  fs::remove_all(dir);
}

// File > New scene (Ctrl+N) asks for a mesh, then a photo (typed paths here,
// as a user may paste them), and opens a new scene; Ctrl+S on a demo asks
// where to save the copy, and the demo's file is never written.
TEST(ViewerInput, NewSceneThroughTheDialogAndADemoIsSavedElsewhere) {
  const fs::path dir = fresh("dialogs");
  ASSERT_EQ(sh(binary() + " demo " + (dir / "examples").string() + " >/dev/null"), 0);
  ASSERT_EQ(sh(binary() + " demo " + (dir / "files").string() + " >/dev/null"), 0);
  const std::string demo = slurp(dir / "examples" / "scene.json");
  const std::string script = R"(
    cd $DIR   # where morphotex starts: a demo's copy is offered here
    DISPLAY=:$D MORPHOTEX_EXAMPLES=$DIR/examples XDG_CONFIG_HOME=$DIR/config XDG_STATE_HOME=$DIR/state $BIN view $DIR/examples/scene.json >$LOG 2>&1 & VPID=$!
    sleep 8
    export DISPLAY=:$D
    hold() { xdotool keydown $1; sleep 0.2; xdotool keyup $1; sleep 0.5; }
    xdotool mousemove 698 447 key r
    sleep 1
    xdotool mousemove 698 447 click 1     # a pick on the demo: an edit to save
    sleep 1
    xdotool mousemove 1333 447 click 1
    sleep 1
    ls $DIR/examples > $DIR/examples_after_edit.txt
    cp $DIR/state/morphotex/scene.autosave.json $DIR/demo_autosave.json || true
    xdotool key ctrl+s                    # a demo: the Save As dialog, not the demo's file
    sleep 1
    xdotool key ctrl+a type mine.json
    hold Return
    sleep 1
    xdotool key ctrl+n
    sleep 1
    xdotool type $DIR/files/mesh.off
    hold Return
    xdotool type $DIR/files/photo.png
    hold Return
    sleep 3
  )";
  ASSERT_EQ(run_under_xvfb("BIN=" + binary() + " DIR=" + dir.string() + " LOG=" + (dir / "viewer.log").string(), script),
            0);
  const std::string log = slurp(dir / "viewer.log");
  EXPECT_NE(log.find("The demos are part of morphotex"), std::string::npos) << log;
  ASSERT_TRUE(fs::exists(dir / "mine.json")) << log;
  const auto mine = nlohmann::json::parse(slurp(dir / "mine.json"));
  EXPECT_EQ(mine["features"].size(), 13u) << "the demo's pairs and the new one";
  EXPECT_EQ(mine["mesh"], "examples/mesh.off") << "entries made relative to the new place";
  EXPECT_EQ(slurp(dir / "examples" / "scene.json"), demo) << "the demo is never written";
  EXPECT_FALSE(fs::exists(dir / "examples" / "scene.autosave.json")) << "its edits went with the copy";
  // A demo's unsaved edits wait in the user's state folder, never in the demos' own.
  EXPECT_EQ(slurp(dir / "examples_after_edit.txt").find("autosave"), std::string::npos);
  ASSERT_TRUE(fs::exists(dir / "demo_autosave.json")) << log;
  const auto autosave = nlohmann::json::parse(slurp(dir / "demo_autosave.json"));
  EXPECT_EQ(autosave["features"].size(), 13u);
  EXPECT_TRUE(fs::path(autosave["mesh"].get<std::string>()).is_absolute()) << "openable from where it is";
  EXPECT_FALSE(fs::exists(dir / "state" / "morphotex" / "scene.autosave.json")) << "the copy took the edits";
  EXPECT_NE(log.find("loading " + (dir / "files" / "mesh.off").string()), std::string::npos)
      << "read in the background, said while it lasts: " << log;
  EXPECT_NE(log.find("new scene " + (dir / "files" / "mesh.json").string()), std::string::npos) << log;
  EXPECT_NE(slurp(dir / "config" / "morphotex" / "recent.txt").find("mine.json"), std::string::npos)
      << "Open Recent lists the saved copy";
  fs::remove_all(dir);
}

// A mesh and a photo dropped together (as a file manager drops them, through
// XDND) start a new scene beside the mesh; the open scene is left alone.
TEST(ViewerInput, ADropOfAMeshAndAPhotoStartsANewScene) {
  const fs::path drop_tool = fs::read_symlink("/proc/self/exe").parent_path() / "xdnd_drop";
  ASSERT_TRUE(fs::exists(drop_tool)) << drop_tool;
  const fs::path dir = fresh("drop");
  ASSERT_EQ(sh(binary() + " demo " + (dir / "open").string() + " >/dev/null"), 0);
  ASSERT_EQ(sh(binary() + " demo " + (dir / "dropped").string() + " >/dev/null"), 0);
  const std::string open_scene = slurp(dir / "open" / "scene.json");
  const std::string script = R"(
    DISPLAY=:$D $BIN view $DIR/open/scene.json >$LOG 2>&1 & VPID=$!
    sleep 8
    export DISPLAY=:$D
    W=$(xdotool search --name morphotex | head -1)
    $DROP $W 700 400 $DIR/dropped/mesh.off $DIR/dropped/photo.png >>$LOG 2>&1
    sleep 4
  )";
  ASSERT_EQ(run_under_xvfb("BIN=" + binary() + " DIR=" + dir.string() + " DROP=" + drop_tool.string() +
                               " LOG=" + (dir / "viewer.log").string(),
                           script),
            0)
      << slurp(dir / "viewer.log");
  const std::string log = slurp(dir / "viewer.log");
  EXPECT_NE(log.find("new scene " + (dir / "dropped" / "mesh.json").string()), std::string::npos) << log;
  EXPECT_EQ(slurp(dir / "open" / "scene.json"), open_scene) << "the open scene is not changed";
  EXPECT_FALSE(fs::exists(dir / "open" / "scene.autosave.json"));
  fs::remove_all(dir);
}
