// morphotex: texture and deform a triangle mesh from one casual photo.
#include "io/scene.h"
#include "cli/commands.h"
#include "cli/flag_values.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/param_table.h"

#include <CLI/CLI.hpp>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <cstdio>
#include <iostream>
#include <map>
#include <new>
#include <sstream>
#include <tuple>

#ifdef MORPHOTEX_HAS_VIEWER
#include "cli/view_command.h"
#endif

using namespace morphotex;

namespace {

std::atomic<bool> leaving{false};

/// A library that ends the process by itself while morphotex works does so
/// for want of memory (libgomp exits with 1 when it cannot start a thread
/// under `ulimit -v`): said as such, with the machine's exit code.
void on_unexpected_exit() {
  if (leaving) return;
  std::fputs("morphotex: not enough memory (a library ended the run: see its message above)\n", stderr);
  std::_Exit(kExitEnvironment);
}

/// Leaves at once after a failure of the machine: with memory exhausted the
/// libraries' own exit handlers can wait for ever (OpenBLAS's threads).
[[noreturn]] void leave_now(int code) {
  leaving = true;
  std::cout.flush();
  std::fflush(nullptr);
  std::_Exit(code);
}

} // namespace

int main(int argc, char** argv) {
  core::keep_freed_memory();
  std::atexit(on_unexpected_exit);
  struct Leaving { // every return from main is an expected exit
    ~Leaving() { leaving = true; }
  } expected_exit;
  CLI::App app{"morphotex: texture and deform a triangle mesh from one casual photo"};
  app.require_subcommand(0, 1);
  app.set_version_flag("--version", "morphotex " MORPHOTEX_VERSION);
  // One line for a bad command line too.
  app.failure_message([](const CLI::App*, const CLI::Error& e) {
    return "morphotex: " + std::string(e.what()) + " (see --help)\n";
  });

  cli::SolveOptions solve;
  auto* solve_cmd = app.add_subcommand("solve", "Solve a scene and write DIR/result.obj and DIR/report.json");
  solve_cmd->add_option("scene", solve.scene, "SCENE.json")->required();
  solve_cmd->add_option("--out", solve.out, "Output folder (written atomically)")->required();
  std::string deform_mode = "asap", deform_camera = "global", global_camera = "robust";
  auto* deform = solve_cmd->add_option("--deform", deform_mode, "asap (default: as-similar-as-possible, parts may grow and shrink), arap (as-rigid-as-possible), laplacian, or sr-arap (both arap and asap with bending stiffness)")
      ->check(CLI::IsMember({"arap", "asap", "laplacian", "sr-arap"}));
  solve_cmd->add_option("--deform-camera", deform_camera, "Camera of the projection term: global (default) or local")
      ->check(CLI::IsMember({"global", "local"}));
  bool no_deform = false;
  solve_cmd->add_flag("--no-deform", no_deform, "Texture only: keep the shape (the FlexiStickers baseline)");
  solve_cmd->add_option("--threads", solve.threads, "Worker threads (default: all cores)")->check(CLI::Range(1, 1024));
  auto* global_camera_option = solve_cmd->add_option(
      "--global-camera", global_camera,
      "robust (default: IRLS scaled-orthographic fit to all features) or paper (the local camera of the vertex "
      "nearest all features); either replaces a camera the scene gives");
  global_camera_option->check(CLI::IsMember({"robust", "paper"}));
  // Every numeric setting from the one table (core/param_table.cpp), an older name as a hidden alias.
  std::map<std::string, double> flag_values;
  std::vector<std::pair<const core::ParamInfo*, std::vector<CLI::Option*>>> table_options;
  for (const core::ParamInfo& info : core::param_table()) {
    double& value = flag_values[std::string(info.key)];
    std::ostringstream help;
    help << info.help << " (default " << (info.automatic && info.fallback() == *info.automatic ? "automatic" : cli::number_text(info.fallback()))
         << ")";
    auto* option = solve_cmd->add_option(std::string(info.flag), value, help.str())
                       ->check(cli::param_value(info))
                       ->type_name(info.integer() ? "INT" : "FLOAT");
    std::vector<CLI::Option*> names{option};
    if (!info.alias.empty()) {
      auto* alias = solve_cmd->add_option(std::string(info.alias), value, "As " + std::string(info.flag))
                        ->group("Older names, still accepted")
                        ->check(cli::param_value(info))
                        ->type_name(info.integer() ? "INT" : "FLOAT");
      alias->excludes(option);
      names.push_back(alias);
    }
    table_options.emplace_back(&info, names);
  }
  std::string linear_solver = "cholmod";
  solve_cmd->add_option("--linear-solver", linear_solver,
                        "Sparse solver: cholmod (default, SuiteSparse) or ldlt (Eigen's simplicial LDLT, slower)")
      ->check(CLI::IsMember({"cholmod", "ldlt"}));
  bool no_preview = false;
  solve_cmd->add_flag("--no-preview", no_preview, "Do not render DIR/preview.png");
  solve_cmd->add_flag("--glb", solve.glb, "Also write DIR/result.glb (binary glTF, the photo embedded)");
  solve_cmd->add_flag("--fill", solve.fill,
                      "Colour the faces no photo textures from the textured ones around them (a smooth diffusion), "
                      "as material \"fill\" on DIR/fill.png");
  std::string preview_size;
  solve_cmd->add_option("--preview-size", preview_size, "Size of DIR/preview.png, WxH (default: panels 400 pixels high)");

  std::string demo_dir;
  auto* demo_cmd = app.add_subcommand("demo", "Write the generated default scene (bent tube + photo) into DIR");
  demo_cmd->add_option("dir", demo_dir, "Output folder")->required();

#ifdef MORPHOTEX_HAS_VIEWER
  app::ViewerOptions view;
  auto* view_cmd = cli::add_view_command(app, view);
#endif

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e); // 0 for --help and --version
    return code == 0 ? 0 : kExitInput;
  }

  try {
    core::reserve_blas_workspace();
    if (*solve_cmd) {
      solve.params.deform = !no_deform;
      solve.params.deform_mode = *io::parse_deform_mode(deform_mode); // checked above
      solve.params.deform_camera = deform_camera == "local" ? core::DeformCamera::Local : core::DeformCamera::Global;
      solve.params.global_camera =
          global_camera == "paper" ? core::GlobalCameraChoice::Paper : core::GlobalCameraChoice::Robust;
      solve.params.linear_solver = core::parse_linear_solver(linear_solver);
      solve.preview = !no_preview;
      if (!preview_size.empty())
        std::tie(solve.preview_width, solve.preview_height) =
            cli::parse_size("--preview-size", preview_size, 64, 32, 16384, 16384);
      for (const auto& [info, names] : table_options)
        for (const CLI::Option* name : names)
          if (name->count() > 0)
            solve.flags.push_back({std::string(info->key), name->get_name(), flag_values[std::string(info->key)]});
      solve.deform_set = deform->count() > 0;
      solve.global_camera_set = global_camera_option->count() > 0;
      return cli::run_solve(solve, [](const std::string& line) { std::cout << line << std::endl; });
    }
    if (*demo_cmd) {
      cli::write_demo_scene(demo_dir);
      std::cout << "wrote " << demo_dir << "/scene.json" << std::endl;
      return 0;
    }
#ifdef MORPHOTEX_HAS_VIEWER
    (void)view_cmd; // `morphotex` alone opens the viewer on the default scene
    return app::run_view(view);
#else
    std::cerr << "morphotex: this build has no viewer; use 'morphotex solve SCENE.json --out DIR'" << std::endl;
    return 2;
#endif
  } catch (const EnvironmentError& e) {
    std::cerr << "morphotex: " << e.what() << std::endl;
    leave_now(kExitEnvironment);
  } catch (const GlError& e) {
    std::cerr << "morphotex: graphics: " << e.what() << std::endl;
    return kExitEnvironment;
  } catch (const Error& e) {
    std::cerr << "morphotex: " << e.what() << std::endl;
    return kExitInput;
  } catch (const std::bad_alloc&) {
    std::cerr << "morphotex: not enough memory for this scene" << std::endl;
    leave_now(kExitEnvironment);
  } catch (const std::filesystem::filesystem_error& e) {
    // A path the file system refuses: a symlink loop, a name too long, no permission.
    std::cerr << "morphotex: " << e.path1().string() << ": " << e.code().message() << std::endl;
    return e.code() == std::errc::permission_denied || e.code() == std::errc::no_space_on_device ||
                   e.code() == std::errc::read_only_file_system
               ? kExitEnvironment
               : kExitInput;
  } catch (const std::exception& e) {
    std::cerr << "morphotex: unexpected error (a bug; please report it): " << e.what() << std::endl;
    return kExitBug;
  }
}
