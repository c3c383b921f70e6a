#include "io/result_writer.h"

#include "io/fill_texture.h"
#include "io/gltf_writer.h"
#include "io/texture_atlas.h"

#include "core/param_table.h"
#include "core/operators.h"
#include "core/raster.h"

#include "core/error.h"
#include "core/quality.h"
#include "io/atomic_output.h"
#include "io/read_file.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cstdio>
#include <numbers>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <sstream>
#include <string_view>

namespace fs = std::filesystem;
using nlohmann::json;

namespace morphotex::io {

namespace {

void write_text(const fs::path& path, const std::string& text) { write_file(path.string(), text); }

/// The photo's format from its first bytes, whatever its name says.
std::string photo_extension(const std::string& bytes) {
  auto starts = [&](std::string_view magic) { return bytes.compare(0, magic.size(), magic) == 0; };
  if (starts("\x89PNG\r\n\x1a\n")) return ".png";
  if (starts("\xff\xd8\xff")) return ".jpg";
  if (starts("BM")) return ".bmp";
  return "";
}

} // namespace

SolveRecord start_record(const Scene& scene, const core::SolverParams& params) {
  SolveRecord record;
  record.scene_path = scene.path;
  record.params = params;
  record.vertex_count = scene.mesh.vertex_count();
  record.feature_count = static_cast<int>(scene.features.size());
  record.features = to_features(scene);
  for (const auto& f : scene.features) record.feature_names.push_back(f.name);
  record.faces = scene.mesh.F;
  record.photo_width = scene.image.width;
  record.photo_height = scene.image.height;
  if (scene.image.has_alpha) {
    record.subject = scene.image.alpha();
    for (auto& a : record.subject) a = a >= 128 ? 1 : 0;
  }
  for (const ScenePhoto& photo : scene.more_photos) {
    PhotoRecord& more = record.more_photos.emplace_back();
    more.features = to_features(scene, photo);
    for (const auto& f : photo.features) more.feature_names.push_back(f.name);
    more.photo_width = photo.image.width;
    more.photo_height = photo.image.height;
    more.mirror_of = photo.mirror_of;
    if (photo.image.has_alpha) {
      more.subject = photo.image.alpha();
      for (auto& a : more.subject) a = a >= 128 ? 1 : 0;
    }
  }
  if (scene.symmetry) {
    record.symmetry = *scene.symmetry;
    record.symmetry->map.reset();
  }
  return record;
}

namespace {

/// One photo's part of the report: how well its global camera explains it,
/// how closely its texture passes through its features, whether it folds.
/// The table's settings (core/param_table.cpp) for photo k: whole numbers as integers.
/// \param photo_only only the per-photo ones
json param_values(const core::SolverParams& params, int k, bool photo_only) {
  json out = json::object();
  for (const core::ParamInfo& info : core::param_table()) {
    if (photo_only && info.scope() != core::ParamScope::Photo) continue;
    const double value = info.get(params, k);
    if (info.integer()) out[std::string(info.key)] = static_cast<std::int64_t>(value);
    else out[std::string(info.key)] = value;
  }
  return out;
}

json photo_summary(const PhotoRecord& r, const Eigen::MatrixXi& faces, const Eigen::MatrixXd& V,
                   const core::PhotoView& view) {
  json report = json::object();
  if (!r.subject.empty()) {
    // How well the result's outline under the global camera matches the photo subject's.
    Eigen::MatrixXd projected(V.rows(), 2);
    for (Eigen::Index i = 0; i < V.rows(); ++i)
      projected.row(i) = view.global_camera.project(V.row(i).transpose()).transpose();
    const auto seen = core::covered_pixels(faces, projected, {}, r.photo_width, r.photo_height);
    std::size_t both = 0, either = 0;
    for (std::size_t k = 0; k < seen.size(); ++k) {
      both += seen[k] && r.subject[k];
      either += seen[k] || r.subject[k];
    }
    report["silhouette_iou"] = either ? static_cast<double>(both) / static_cast<double>(either) : 0.0;
  }
  const auto& cam = view.global_camera;
  report["global_camera"] = {{"M", {{cam.M(0, 0), cam.M(0, 1), cam.M(0, 2)}, {cam.M(1, 0), cam.M(1, 1), cam.M(1, 2)}}},
                             {"c", {cam.c(0), cam.c(1)}}};
  const Eigen::VectorXd errors = core::reprojection_errors(r.features, V, view.global_camera);
  Eigen::VectorXd local_errors(static_cast<Eigen::Index>(r.features.size()));
  for (std::size_t j = 0; j < r.features.size(); ++j) {
    const auto& point = r.features[j].point;
    Eigen::Vector2d uv = Eigen::Vector2d::Zero();
    for (int k = 0; k < 3; ++k) uv += point.bary(k) * view.uv.row(point.vertices(k)).transpose();
    local_errors(static_cast<Eigen::Index>(j)) = (uv - r.features[j].pixel).norm();
  }
  const auto summary = [](const Eigen::VectorXd& e) {
    std::vector<double> sorted(e.data(), e.data() + e.size());
    std::sort(sorted.begin(), sorted.end());
    const std::size_t n = sorted.size();
    const double median = n % 2 ? sorted[n / 2] : 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]);
    return json{{"mean", e.mean()}, {"median", median}, {"max", sorted.back()}};
  };
  if (errors.size() > 0) {
    report["reprojection_error"] = summary(errors);
    report["texture_reprojection_error"] = summary(local_errors);
    json per_feature = json::array();
    for (Eigen::Index j = 0; j < errors.size(); ++j) {
      json f = {{"index", j}, {"error", errors(j)}, {"texture_error", local_errors(j)}};
      if (static_cast<std::size_t>(j) < r.feature_names.size() && !r.feature_names[j].empty())
        f["name"] = r.feature_names[j];
      per_feature.push_back(f);
    }
    report["feature_errors"] = per_feature;
  }
  report["flipped_textured_faces"] =
      core::flipped_textured_faces(V, faces, view.uv, view.textured, view.global_camera);
  return report;
}

} // namespace

