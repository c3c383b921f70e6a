#pragma once

#include "core/solver.h"

#include <functional>
#include <string>
#include <vector>

namespace morphotex::cli {

struct SolveOptions {
  std::string scene;
  std::string out;
  /// The choices the command line made (deformation, cameras, linear solver);
  /// its numeric settings are in `flags`.
  core::SolverParams params;
  /// A setting of core::param_table() given on the command line: it
  /// overrides the scene's, for every photo.
  struct Flag {
    std::string key;  ///< the table's key ("silhouette")
    std::string name; ///< as typed ("--outline" or its alias "--silhouette"), for messages
    double value = 0;
  };
  std::vector<Flag> flags;
  bool deform_set = false;        ///< --deform given: over the scene's "deform"
  bool global_camera_set = false; ///< --global-camera given: fit even where the scene has a camera
  int threads = 0;
  bool preview = true;
  bool glb = false; ///< also write result.glb
  /// Colour the faces no photo textures from the textured ones around them
  /// (core::fill_surface), written as material "fill" on fill.png.
  bool fill = false;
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
