// Each demo scene solved by the real viewer under Xvfb (the scripted capture
// runs the same solver and parameters as the interactive session): it
// converges, and the picture from the photo's camera shows the model.
#include "io/image.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

namespace fs = std::filesystem;
using namespace morphotex;

namespace {

std::string binary() { return std::getenv("MORPHOTEX_BIN") ? std::getenv("MORPHOTEX_BIN") : "morphotex"; }

const fs::path examples = fs::path(MORPHOTEX_SOURCE_DIR) / "examples";

bool assets_present(const std::string& demo) {
  const auto scene = nlohmann::json::parse(std::ifstream(examples / (demo + ".json")));
  const auto& photo = scene.contains("photos") ? scene["photos"][0] : scene; // several photos: the first's image
  return fs::exists(examples / scene["mesh"].get<std::string>()) &&
         fs::exists(examples / photo["image"].get<std::string>());
}

class DemoInViewer : public ::testing::TestWithParam<std::string> {};

} // namespace

TEST_P(DemoInViewer, ConvergesAndShowsTheModel) {
  const std::string demo = GetParam();
  if (!assets_present(demo)) {
    if (std::getenv("MORPHOTEX_REQUIRE_ASSETS")) FAIL() << demo << ": assets missing, run scripts/fetch-assets.sh";
    GTEST_SKIP() << demo << ": assets missing, run scripts/fetch-assets.sh";
  }
  const fs::path dir = fs::temp_directory_path() / ("morphotex_viewer_demo_" + demo);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string command = "xvfb-run -a -s '-screen 0 1280x1024x24' " + binary() + " view " +
                              (examples / (demo + ".json")).string() + " --solve --size 480x360 --screenshot " +
                              (dir / "shot.png").string() + " > " + (dir / "log.txt").string() + " 2>&1";
  ASSERT_EQ(WEXITSTATUS(std::system(command.c_str())), 0);
  std::ifstream log(dir / "log.txt");
  std::string line, last_iteration;
  while (std::getline(log, line))
    if (line.rfind("iteration", 0) == 0) last_iteration = line;
  EXPECT_NE(last_iteration.find("converged"), std::string::npos) << "last step: " << last_iteration;

  const io::Image shot = io::load_image((dir / "shot.png").string());
  ASSERT_EQ(shot.width, 480);
  const std::uint8_t* corner = shot.rgba.data(); // the background colour
  std::size_t model = 0;
  for (std::size_t k = 0; k < shot.rgba.size() / 4; ++k) {
    const std::uint8_t* p = &shot.rgba[4 * k];
    if (std::abs(p[0] - corner[0]) + std::abs(p[1] - corner[1]) + std::abs(p[2] - corner[2]) > 12) ++model;
  }
  EXPECT_GT(double(model) / (480.0 * 360.0), 0.05) << "share of the picture covered by the model";
  fs::remove_all(dir);
}

INSTANTIATE_TEST_SUITE_P(Examples, DemoInViewer, ::testing::Values("elephant", "bull", "camel", "bottle", "man"),
                         [](const auto& info) { return info.param; });

TEST(DefaultScene, NoSceneOpensTheElephantOrFallsBackWithAHint) {
  const fs::path dir = fs::temp_directory_path() / "morphotex_viewer_default";
  fs::remove_all(dir);
  fs::create_directories(dir);
  auto run = [&](const std::string& env) {
    const std::string command = env + " xvfb-run -a -s '-screen 0 1280x1024x24' " + binary() +
                                " view --size 320x240 --screenshot " + (dir / "shot.png").string() + " > " +
                                (dir / "out.txt").string() + " 2> " + (dir / "err.txt").string();
    EXPECT_EQ(WEXITSTATUS(std::system(command.c_str())), 0);
    std::ifstream out(dir / "out.txt"), err(dir / "err.txt");
    return std::pair(std::string(std::istreambuf_iterator<char>(out), {}), std::string(std::istreambuf_iterator<char>(err), {}));
  };
  if (!assets_present("elephant")) {
    // The elephant half needs the fetched assets: a failure where the test command fetched them, said otherwise.
    if (std::getenv("MORPHOTEX_REQUIRE_ASSETS")) ADD_FAILURE() << "elephant: assets missing, run scripts/fetch-assets.sh";
    else std::printf("elephant: assets missing, only the fallback is checked (run scripts/fetch-assets.sh)\n");
  } else {
    const auto [out, err] = run("");
    EXPECT_NE(out.find("scene: " + (examples / "elephant.json").string()), std::string::npos) << out;
    EXPECT_EQ(err.find("elephant demo needs"), std::string::npos) << err;
  }
  // Without the demo (here: an empty examples folder) the generated scene opens, with one hint line.
  // It is generated into the user's own state folder, never a shared temporary one.
  const auto [out, err] = run("MORPHOTEX_EXAMPLES=" + dir.string() + " XDG_STATE_HOME=" + (dir / "state").string());
  EXPECT_NE(out.find("scene: " + (dir / "state" / "morphotex" / "default-scene" / "scene.json").string()),
            std::string::npos)
      << out;
  EXPECT_NE(err.find("the elephant demo needs its assets (run scripts/fetch-assets.sh)"), std::string::npos) << err;
  fs::remove_all(dir);
}
