#include "app/demo_scenes.h"

#include "io/default_scene.h"
#include "io/read_file.h"

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/atomic_output.h"

#include <sys/stat.h>
#include <unistd.h>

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
      const auto doc = io::parse_json(p.string(), io::read_file(p.string(), "scene file", io::kMaxJsonBytes));
      bool present = fs::exists(p.parent_path() / doc.at("mesh").get<std::string>());
      // Every photo's image: the single-photo form's, or each of "photos" but mirrors (they have none).
      if (!doc.contains("photos")) present = present && fs::exists(p.parent_path() / doc.at("image").get<std::string>());
      else
        for (const auto& photo : doc.at("photos"))
          if (!photo.contains("mirror_of")) present = present && fs::exists(p.parent_path() / photo.at("image").get<std::string>());
      if (present) demos.emplace_back(p.stem().string(), p);
    } catch (const std::exception&) {
      // Not a scene: not listed.
    }
  }
  std::sort(demos.begin(), demos.end());
  return demos;
}

namespace {

/// A folder only this user can write: a scene in it is one this user (or
/// morphotex for them) wrote, never one planted by someone else.
bool is_private_folder(const fs::path& dir) {
  struct stat info {};
  return ::lstat(dir.c_str(), &info) == 0 && S_ISDIR(info.st_mode) && info.st_uid == ::geteuid() &&
         (info.st_mode & (S_IWGRP | S_IWOTH)) == 0;
}

/// The user's state folder (XDG_STATE_HOME/morphotex), made private, or empty.
fs::path private_state_folder() {
  fs::path base;
  if (const char* state = std::getenv("XDG_STATE_HOME"); state && *state) base = state;
  else if (const char* home = std::getenv("HOME"); home && *home) base = fs::path(home) / ".local" / "state";
  else return {};
  std::error_code ec;
  fs::create_directories(base, ec);
  const fs::path dir = base / "morphotex";
  ::mkdir(dir.c_str(), 0700);
  return is_private_folder(dir) ? dir : fs::path();
}

} // namespace

std::string generated_default_scene() {
  // In the user's own state folder, where its unsaved edits wait for the next
  // start too; else in a fresh private folder of the temporary directory.
  fs::path dir;
  if (const fs::path state = private_state_folder(); !state.empty()) {
    dir = state / "default-scene";
    if (is_private_folder(dir) && fs::exists(dir / "scene.json")) return (dir / "scene.json").string();
    if (io::why_not_replaceable(dir.string()).empty()) {
      io::write_default_scene(dir.string());
      ::chmod(dir.c_str(), 0700);
      if (is_private_folder(dir)) return (dir / "scene.json").string();
    }
  }
  std::string pattern = (fs::temp_directory_path() / "morphotex-default-scene-XXXXXX").string();
  if (!::mkdtemp(pattern.data())) throw EnvironmentError(pattern + ": cannot create a folder for the default scene");
  dir = fs::path(pattern) / "scene";
  io::write_default_scene(dir.string());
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
