#pragma once

#include <optional>
#include <string>
#include <utility>

namespace morphotex::app {

/// What `morphotex view` was asked for (its flags: cli/view_command.h).
struct ViewerOptions {
  std::string scene;           ///< a scene file, or a mesh (with `photo`); empty: the default scene
  std::string photo;           ///< with a mesh in `scene`: a new scene from the two
  bool solve = false;          ///< scripted capture: solve to convergence first
  std::string screenshot;      ///< scripted capture: save this PNG and exit
  std::pair<int, int> screenshot_size{1280, 800}; ///< width and height (the command line's --size)
  std::string view = "global"; ///< global | front | side | back
  int turntable = 0;           ///< scripted capture: this many frames around the model
  bool transparent = false;
  int benchmark_frames = 0;    ///< measure frame times while solving and idle, then exit
  bool no_deform = false;      ///< texture only, the shape kept (as `solve --no-deform`)
  bool no_fill = false;        ///< scripted capture: what no photo textures stays grey (the fill off)
  bool photo_regions = false;  ///< scripted capture: each face tinted with its photo's colour
  bool face_edges = false;     ///< scripted capture: the textured region ends at whole faces, not per fragment
  double orbit_degrees = 0;    ///< scripted capture: turn the view this far about the vertical
  std::optional<double> elevation_degrees; ///< scripted capture: look from this far above the horizon
  int photo_in_front = 0;      ///< scripted capture: the photo in front (its global view with view "global")
};

/// Opens the viewer, or runs the scripted capture when a screenshot is asked
/// for. Returns the process exit code.
int run_view(const ViewerOptions& options);

} // namespace morphotex::app
