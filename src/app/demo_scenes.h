#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace morphotex::app {

/// Where the demo scenes are: $MORPHOTEX_EXAMPLES, else the source tree's examples/.
[[nodiscard]] std::filesystem::path examples_dir();

/// The demo scenes whose mesh and photo are present, by name, sorted.
[[nodiscard]] std::vector<std::pair<std::string, std::filesystem::path>> available_demos();

/// The generated default scene (written once to the temporary folder).
[[nodiscard]] std::string generated_default_scene();

/// The scene `morphotex` opens without arguments: the elephant demo where its
/// fetched assets are present, otherwise the generated default scene, with a
/// one-line hint on stderr.
[[nodiscard]] std::string default_scene_path();

} // namespace morphotex::app