json make_report(const SolveRecord& r, const core::Snapshot& last, const core::SurfaceFill* fill) {
  json report;
  report["format"] = kReportFormat;
  report["scene"] = r.scene_path;
  // Every setting a run used, numbers from the one table: the report can be run again.
  report["params"] = {
      {"deform", r.params.deform ? deform_mode_name(r.params.deform_mode) : "none"},
      {"deform_camera", r.params.deform_camera == core::DeformCamera::Local ? "local" : "global"},
      {"global_camera", r.params.global_camera == core::GlobalCameraChoice::Paper ? "paper" : "robust"},
      {"linear_solver", core::to_string(r.params.linear_solver)},
  };
  report["params"].update(param_values(r.params, 0, false));
  if (const auto& cam = r.params.known_camera)
    report["params"]["known_camera"] = {
        {"M", {{cam->M(0, 0), cam->M(0, 1), cam->M(0, 2)}, {cam->M(1, 0), cam->M(1, 1), cam->M(1, 2)}}},
        {"c", {cam->c(0), cam->c(1)}}};
  // The rigid motion taken out of the shape into the cameras (Snapshot::frame_rotation).
  {
    const Eigen::Matrix3d& R = last.frame_rotation;
    const Eigen::Vector3d& t = last.frame_shift;
    report["frame"] = {{"rotation_taken_out_degrees", Eigen::AngleAxisd(R).angle() * 180.0 / std::numbers::pi},
                       {"rotation", {{R(0, 0), R(0, 1), R(0, 2)}, {R(1, 0), R(1, 1), R(1, 2)}, {R(2, 0), R(2, 1), R(2, 2)}}},
                       {"shift", {t(0), t(1), t(2)}}};
  }
  report["N"] = r.vertex_count;
  report["P"] = r.feature_count;
  report["converged"] = r.converged;
  // The outline's entries where any photo's outline term is on (a photo's own settings may turn it on).
  bool outline_on = r.params.outline > 0;
  for (const auto& photo : r.params.more_photos) outline_on |= photo.outline > 0;
  json steps = json::array();
  for (const auto& s : r.steps) {
    json step = {{"energy", s.energy},
                 {"detail_term", s.detail_term},
                 {"photo_term", s.photo_term},
                 {"ms",
                  {{"geodesic", s.ms.geodesic},
                   {"cameras", s.ms.cameras},
                   {"deform", s.ms.deform},
                   {"visibility", s.ms.visibility},
                   {"total", s.ms.total}}},
                 {"geodesics_recomputed", s.geodesics_recomputed},
                 {"edge_length_change", s.edge_length_change}};
    if (s.distance_error >= 0) step["distance_error"] = s.distance_error;
    if (outline_on) {
      step["silhouette_term"] = s.outline_term;
      step["silhouette_pairs"] = s.outline_pairs;
    }
    steps.push_back(step);
  }
  report["iterations"] = steps;
  std::size_t textured = 0;
  for (auto t : last.textured) textured += t;
  report["textured_faces"] = textured;
  report["faces"] = last.textured.size();
  const PhotoRecord first{r.features, r.feature_names, r.subject, r.photo_width, r.photo_height};
  const core::PhotoView first_view = last.photo(0);
  json summary = photo_summary(first, r.faces, last.V, first_view);
  report["warnings"] = r.warnings;
  for (auto& [key, value] : summary.items()) report[key] = value;
  if (!r.more_photos.empty()) {
    // Each photo on its own, and the share of the surface it textures (Snapshot::face_photo).
    const Eigen::VectorXd area = core::face_areas(last.V, r.faces);
    const double total = std::max(area.sum(), 1e-300);
    json photos = json::array();
    for (int k = 0; k < last.photo_count(); ++k) {
      const PhotoRecord& record = k == 0 ? first : r.more_photos[static_cast<std::size_t>(k - 1)];
      const core::PhotoView view = k == 0 ? first_view : last.photo(k);
      json photo = k == 0 ? summary : photo_summary(record, r.faces, last.V, view);
      double share = 0;
      std::size_t faces = 0;
      for (std::size_t f = 0; f < last.face_photo.size(); ++f)
        if (last.face_photo[f] == k) share += area(static_cast<Eigen::Index>(f)), ++faces;
      photo["textured_area"] = share / total;
      photo["textured_faces"] = faces;
      photo["seen_faces"] = std::count(view.textured.begin(), view.textured.end(), 1);
      photo["P"] = record.features.size();
      photo["params"] = param_values(r.params, k, true);
      if (record.mirror_of) photo["mirror_of"] = *record.mirror_of;
      photos.push_back(photo);
    }
    report["photos"] = photos;
    double any = 0;
    for (std::size_t f = 0; f < last.face_photo.size(); ++f)
      if (last.face_photo[f] >= 0) any += area(static_cast<Eigen::Index>(f));
    report["textured_area"] = any / total;
  }
  {
    // The surface by what colours it: a photo, the fill, or nothing.
    const Eigen::VectorXd area = core::face_areas(last.V, r.faces);
    const double total = std::max(area.sum(), 1e-300);
    double photo = 0, filled = 0;
    for (Eigen::Index f = 0; f < area.size(); ++f) {
      const bool textured = r.more_photos.empty() ? last.textured[static_cast<std::size_t>(f)] != 0
                                                  : last.face_photo[static_cast<std::size_t>(f)] >= 0;
      if (textured) photo += area(f);
      else if (fill && fill->filled[static_cast<std::size_t>(f)]) filled += area(f);
    }
    // A single-photo report without a fill stays as it was.
    if (fill) report["filled_area"] = filled / total;
    if (fill || !r.more_photos.empty()) report["untextured_area"] = std::max(0.0, (total - photo - filled) / total);
  }
  if (const auto& sym = r.symmetry) {
    // The mirror plane the mirrored photos' features went through, and how well it maps the mesh.
    const core::SymmetryPlane& plane = sym->symmetry.plane;
    report["symmetry"] = {{"plane", {plane.normal.x(), plane.normal.y(), plane.normal.z(), plane.offset}},
                          {"detected", sym->detected},
                          {"rms", sym->symmetry.rms},
                          {"matched_area", sym->symmetry.matched},
                          {"mirrored_features", sym->mirrored_features},
                          {"intrinsic_features", sym->intrinsic_features}};
  }
  return report;
}

