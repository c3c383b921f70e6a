#include "app/viewer_window.h"

#include "app/new_scene.h"
#include "core/draw_arrays.h"
#include "core/error.h"
#include "core/nearest_pixel.h"
#include "core/operators.h"
#include "core/raster.h"
#include "core/visibility.h"
#include "io/gltf_writer.h"
#include "io/image.h"
#include "io/mesh_io.h"
#include "io/read_file.h"
#include "io/result_colours.h"
#include "io/result_writer.h"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <chrono>
#include <filesystem>
#include <numbers>

namespace fs = std::filesystem;

namespace morphotex::app {

void Viewer::load(const std::string& path) {
  show_loaded(io::load_scene(path, false), false); // fewer than 4 features is a scene being authored
}

void Viewer::start_new_scene(const std::string& mesh, const std::string& photo) { show_loaded(new_scene(mesh, photo), true); }

void Viewer::show_loaded(io::Scene scene, bool fresh) {
  adopt_scene(std::move(scene));
  if (fresh) {
    say("new scene " + scene_.path + " (not saved yet): click the mesh, then the photo, to add a pair; "
        "4 pairs or more solve");
    (void)restore_autosave(); // an unsaved new scene of the same files, opened again: its edits come back
    restart(true);
    return;
  }
  if (!is_demo()) recent_.add(scene_.path);
  say("loaded " + scene_.path);
  (void)restore_autosave(); // replaces the message when it restores
  restart(true);
}

void Viewer::begin_loading(const std::string& what, std::function<io::Scene()> read, bool fresh) {
  if (loading()) {
    say("still loading " + loading_what_ + ": wait for it first");
    return;
  }
  loading_what_ = what;
  loading_fresh_ = fresh;
  loading_since_ = std::chrono::steady_clock::now();
  loading_ = std::async(std::launch::async, std::move(read));
  say("loading " + what);
}

bool Viewer::finish_loading() {
  if (!loading() || loading_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return false;
  try {
    show_loaded(loading_.get(), loading_fresh_);
    return true;
  } catch (const std::exception& e) {
    say(describe(e)); // the open scene stays as it was
    return false;
  }
}

void Viewer::on_scene_adopted() {
  photo_panel_.stop_drawing();
  view_ = std::make_unique<render::MeshView>();
  view_->set_faces(scene_.mesh.F);
  upload_photo();
  camera_.set_up(scene_.up.value_or(Eigen::Vector3d::UnitY()));
  camera_.reset(scene_.mesh.V);
  if (view_rect_.z > 1 && view_rect_.w > 1) camera_.frame(scene_.mesh.V, view_rect_.z / view_rect_.w);
  pending_.reset();
  resume_after_pair_ = false;
  selected_ = -1;
  upload_original();
}


namespace {

/// Photo k's colour for Display > "photo regions".
glm::vec3 photo_colour(int k) {
  static const glm::vec3 palette[] = {{0.95f, 0.55f, 0.15f}, {0.20f, 0.55f, 0.95f}, {0.25f, 0.80f, 0.35f},
                                      {0.70f, 0.35f, 0.90f}, {0.95f, 0.85f, 0.20f}, {0.20f, 0.85f, 0.85f}};
  return palette[static_cast<std::size_t>(k) % std::size(palette)];
}

/// The subject's outline, per fragment: each pixel's distance to the subject (empty without an alpha).
std::vector<float> subject_distance(const io::Image& image) {
  if (!image.has_alpha) return {};
  std::vector<std::uint8_t> inside(static_cast<std::size_t>(image.width) * image.height);
  for (std::size_t k = 0; k < inside.size(); ++k) inside[k] = image.rgba[4 * k + 3] >= 128;
  return core::nearest_inside_pixels(inside, image.width, image.height).distance;
}

} // namespace

void Viewer::upload_photo() {
  cancel_fill(); // the job reads the photos about to change
  fill_photos_.clear();
  for (int k = 0; k < scene_.photo_count(); ++k) fill_photos_.push_back(scene_.photo_at(k).image);
  const io::ScenePhoto& photo = active_photo();
  const io::Image& image = photo.image;
  view_->set_photo(image.width, image.height, image.rgba);
  if (!photo.mask.empty()) view_->set_photo_as_loaded(photo.photo.width, photo.photo.height, photo.photo.rgba);
  const std::vector<float> distance = subject_distance(image);
  view_->set_subject_distance(distance.empty() ? 0 : image.width, distance.empty() ? 0 : image.height, distance);
  // The other photos, in order, drawn over the one in front where they texture.
  view_->set_other_photo_count(scene_.photo_count() - 1);
  std::vector<glm::vec3> tints{photo_colour(active_photo_index())};
  int i = 0;
  for (int k = 0; k < scene_.photo_count(); ++k) {
    if (k == active_photo_index()) continue;
    const io::Image& other = scene_.photo_at(k).image;
    view_->set_other_photo(i++, other.width, other.height, other.rgba, subject_distance(other));
    tints.push_back(photo_colour(k));
  }
  view_->set_photo_tints(std::move(tints));
}







void Viewer::cancel_fill() {
  if (fill_job_.valid()) fill_job_.wait();
  fill_job_ = {};
  fill_stale_ = false;
}

void Viewer::request_fill() {
  const bool several = snapshot_ && snapshot_->photo_count() > 1;
  if ((!display_.draw.fill && !several) || !snapshot_ || !view_) return;
  if (fill_job_.valid()) {
    fill_stale_ = true;
    return;
  }
  // The faces as the model wears them: every photo's labelling, or the photo in front alone.
  std::vector<std::int8_t> face_photo = snapshot_->face_photo;
  const bool every = display_.every_photo && snapshot_->photo_count() > 1 && face_photo.size() == snapshot_->textured.size();
  if (!every) {
    const int k = std::min(active_photo_index(), snapshot_->photo_count() - 1);
    const std::vector<std::uint8_t> textured = k == 0 ? snapshot_->textured : snapshot_->photo(k).textured;
    face_photo.assign(textured.size(), -1);
    for (std::size_t f = 0; f < face_photo.size(); ++f) face_photo[f] = textured[f] ? static_cast<std::int8_t>(k) : -1;
  }
  std::vector<Eigen::MatrixXd> uvs;
  for (int k = 0; k < snapshot_->photo_count() && k < static_cast<int>(fill_photos_.size()); ++k)
    uvs.push_back(snapshot_->uv_of(k));
  fill_job_ = std::async(std::launch::async, [F = scene_.mesh.F, n = snapshot_->V.rows(), face_photo = std::move(face_photo),
                                              uvs = std::move(uvs), photos = &fill_photos_, fill = display_.draw.fill,
                                              same_exposure = scene_.exposure_groups()] {
    std::vector<const Eigen::MatrixXd*> uv_of;
    std::vector<core::PhotoPixels> pixels;
    for (std::size_t k = 0; k < uvs.size(); ++k) {
      uv_of.push_back(&uvs[k]);
      pixels.push_back({(*photos)[k].width, (*photos)[k].height, (*photos)[k].rgba.data()});
    }
    SurfaceColours out;
    // Several photos: their colours levelled where they meet, the fill from the levelled colours.
    out.levels = core::level_photos(core::seam_samples(F, face_photo, uv_of, pixels), static_cast<int>(pixels.size()),
                                    same_exposure);
    std::vector<Eigen::Array3f> gains, offsets;
    for (const core::ColourLevels& l : out.levels) gains.push_back(l.gain), offsets.push_back(l.offset);
    if (fill) out.fill = core::fill_surface(F, n, face_photo, uv_of, pixels, gains, offsets);
    glfwPostEmptyEvent(); // wake the render loop to show it
    return out;
  });
}

bool Viewer::take_fill(bool wait) {
  if (!fill_job_.valid()) return false;
  if (!wait && fill_job_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return false;
  SurfaceColours made;
  try {
    made = fill_job_.get();
  } catch (const std::exception& e) {
    say("fill: " + describe(e));
  }
  // The levels in the view's order: the photo in front, then the others.
  if (made.levels.size() == static_cast<std::size_t>(scene_.photo_count())) {
    const auto glm_of = [](const Eigen::Array3f& a) { return glm::vec3(a(0), a(1), a(2)); };
    std::vector<std::pair<glm::vec3, glm::vec3>> levels;
    const core::ColourLevels& front = made.levels[static_cast<std::size_t>(active_photo_index())];
    levels.emplace_back(glm_of(front.gain), glm_of(front.offset));
    for (int k = 0; k < scene_.photo_count(); ++k)
      if (k != active_photo_index())
        levels.emplace_back(glm_of(made.levels[static_cast<std::size_t>(k)].gain),
                            glm_of(made.levels[static_cast<std::size_t>(k)].offset));
    view_->set_photo_levels(std::move(levels));
  }
  const core::SurfaceFill& fill = made.fill;
  if (fill.colour.rows() == scene_.mesh.V.rows() && display_.draw.fill) {
    std::vector<float> rgba(static_cast<std::size_t>(fill.colour.rows()) * 4);
    for (Eigen::Index v = 0; v < fill.colour.rows(); ++v) {
      for (int c = 0; c < 3; ++c) rgba[static_cast<std::size_t>(v) * 4 + c] = fill.colour(v, c);
      rgba[static_cast<std::size_t>(v) * 4 + 3] = fill.coloured[static_cast<std::size_t>(v)] ? 1.0f : 0.0f;
    }
    view_->set_fill(rgba);
  }
  if (fill_stale_) {
    fill_stale_ = false;
    request_fill();
  }
  return true;
}

bool Viewer::poll_solver() {
  if (finish_loading()) return true;
  const bool filled = take_fill();
  const bool first = !snapshot_;
  const bool adopted = take_snapshot();
  if (adopted) {
    if (first && !user_moved_view_) display_.global_view = true; // first result: show it as the photo sees it
    upload();
  }
  report_worker_error();
  return adopted || filled;
}

void Viewer::upload_original() {
  global_bounds_.reset();
  const Eigen::MatrixXd& V = scene_.mesh.V;
  const Eigen::MatrixXd no_cameras = Eigen::MatrixXd::Zero(V.rows(), 8);
  const auto faces = static_cast<std::size_t>(scene_.mesh.F.rows());
  original_draw_ = core::DrawArrays::make(V, core::vertex_normals(V, scene_.mesh.F), no_cameras,
                                          std::vector<std::uint8_t>(faces, 0), std::vector<float>(faces, 0), nullptr);
  view_->set_shape(original_draw_.positions, original_draw_.normals, original_draw_.cameras, original_draw_.textured,
                   original_draw_.stretch);
  hide_other_photos();
}

void Viewer::hide_other_photos() {
  const auto none = std::make_shared<const std::vector<std::uint8_t>>(scene_.mesh.F.rows(), std::uint8_t{0});
  for (int i = 0; i < view_->other_photo_count(); ++i) view_->set_other_photo_shape(i, nullptr, none);
}

void Viewer::upload() {
  if (!snapshot_) return upload_original();
  const auto start = std::chrono::steady_clock::now();
  // The float copies come with the snapshot, made on the solver's thread; a
  // snapshot from elsewhere (the scripted capture's solve) gets them here.
  // The photo in front is the one the model wears: photo 0's arrays come
  // with the snapshot, another photo's are made here from its view.
  const int k = active_photo_index();
  const core::PhotoView view = k == 0 ? core::PhotoView{} : snapshot_->photo(k);
  const core::DrawArrays draw =
      k != 0 ? core::DrawArrays::make(snapshot_->V, snapshot_->normals, view.cameras, view.textured, view.stretch, nullptr)
      : snapshot_->draw.empty() ? core::DrawArrays::make(snapshot_->V, snapshot_->normals, snapshot_->cameras,
                                                         snapshot_->textured, snapshot_->stretch, nullptr)
                                : snapshot_->draw;
  const bool original = display_.show_original && !original_draw_.empty();
  // Every photo on the model: each face wears the one that textures it best,
  // the photo in front on its own faces and the others drawn over theirs.
  const bool every = display_.every_photo && snapshot_->photo_count() > 1 &&
                     snapshot_->face_photo.size() == static_cast<std::size_t>(scene_.mesh.F.rows()) &&
                     view_->other_photo_count() == snapshot_->photo_count() - 1;
  const auto faces_of = [&](int photo) {
    std::vector<std::uint8_t> flags(snapshot_->face_photo.size());
    for (std::size_t f = 0; f < flags.size(); ++f) flags[f] = snapshot_->face_photo[f] == photo;
    return std::make_shared<const std::vector<std::uint8_t>>(std::move(flags));
  };
  // Per-fragment edges: each photo may also reach into the free faces beside
  // its own, up to where it stops seeing the surface (its depth map and grazing angle).
  const bool edges = display_.draw.fragment_edges && !original;
  std::vector<std::uint8_t> free(static_cast<std::size_t>(scene_.mesh.F.rows()), 0);
  if (edges)
    for (std::size_t f = 0; f < free.size(); ++f)
      free[f] = every ? snapshot_->face_photo[f] < 0 : !(*draw.textured)[f];
  const auto flags_of = [&](std::shared_ptr<const std::vector<std::uint8_t>> wears) {
    if (!edges) return wears;
    return std::make_shared<const std::vector<std::uint8_t>>(core::fragment_edge_flags(scene_.mesh.F, *wears, free));
  };
  const double edge_length = edges ? core::mean_edge_length(snapshot_->V, scene_.mesh.F) : 0.0;
  const auto photo_camera = [&](int pass, int photo) {
    // The solver's visibility test, per fragment: its grazing angle and depth tolerance.
    const core::AffineCamera& camera = snapshot_->global_camera_of(photo);
    core::VisibilitySettings settings;
    settings.grazing_angle_degrees = params_.photo(photo).grazing_angle_degrees;
    const double grazing = settings.grazing_angle_degrees * std::numbers::pi / 180.0;
    const double tolerance = core::depth_tolerance(settings, edge_length, camera.scale());
    const auto packed = camera.packed();
    std::array<float, 8> rows{};
    for (int c = 0; c < 8; ++c) rows[static_cast<std::size_t>(c)] = static_cast<float>(packed(c));
    const io::Image& image = scene_.photo_at(photo).image;
    view_->set_photo_camera(pass, rows, edges ? image.width : 0, image.height, static_cast<float>(std::cos(grazing)),
                            static_cast<float>(tolerance));
  };
  view_->set_shape(original ? original_draw_.positions : draw.positions,
                   original ? original_draw_.normals : draw.normals, draw.cameras,
                   flags_of(every ? faces_of(k) : draw.textured), draw.stretch);
  photo_camera(0, k);
  if (!every) hide_other_photos();
  int i = 0;
  for (int j = 0; every && j < snapshot_->photo_count(); ++j) {
    if (j == k) continue;
    const core::DrawArrays other = core::DrawArrays::make(snapshot_->V, snapshot_->normals, snapshot_->photo(j).cameras,
                                                          {}, {}, nullptr);
    photo_camera(i + 1, j);
    view_->set_other_photo_shape(i++, other.cameras, flags_of(faces_of(j)));
  }
  upload_ms_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  update_global_bounds();
  if (!display_.draw.fill) view_->set_fill({});
  request_fill(); // the fill and, with several photos, their colour levels
}

void Viewer::save_scene() {
  if (is_demo()) {
    ask_file(FilePurpose::SaveAs, "The demos are part of morphotex: save your copy somewhere else.");
    return;
  }
  if (write_scene()) recent_.add(scene_.path);
}

void Viewer::save_scene_as(const std::string& path) {
  if (write_scene_as(path)) recent_.add(scene_.path);
}

void Viewer::export_obj(const std::string& dir) {
  if (!snapshot_) {
    say("nothing to export yet: run the solver");
    return;
  }
  try {
    io::check_result_folder(dir, input_files(true));
    io::Scene edited = scene_;
    for (int k = 0; k < edited.photo_count(); ++k) edited.photo_at(k).features = editor_.features(k);
    io::SolveRecord record = io::start_record(edited, params_);
    record.converged = snapshot_->converged;
    // Every step of the solve shown, up to the one shown (the worker may be a step ahead).
    for (const auto& step : worker_.steps(snapshot_->generation))
      if (step.iteration <= snapshot_->iteration) record.steps.push_back(step);
    if (record.steps.empty() || record.steps.back().iteration != snapshot_->iteration)
      record.steps = {io::StepRecord::of(*snapshot_)};
    // The photos levelled, each face the labelling's photo, and the fill where the view shows it.
    const io::ResultColours colours = io::colour_result(scene_, *snapshot_, display_.draw.fill);
    const core::SurfaceFill* fill = colours.fill ? &*colours.fill : nullptr;
    nlohmann::json report = io::make_report(record, *snapshot_, fill);
    if (!colours.levels.is_null()) report["colour_levels"] = colours.levels;
    io::write_result(dir, scene_.mesh.F, *snapshot_, colours.photos(scene_), report, nullptr, false, fill);
    say("exported " + (fs::path(dir) / "result.obj").string());
  } catch (const std::exception& e) {
    say(describe(e));
  }
}

void Viewer::export_glb(const std::string& path) {
  if (!snapshot_) {
    say("nothing to export yet: run the solver");
    return;
  }
  try {
    io::check_output_file(path, input_files(true));
    const io::ResultColours colours = io::colour_result(scene_, *snapshot_, display_.draw.fill);
    std::vector<const io::Image*> photos;
    for (const io::ResultPhoto& photo : colours.photos(scene_)) photos.push_back(photo.image);
    const io::FillTexture fill = colours.fill ? io::bake_fill_texture(scene_.mesh.F, *colours.fill) : io::FillTexture{};
    io::write_glb(path, scene_.mesh.F, *snapshot_, photos, fill.empty() ? nullptr : &fill);
    say("exported " + path);
  } catch (const std::exception& e) {
    say(describe(e));
  }
}

void Viewer::open(const std::string& path) {
  begin_loading(path, [path] { return io::load_scene(path, false); }, false);
}

void Viewer::drop(const std::vector<std::string>& paths) {
  // A drop never changes the open scene: a mesh or a photo (or both) start a
  // new one, its other file taken from the open scene.
  const OpenPlan plan = plan_open(paths, scene_.mesh_path, scene_.image_path);
  if (!plan.error.empty()) {
    say("drop: " + plan.error);
    return;
  }
  if (!plan.scene.empty()) open(plan.scene);
  else begin_loading(plan.mesh + " and " + plan.photo, [plan] { return new_scene(plan.mesh, plan.photo); }, true);
}


void Viewer::begin_pair(const Pick& pick) {
  photo_panel_.stop_drawing(); // the photo's clicks are the pair's again
  if (!pending_) {
    const auto status = worker_.status();
    resume_after_pair_ = status.running || status.busy;
    if (resume_after_pair_) worker_.pause();
  }
  pending_ = pick;
  say("picked face " + std::to_string(pick.face) + ": now click the matching point on the photo (Esc cancels)");
}

void Viewer::end_pair() {
  pending_.reset();
  if (resume_after_pair_ && auto_run_) worker_.run();
  resume_after_pair_ = false;
}

void Viewer::undo(bool redo) {
  if (!undo_edit(redo)) return;
  selected_ = -1; // the rows may have moved
}

void Viewer::clear_features() {
  selected_ = -1;
  end_pair();
  clear_all_features();
}

void Viewer::solve_now(int max_iterations) {
  core::Solver solver(io::to_problem(scene_), params_);
  while (!solver.converged() && solver.iteration() < max_iterations) {
    auto snap = solver.step();
    std::printf("iteration %2d  E %.6e  %.1f ms%s\n", snap->iteration, snap->energy, snap->ms.total,
                snap->converged ? "  converged" : "");
    snapshot_ = std::make_shared<const core::Snapshot>(std::move(*snap));
  }
  std::fflush(stdout);
  upload();
}

} // namespace morphotex::app
