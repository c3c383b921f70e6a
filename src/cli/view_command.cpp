#include "cli/view_command.h"

#include "cli/flag_values.h"

namespace morphotex::cli {

CLI::App* add_view_command(CLI::App& app, app::ViewerOptions& options) {
  auto* view = app.add_subcommand("view", "Open the interactive viewer (the default with no arguments)");
  view->add_option("scene", options.scene,
                   "SCENE.json, or a MESH to start a new scene with PHOTO (default: the elephant demo, or the "
                   "generated default scene without the fetched assets)");
  view->add_option("photo", options.photo, "With a mesh: the photo of the new scene (either order)");
  view->add_flag("--solve", options.solve, "Solve to convergence before the screenshot");
  view->add_option("--screenshot", options.screenshot, "Save the 3D view as this PNG and exit (scripted capture)");
  view->add_option_function<std::string>(
      "--size",
      [&options](const std::string& text) {
        try {
          options.screenshot_size = parse_size("--size", text, 16, 16, 16384, 16384);
        } catch (const std::exception& e) {
          throw CLI::ValidationError(e.what());
        }
      },
      "Screenshot size WIDTHxHEIGHT (default 1280x800)");
  view->add_option("--view", options.view, "Screenshot view: global, front, side or back")
      ->check(CLI::IsMember({"global", "front", "side", "back"}));
  view->add_option("--turntable", options.turntable, "Save N screenshots around the model, the first from --view, all at one framing (name_000.png ...)");
  view->add_flag("--transparent", options.transparent, "Transparent background in screenshots");
  view->add_flag("--no-deform", options.no_deform, "Texture only: keep the shape (as solve --no-deform)");
  view->add_flag("--photo-regions", options.photo_regions,
                 "Screenshot: each face tinted with its photo's colour (photo 0 orange, 1 blue, ...)");
  view->add_flag("--no-fill", options.no_fill,
                 "Screenshot: leave what no photo textures grey (the viewer fills it from the colours around)");
  view->add_flag("--face-edges", options.face_edges,
                 "Screenshot: the textured region ends at whole faces (as the solver's visibility decides them), "
                 "not per pixel where the photo stops seeing the surface");
  view->add_option("--orbit", options.orbit_degrees,
                   "Screenshot: turn the view this many degrees about the vertical (from the photo's view with "
                   "--view global: the model seen from another side)")
      ->check(finite_in(-36000, 36000));
  view->add_option("--elevation", options.elevation_degrees,
                   "Screenshot: look from this many degrees above the horizon (leaves the photo's view)")
      ->check(finite_in(-90, 90));
  view->add_option("--photo", options.photo_in_front,
                   "Screenshot: photo K in front, seen from its global camera with --view global (0: the first)")
      ->check(CLI::NonNegativeNumber);
  view->add_option("--benchmark-frames", options.benchmark_frames,
                   "Measure N frames while the solver runs and N idle, print median and 99th percentile");
  return view;
}

} // namespace morphotex::cli
