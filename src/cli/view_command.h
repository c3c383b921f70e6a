#pragma once

#include "app/viewer.h"

#include <CLI/CLI.hpp>

namespace morphotex::cli {

/// Adds `morphotex view [SCENE.json | MESH PHOTO] [--solve --screenshot out.png ...]`.
CLI::App* add_view_command(CLI::App& app, app::ViewerOptions& options);

} // namespace morphotex::cli
