#pragma once

#include "core/solver.h"

#include <functional>
#include <string>

namespace morphotex::cli {

struct SolveOptions {
  std::string scene;
  std::string out;
  core::SolverParams params;
  // Which params the command line set (they override the scene's).
  bool alpha_set = false, beta_set = false, epsilon_set = false, iterations_set = false, tolerance_set = false;
  bool silhouette_set = false, silhouette_max_pairs_set = false, deform_set = false;
  bool global_camera_set = false; ///< --global-camera given: fit even where the scene has a camera
  int threads = 0;
  bool preview = true;
  bool glb = false; ///< also write result.glb
  int preview_width = 0, preview_height = 0; ///< 0: the default size
};

/// `morphotex solve`: loads the scene, alternates to convergence printing a
/// line per iteration, writes DIR atomically. Returns the process exit code.
/// \throw Error subclasses for bad input (the caller prints one line)
int run_solve(const SolveOptions& options, const std::function<void(const std::string&)>& print);

/// `morphotex demo DIR`: writes the generated default scene (a bent tube and a
/// photo rendered from a known pose) into DIR: mesh.off, photo.png, scene.json.
void write_demo_scene(const std::string& dir);

} // namespace morphotex::cli