namespace {

/// The v lines, one per vertex in input order.
void write_vertices(std::ostream& out, const Eigen::MatrixXd& V, char* line, std::size_t size) {
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    std::snprintf(line, size, "v %.9g %.9g %.9g\n", V(v, 0), V(v, 1), V(v, 2));
    out << line;
  }
}

/// The vn lines, area-weighted, one per vertex: Blender and MeshLab shade it smooth.
void write_normals(std::ostream& out, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, char* line, std::size_t size) {
  const Eigen::MatrixXd N = core::vertex_normals(V, F);
  for (Eigen::Index v = 0; v < N.rows(); ++v) {
    std::snprintf(line, size, "vn %.6g %.6g %.6g\n", N(v, 0), N(v, 1), N(v, 2));
    out << line;
  }
}

} // namespace

std::string material_name(int source, int photo_count) {
  if (source == kFillSource) return "fill";
  if (source < 0) return "untextured";
  return photo_count == 1 ? std::string("photo") : "photo" + std::to_string(source);
}

void write_obj(std::ostream& out, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& uv,
               const std::vector<std::uint8_t>& textured, int width, int height, const std::string& mtllib) {
  char line[160];
  out << "# morphotex result: " << V.rows() << " vertices, " << F.rows() << " faces\nmtllib " << mtllib << "\n";
  write_vertices(out, V, line, sizeof line);
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    std::snprintf(line, sizeof line, "vt %.9g %.9g\n", uv(v, 0) / width, 1.0 - uv(v, 1) / height);
    out << line;
  }
  write_normals(out, V, F, line, sizeof line);
  // Faces keep the input order; the material switches where it changes, and
  // untextured faces keep their (unused) vt, as results always had them. One
  // smoothing group: importers that go by groups, not normals (Blender's), shade it smooth too.
  out << "s 1\n";
  int current = -1;
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int material = textured[static_cast<std::size_t>(f)] ? 1 : 0;
    if (material != current) {
      out << (material ? "usemtl photo\n" : "usemtl untextured\n");
      current = material;
    }
    const long long a = F(f, 0) + 1, b = F(f, 1) + 1, c = F(f, 2) + 1;
    std::snprintf(line, sizeof line, "f %lld/%lld/%lld %lld/%lld/%lld %lld/%lld/%lld\n", a, a, a, b, b, b, c, c, c);
    out << line;
  }
}

