#include "app/demo_scenes.h"

#include "io/default_scene.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace fs = std::filesystem;

namespace morphotex::app {

fs::path examples_dir() {
  const char* override_dir = std::getenv("MORPHOTEX_EXAMPLES");
  return override_dir ? fs::path(override_dir) : fs::path(MORPHOTEX_EXAMPLES_DIR);
}

std::vector<std::pair<std::string, fs::path>> available_demos() {
  std::vector<std::pair<std::string, fs::path>> demos;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(examples_dir(), ec)) {
    const fs::path& p = entry.path();
    if (p.extension() != ".json" || p.stem().extension() == ".autosave") continue;
    try {
      const auto doc = nlohmann::json::parse(std::ifstream(p));
      if (fs::exists(p.parent_path() / doc.at("mesh").get<std::string>()) &&
          fs::exists(p.parent_path() / doc.at("image").get<std::string>()))
        demos.emplace_back(p.stem().string(), p);
    } catch (const std::exception&) {
      // Not a scene: not listed.
    }
  }
  std::sort(demos.begin(), demos.end());
  return demos;
}

std::string generated_default_scene() {
  const fs::path dir = fs::temp_directory_path() / "morphotex-default-scene";
  if (!fs::exists(dir / "scene.json")) io::write_default_scene(dir.string());
  return (dir / "scene.json").string();
}

std::string default_scene_path() {
  // The same test as the Demos menu: the scene and its fetched assets exist
  // (the viewer reads and checks the scene itself next).
  for (const auto& [name, path] : available_demos())
    if (name == "elephant") return path.string();
  std::fprintf(stderr,
               "morphotex: the elephant demo needs its assets (run scripts/fetch-assets.sh); opening the generated "
               "default scene\n");
  return generated_default_scene();
}

} // namespace morphotex::app
