#include "cli/commands.h"

#include "core/error.h"
#include "core/parallel.h"
#include "core/param_table.h"
#include "io/default_scene.h"
#include "io/preview.h"
#include "io/result_colours.h"
#include "io/result_writer.h"
#include "io/scene.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>

namespace morphotex::cli {

namespace {

/// ", outline E (K pairs)" when the silhouette term is on.
std::string outline_text(const core::Snapshot& snap) {
  if (snap.outline_pairs == 0) return "";
  char text[64];
  std::snprintf(text, sizeof text, ", outline %.4e over %d pairs", snap.outline_term, snap.outline_pairs);
  return text;
}

} // namespace

int run_solve(const SolveOptions& options, const std::function<void(const std::string&)>& print) {
  if (options.threads > 0) core::set_thread_count(options.threads);
  const io::Scene scene = io::load_scene(options.scene);
  // Before any work: the result must not replace the inputs or unrelated files.
  std::vector<std::string> inputs = scene.input_files();
  inputs.push_back(options.scene);
  io::check_result_folder(options.out, inputs);
  // The scene's settings over the defaults, the command line's over both.
  core::SolverParams params = options.params;
  io::apply_scene_params(scene, params);
  if (options.deform_set) params.deform_mode = options.params.deform_mode;
  if (options.global_camera_set) { // --global-camera fits every photo's
    params.known_camera.reset();
    for (auto& photo : params.more_photos) photo.known_camera.reset();
  }
  for (const auto& flag : options.flags) core::find_param(flag.key)->set_everywhere(params, flag.value);

  try {
    core::check_params(params);
  } catch (const InputError& e) {
    throw InputError(options.scene + " (params and flags): " + e.what());
  }

  std::size_t total_features = 0;
  for (int k = 0; k < scene.photo_count(); ++k) total_features += scene.photo_at(k).features.size();
  // About 12 KiB per vertex (docs/benchmarks.md) and the dense distance and
  // weight matrices: refused now under an address-space limit it would not fit.
  core::check_address_space(std::size_t(12) * 1024 * static_cast<std::size_t>(scene.mesh.vertex_count()) +
                                std::size_t(32) * static_cast<std::size_t>(scene.mesh.vertex_count()) *
                                    total_features,
                            "this scene (" + std::to_string(scene.mesh.vertex_count()) + " vertices)");
  core::Solver solver(io::to_problem(scene), params);
  std::vector<std::string> warnings = solver.warnings();
  const auto outline_flag = std::find_if(options.flags.begin(), options.flags.end(),
                                         [](const SolveOptions::Flag& flag) { return flag.key == "silhouette"; });
  if (outline_flag != options.flags.end() && params.outline > 0 && !scene.image.has_alpha)
    warnings.push_back(outline_flag->name + ": the photo has no subject (no alpha channel, and the scene has no \"mask\"), "
                       "so the outline term is off; outline the subject in the viewer or give a mask");
  for (const auto& warning : warnings) print("warning: " + warning);

  io::SolveRecord record = io::start_record(scene, params);
  record.warnings = warnings;
  char line[320];
  std::string photos;
  if (scene.photo_count() > 1) {
    photos = " in " + std::to_string(scene.photo_count()) + " photos (";
    for (int k = 0; k < scene.photo_count(); ++k)
      photos += (k ? " + " : "") + std::to_string(scene.photo_at(k).features.size());
    photos += ")";
  }
  std::snprintf(line, sizeof line, "solving %s: %d vertices, %d features%s, alpha %.3g, beta %.3g, epsilon %.3g",
                options.scene.c_str(), record.vertex_count, static_cast<int>(total_features), photos.c_str(), params.alpha,
                params.beta, params.epsilon);
  print(line);
  if (const auto& sym = scene.symmetry) {
    const Eigen::Vector3d& n = sym->symmetry.plane.normal;
    std::snprintf(line, sizeof line,
                  "mirror: %s plane (%.3f, %.3f, %.3f) . x = %.4g maps %.1f %% of the surface (RMS gap %.2f %% of the "
                  "diagonal); %d features mirrored, %d of them by geodesic distances where the pose is not symmetric",
                  sym->detected ? "detected" : "the scene's", n.x(), n.y(), n.z(), sym->symmetry.plane.offset,
                  100 * sym->symmetry.matched, 100 * sym->symmetry.rms, sym->mirrored_features, sym->intrinsic_features);
    print(line);
  }
  std::optional<core::Snapshot> last_step;
  while (!solver.converged() && solver.iteration() < params.iterations) {
    auto snap = solver.step();
    if (!snap) break;
    std::snprintf(line, sizeof line,
                  "iteration %2d  E %.6e  (detail %.4e, photo %.4e%s)  %.1f ms  [geodesic %.1f, cameras %.1f, "
                  "deform %.1f, visibility %.1f]%s",
                  snap->iteration, snap->energy, snap->detail_term, snap->photo_term, outline_text(*snap).c_str(),
                  snap->ms.total,
                  snap->ms.geodesic, snap->ms.cameras, snap->ms.deform, snap->ms.visibility,
                  snap->converged ? "  converged" : "");
    print(line);
    record.steps.push_back(io::StepRecord::of(*snap));
    last_step = std::move(snap);
  }
  // Warnings that only the solve could find (a system that needed a stronger anchor).
  for (const std::string& warning : solver.warnings())
    if (std::find(record.warnings.begin(), record.warnings.end(), warning) == record.warnings.end()) {
      record.warnings.push_back(warning);
      print("warning: " + warning);
    }
  record.converged = solver.converged();
  const core::Snapshot& last = *last_step;
  std::size_t textured = 0;
  if (scene.photo_count() == 1)
    for (auto t : last.textured) textured += t;
  else
    for (auto p : last.face_photo) textured += p >= 0;
  if (textured == 0) {
    record.warnings.push_back("no face is textured: no visible face of the mesh lands on the photo's subject");
    print("warning: " + record.warnings.back());
  }
  // Several photos levelled where they meet, and the fill (io::colour_result).
  const io::ResultColours colours = io::colour_result(scene, last, options.fill);
  const core::SurfaceFill* fill = colours.fill ? &*colours.fill : nullptr;
  nlohmann::json report = io::make_report(record, last, fill);
  if (!colours.levels.is_null()) report["colour_levels"] = colours.levels;
  io::Image preview;
  if (options.preview) {
    Eigen::MatrixXd pixels(scene.features.size(), 2);
    for (std::size_t j = 0; j < scene.features.size(); ++j) pixels.row(j) = scene.features[j].pixel.transpose();
    preview = io::render_preview(scene.mesh.V, last.V, scene.mesh.F, last.uv, last.textured, scene.image,
                                 last.global_camera, pixels, options.preview_width, options.preview_height);
  }
  io::write_result(options.out, scene.mesh.F, last, colours.photos(scene), report,
                   options.preview ? &preview : nullptr, options.glb, fill);
  std::snprintf(line, sizeof line, "%s after %d iterations; %zu of %zu faces textured; wrote %s/result.obj",
                record.converged ? "converged" : "stopped (iteration limit)", solver.iteration(), textured,
                last.textured.size(), options.out.c_str());
  print(line);
  return 0;
}

void write_demo_scene(const std::string& dir) { io::write_default_scene(dir); }

} // namespace morphotex::cli