void write_obj(std::ostream& out, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const TextureAtlas& atlas,
               int photo_count, const std::string& mtllib) {
  char line[160];
  out << "# morphotex result: " << V.rows() << " vertices, " << F.rows() << " faces";
  if (photo_count > 1) out << ", " << photo_count << " photos";
  out << ", on one texture atlas\nmtllib " << mtllib << "\n";
  write_vertices(out, V, line, sizeof line);
  for (const Eigen::Vector2d& t : atlas.uv) {
    std::snprintf(line, sizeof line, "vt %.9g %.9g\n", t.x(), 1.0 - t.y());
    out << line;
  }
  write_normals(out, V, F, line, sizeof line);
  out << "s 1\n";
  int current = std::numeric_limits<int>::min();
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    const int source = atlas.source[static_cast<std::size_t>(f)];
    if (source != current) {
      out << "usemtl " << material_name(source, photo_count) << "\n";
      current = source;
    }
    const long long a = F(f, 0) + 1, b = F(f, 1) + 1, c = F(f, 2) + 1;
    if (atlas.corner(f, 0) < 0) {
      std::snprintf(line, sizeof line, "f %lld//%lld %lld//%lld %lld//%lld\n", a, a, b, b, c, c);
    } else {
      const long long ta = atlas.corner(f, 0) + 1, tb = atlas.corner(f, 1) + 1, tc = atlas.corner(f, 2) + 1;
      std::snprintf(line, sizeof line, "f %lld/%lld/%lld %lld/%lld/%lld %lld/%lld/%lld\n", a, ta, a, b, tb, b, c, tc, c);
    }
    out << line;
  }
}

void check_result_folder(const std::string& dir, const std::vector<std::string>& inputs) {
  if (dir.empty()) throw InputError("--out: the output folder's name is empty");
  std::error_code ec;
  const fs::path target = fs::weakly_canonical(fs::absolute(dir), ec);
  if (ec) throw InputError(dir + ": cannot resolve the output folder (" + ec.message() + ")");
  for (const auto& input : inputs) {
    if (input.empty()) continue; // none (a scene without a mask file)
    const fs::path in = fs::weakly_canonical(fs::absolute(input), ec);
    if (ec) continue; // an input that cannot be resolved was refused when it was read
    const auto mismatch = std::mismatch(target.begin(), target.end(), in.begin(), in.end());
    if (mismatch.first == target.end())
      throw InputError(dir + ": holds the input " + input + "; choose another output folder");
  }
  check_output_folder(dir);
}

void check_output_file(const std::string& path, const std::vector<std::string>& inputs) {
  if (path.empty()) throw InputError("the output file's name is empty");
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec);
  const fs::path folder = absolute.parent_path();
  if (!fs::is_directory(folder, ec)) throw InputError(path + ": no folder " + folder.string() + " to write it in");
  if (fs::is_directory(absolute, ec)) throw InputError(path + ": is a folder; give a file name");
  const fs::path target = fs::weakly_canonical(absolute, ec);
  for (const auto& input : inputs) {
    if (input.empty()) continue;
    std::error_code same_error;
    const bool same = fs::equivalent(absolute, input, same_error) ||
                      (!ec && fs::weakly_canonical(fs::absolute(input), same_error) == target);
    if (same) throw InputError(path + ": is the input " + input + "; choose another name");
  }
}

void write_result(const std::string& dir, const Eigen::MatrixXi& F, const core::Snapshot& last,
                  const std::string& photo_path, const Image& photo, const json& report, const Image* preview,
                  bool glb) {
  write_result(dir, F, last, std::vector<ResultPhoto>{{photo_path, &photo}}, report, preview, glb);
}

void write_result(const std::string& dir, const Eigen::MatrixXi& F, const core::Snapshot& last,
                  const std::vector<ResultPhoto>& photos, const json& report, const Image* preview, bool glb,
                  const core::SurfaceFill* surface_fill) {
  std::vector<std::string> inputs;
  for (const auto& p : photos) inputs.push_back(p.path);
  check_result_folder(dir, inputs);
  const bool several = photos.size() > 1;
  // The photos keep their own bytes where their format is one every tool
  // reads; a photo with alpha is written as loaded (its background takes the
  // subject's colours, see load_image), so that other tools show what the
  // viewer shows. Their names are fixed, so that they never meet an output's.
  std::vector<std::string> names, bytes;
  for (std::size_t k = 0; k < photos.size(); ++k) {
    const Image& photo = *photos[k].image;
    bytes.push_back(photo.has_alpha ? std::string() : photo.file_bytes);
    const std::string ext = photo_extension(bytes.back());
    if (ext.empty()) bytes.back().clear();
    names.push_back((several ? "photo" + std::to_string(k) : std::string("photo")) + (ext.empty() ? ".png" : ext));
  }
  // Several photos or a fill: everything on one atlas (atlas.png), a material per source on it.
  const FillTexture fill = surface_fill ? bake_fill_texture(F, *surface_fill) : FillTexture{};
  std::optional<TextureAtlas> atlas;
  std::ostringstream obj;
  std::string mtl = "# morphotex materials\n";
  const auto add_material = [&](const std::string& name, const std::string& map) {
    mtl += "newmtl " + name + "\nKa 1 1 1\nKd 1 1 1\nKs 0 0 0\nillum 1\n" + (map.empty() ? "" : "map_Kd " + map + "\n") + "\n";
  };
  if (!several && fill.empty()) {
    write_obj(obj, last.V, F, last.uv, last.textured, photos[0].image->width, photos[0].image->height, "result.mtl");
    add_material("photo", names[0]);
  } else {
    std::vector<AtlasPhoto> sources;
    for (std::size_t k = 0; k < photos.size(); ++k) sources.push_back({photos[k].image, &last.uv_of(static_cast<int>(k))});
    atlas = bake_atlas(F, last.faces_by_photo(), sources, &fill);
    const int count = static_cast<int>(photos.size());
    write_obj(obj, last.V, F, *atlas, count, "result.mtl");
    // Every textured material on the atlas; where nothing is textured there is no atlas to name.
    for (int k = 0; k < count; ++k) add_material(material_name(k, count), atlas->empty() ? "" : "atlas.png");
    if (!fill.empty()) add_material("fill", "atlas.png");
  }
  mtl += "newmtl untextured\nKa 0.55 0.55 0.58\nKd 0.55 0.55 0.58\nKs 0 0 0\nillum 1\n";
  const std::string report_text = report.dump(2, ' ', false, json::error_handler_t::replace) + "\n";
  write_folder_atomically(dir, [&](const std::string& tmp) {
    const fs::path folder(tmp);
    write_text(folder / "result.obj", obj.str());
    write_text(folder / "result.mtl", mtl);
    for (std::size_t k = 0; k < photos.size(); ++k) {
      if (bytes[k].empty())
        save_png((folder / names[k]).string(), *photos[k].image);
      else
        write_text(folder / names[k], bytes[k]);
    }
    if (atlas && !atlas->empty()) save_png((folder / "atlas.png").string(), atlas->image);
    write_text(folder / "report.json", report_text);
    if (preview) save_png((folder / "preview.png").string(), *preview);
    if (glb && atlas) write_glb((folder / "result.glb").string(), F, last.V, *atlas, static_cast<int>(photos.size()));
    else if (glb) write_glb((folder / "result.glb").string(), F, last, *photos[0].image);
  });
}

} // namespace morphotex::io
