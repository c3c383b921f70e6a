#include "io/scene.h"

#include "core/error.h"
#include "core/param_table.h"
#include "io/atomic_output.h"
#include "io/mesh_io.h"
#include "io/read_file.h"

#include <Eigen/Geometry>

#include <climits>
#include <cstdio>
#include <cstdlib>
#include <cmath>
#include <cstdint>
#include <limits>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

namespace fs = std::filesystem;
using nlohmann::json;

namespace morphotex::io {

namespace {

double finite_number(const json& value, const std::string& where) {
  if (!value.is_number()) throw InputError(where + " must be a number");
  const double x = value.get<double>();
  if (!std::isfinite(x)) throw InputError(where + " is not finite");
  return x;
}

/// A non-negative index or count that fits an int; an integral float (12.0,
/// as some tools write every number) is read as the integer it is.
int integer(const json& value, const std::string& where) {
  constexpr double kMax = std::numeric_limits<int>::max();
  if (value.is_number_unsigned()) {
    if (value.get<std::uint64_t>() > static_cast<std::uint64_t>(kMax))
      throw InputError(where + " " + value.dump() + " is out of range (at most " + std::to_string(INT_MAX) + ")");
    return static_cast<int>(value.get<std::uint64_t>());
  }
  if (value.is_number_integer()) {
    const std::int64_t x = value.get<std::int64_t>();
    if (x < INT_MIN || x > INT_MAX)
      throw InputError(where + " " + value.dump() + " is out of range");
    return static_cast<int>(x);
  }
  if (value.is_number_float()) {
    const double x = value.get<double>();
    if (!std::isfinite(x) || x != std::floor(x)) throw InputError(where + " must be an integer, got " + value.dump());
    if (x < INT_MIN || x > kMax) throw InputError(where + " " + value.dump() + " is out of range");
    return static_cast<int>(x);
  }
  throw InputError(where + " must be an integer");
}

template <int N>
Eigen::Matrix<double, N, 1> vector_of(const json& value, const std::string& where) {
  if (!value.is_array() || value.size() != N)
    throw InputError(where + " must be an array of " + std::to_string(N) + " numbers");
  Eigen::Matrix<double, N, 1> v;
  for (int k = 0; k < N; ++k) v(k) = finite_number(value[k], where + "[" + std::to_string(k) + "]");
  return v;
}

/// A "params" object: each setting of core::param_table() it names, as a
/// number (a whole-number setting also as 12.0, as some tools write it);
/// other keys ("deform", another tool's own) are left to the caller.
/// \param photo_only a photo's own "params": only per-photo settings
void read_param_values(const json& p, const std::string& where, ParamValues& into, bool photo_only) {
  if (!p.is_object()) throw InputError(where + " must be an object");
  for (const auto& [key, value] : p.items()) {
    if (photo_only && key == "deform")
      throw InputError(where + ".deform is a setting of the whole solve: give it in the scene's \"params\"");
    const core::ParamInfo* info = core::find_param(key);
    if (!info) continue;
    if (photo_only && info->scope() == core::ParamScope::Solve)
      throw InputError(where + "." + key + " is a setting of the whole solve: give it in the scene's \"params\"");
    into[key] = info->integer() ? integer(value, where + "." + key) : finite_number(value, where + "." + key);
  }
}

/// A value that came from a float (a slider) written as the float's shortest
/// decimal (0.6, not 0.6000000238418579); any other double as it is.
double tidy(double x) {
  // Beyond a float's range the cast itself is undefined: such a value came from no slider.
  if (!std::isfinite(x) || std::abs(x) > std::numeric_limits<float>::max()) return x;
  const float f = static_cast<float>(x);
  if (static_cast<double>(f) != x) return x;
  for (int digits = 1; digits <= 9; ++digits) {
    char text[32];
    std::snprintf(text, sizeof text, "%.*g", digits, static_cast<double>(f));
    const double shortest = std::strtod(text, nullptr);
    if (std::abs(shortest) <= std::numeric_limits<float>::max() && static_cast<float>(shortest) == f) return shortest;
  }
  return x;
}

std::string resolve(const std::string& scene_path, const std::string& entry) {
  const fs::path p(entry);
  if (p.is_absolute()) return p.string();
  return (fs::path(scene_path).parent_path() / p).lexically_normal().string();
}

} // namespace

namespace {

core::AffineCamera parse_camera(const json& c, const std::string& where) {
  if (!c.is_object() || !c.contains("M") || !c["M"].is_array() || c["M"].size() != 2 || !c.contains("c"))
    throw InputError(where + " must be {\"M\": [[m00, m01, m02], [m10, m11, m12]], \"c\": [cx, cy]}");
  core::AffineCamera camera;
  for (int r = 0; r < 2; ++r) camera.M.row(r) = vector_of<3>(c["M"][r], where + ".M").transpose();
  camera.c = vector_of<2>(c["c"], where + ".c");
  // Beyond this a projection leaves every range the rasteriser can cover.
  constexpr double kMaxEntry = 1e12;
  if (camera.M.cwiseAbs().maxCoeff() > kMaxEntry || camera.c.cwiseAbs().maxCoeff() > kMaxEntry)
    throw InputError(where + ": an entry beyond 1e12 (mesh units to pixels) projects the mesh out of any photo");
  if (!(camera.M.row(0).cross(camera.M.row(1)).norm() > 0))
    throw InputError(where + ": its two rows are parallel, so it sees no picture");
  return camera;
}

json camera_to_json(const core::AffineCamera& cam) {
  return {{"M", {{cam.M(0, 0), cam.M(0, 1), cam.M(0, 2)}, {cam.M(1, 0), cam.M(1, 1), cam.M(1, 2)}}},
          {"c", {cam.c(0), cam.c(1)}}};
}

/// A photo's "image", "features", "mask" and "camera", from the scene itself
/// (the single-photo form) or from an entry of "photos".
/// \param name "SCENE: " or "SCENE: photo 1, ", before every message
void parse_photo(const json& doc, const std::string& path, const std::string& name, ScenePhoto& photo) {
  if (!doc.contains("image") || !doc["image"].is_string()) throw InputError(name + "\"image\" must be a file name");
  if (!doc.contains("features") || !doc["features"].is_array())
    throw InputError(name + "\"features\" must be an array");
  photo.image_entry = doc["image"].get<std::string>();
  if (photo.image_entry.empty()) throw InputError(name + "\"image\" is empty: it must name a file");
  photo.image_path = resolve(path, photo.image_entry);

  for (std::size_t j = 0; j < doc["features"].size(); ++j) {
    const json& f = doc["features"][j];
    const std::string where = name + "feature " + std::to_string(j);
    if (!f.is_object()) throw InputError(where + " must be an object");
    FeatureSpec spec;
    if (f.contains("vertex") == f.contains("face"))
      throw InputError(where + " needs exactly one of \"vertex\" or \"face\"");
    if (f.contains("vertex")) spec.vertex = integer(f["vertex"], where + " vertex");
    if (f.contains("face")) {
      spec.face = integer(f["face"], where + " face");
      if (!f.contains("bary")) throw InputError(where + " on a face needs \"bary\"");
      spec.bary = vector_of<3>(f["bary"], where + " bary");
    }
    if (!f.contains("pixel")) throw InputError(where + " needs \"pixel\"");
    spec.pixel = vector_of<2>(f["pixel"], where + " pixel");
    if (f.contains("name")) {
      if (!f["name"].is_string()) throw InputError(where + " name must be a string");
      spec.name = f["name"].get<std::string>();
    }
    photo.features.push_back(spec);
  }
  if (doc.contains("camera")) photo.camera = parse_camera(doc["camera"], name + "camera");
  if (doc.contains("mask") && !doc["mask"].is_null()) {
    photo.mask = parse_mask(doc["mask"], name);
    if (!photo.mask.file_entry.empty()) photo.mask.file_path = resolve(path, photo.mask.file_entry);
  }
}

/// An entry {"mirror_of": k, "camera": ..., "params": ...} of "photos":
/// the mirror image of an earlier photo that is not a mirror itself.
void parse_mirror(const json& doc, const std::string& name, const Scene& scene, int k, ScenePhoto& photo) {
  if (k == 0) throw InputError(name + "\"mirror_of\": the first photo must be a photo of its own, not a mirror");
  const int of = integer(doc["mirror_of"], name + "mirror_of");
  if (of < 0 || of >= k)
    throw InputError(name + "\"mirror_of\" must name an earlier photo (0 to " + std::to_string(k - 1) + "), not " +
                     std::to_string(of));
  if (scene.photo_at(of).mirror_of)
    throw InputError(name + "\"mirror_of\": photo " + std::to_string(of) + " is a mirror itself; mirror photo " +
                     std::to_string(*scene.photo_at(of).mirror_of) + " instead");
  for (const char* key : {"image", "features", "mask"})
    if (doc.contains(key))
      throw InputError(name + "\"" + key + "\" comes from photo " + std::to_string(of) +
                       " in a mirrored photo: leave it out");
  photo.mirror_of = of;
  if (doc.contains("camera")) photo.camera = parse_camera(doc["camera"], name + "camera");
}

/// The picture flipped left to right.
Image mirrored(const Image& image) {
  Image out = image;
  out.file_bytes.clear(); // not the file's picture any more
  const std::size_t w = static_cast<std::size_t>(image.width);
  for (std::size_t y = 0; y < static_cast<std::size_t>(image.height); ++y)
    for (std::size_t x = 0; x < w; ++x)
      for (std::size_t c = 0; c < 4; ++c) out.rgba[(y * w + x) * 4 + c] = image.rgba[(y * w + (w - 1 - x)) * 4 + c];
  return out;
}

SubjectMask mirrored(const SubjectMask& mask, int width, int height) {
  SubjectMask out = mask;
  for (MaskPolygon& polygon : out.polygons)
    for (Eigen::Vector2d& p : polygon) p.x() = width - p.x();
  const std::size_t w = static_cast<std::size_t>(width);
  if (out.file_alpha.size() == w * static_cast<std::size_t>(height))
    for (std::size_t y = 0; y < static_cast<std::size_t>(height); ++y)
      for (std::size_t x = 0; x < w; ++x) out.file_alpha[y * w + x] = mask.file_alpha[y * w + (w - 1 - x)];
  return out;
}

std::string percent(double share) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f %%", 100 * share);
  return text;
}

} // namespace

void update_mirrors(Scene& scene) {
  bool any = false;
  for (const ScenePhoto& photo : scene.more_photos) any |= photo.mirror_of.has_value();
  if (!any) {
    scene.symmetry.reset();
    return;
  }
  if (!scene.symmetry || !scene.symmetry->map) {
    SceneSymmetry sym;
    sym.detected = !scene.symmetry_plane;
    sym.symmetry = scene.symmetry_plane ? core::measure_symmetry(scene.mesh, *scene.symmetry_plane)
                                        : core::detect_symmetry(scene.mesh);
    if (!(sym.symmetry.matched >= kMinMirrorMatch)) {
      int k = 1;
      while (!scene.photo_at(k).mirror_of) ++k;
      throw InputError(scene.path + ": photo " + std::to_string(k) + " mirrors photo " +
                       std::to_string(*scene.photo_at(k).mirror_of) + ", but the mesh is not symmetric enough: " +
                       (sym.detected ? "its best mirror plane" : "the scene's symmetry plane") + " maps " +
                       percent(sym.symmetry.matched) + " of the surface onto it (at least " + percent(kMinMirrorMatch) +
                       " needed; RMS gap " + percent(sym.symmetry.rms) + " of the diagonal)" +
                       (sym.detected ? "; give the plane as \"symmetry\": {\"plane\": [nx, ny, nz, d]}" : ""));
    }
    sym.map = std::make_shared<const core::MirrorMap>(scene.mesh, sym.symmetry.plane);
    scene.symmetry = std::move(sym);
  }
  scene.symmetry->mirrored_features = scene.symmetry->intrinsic_features = 0;
  for (ScenePhoto& photo : scene.more_photos) {
    if (!photo.mirror_of) continue;
    const ScenePhoto& source = scene.photo_at(*photo.mirror_of);
    photo.image_path = source.image_path;
    photo.photo = mirrored(source.photo);
    photo.mask = mirrored(source.mask, source.photo.width, source.photo.height);
    update_subject(photo);
    photo.features.clear();
    const std::vector<core::Feature> points = to_features(scene, source);
    for (std::size_t j = 0; j < points.size(); ++j) {
      const core::MirrorMap::Image image = (*scene.symmetry->map)(points[j].point);
      if (image.face < 0)
        throw InputError(scene.path + ": photo " + std::to_string(*photo.mirror_of) + ", feature " + std::to_string(j) +
                         ": no point of the mesh's surface mirrors it");
      FeatureSpec spec;
      spec.face = image.face;
      spec.bary = image.point.bary;
      spec.pixel = Eigen::Vector2d(source.image.width - points[j].pixel.x(), points[j].pixel.y());
      spec.name = source.features[j].name;
      photo.features.push_back(spec);
      ++scene.symmetry->mirrored_features;
      scene.symmetry->intrinsic_features += image.intrinsic ? 1 : 0;
    }
  }
}

Scene parse_scene(const std::string& path, std::string_view text) {
  const json doc = parse_json(path, text);
  const std::string name = path + ": ";
  if (!doc.is_object()) throw InputError(name + "the scene must be a JSON object");
  Scene scene;
  scene.path = path;
  if (!doc.contains("mesh") || !doc["mesh"].is_string()) throw InputError(name + "\"mesh\" must be a file name");
  scene.mesh_entry = doc["mesh"].get<std::string>();
  if (scene.mesh_entry.empty()) throw InputError(name + "\"mesh\" is empty: it must name a file");
  scene.mesh_path = resolve(path, scene.mesh_entry);

  if (doc.contains("photos")) {
    for (const char* key : {"image", "features", "mask", "camera"})
      if (doc.contains(key))
        throw InputError(name + "\"" + key + "\" belongs in an entry of \"photos\" when the scene has \"photos\"");
    const json& photos = doc["photos"];
    if (!photos.is_array() || photos.empty())
      throw InputError(name + "\"photos\" must be an array of at least one photo");
    if (photos.size() > static_cast<std::size_t>(core::kMaxPhotos))
      throw InputError(name + std::to_string(photos.size()) + " photos: at most " + std::to_string(core::kMaxPhotos) +
                       " are supported");
    for (std::size_t k = 0; k < photos.size(); ++k) {
      const std::string where = name + "photo " + std::to_string(k) + ", ";
      if (!photos[k].is_object()) throw InputError(name + "photo " + std::to_string(k) + " must be an object");
      ScenePhoto& photo = k == 0 ? static_cast<ScenePhoto&>(scene) : scene.more_photos.emplace_back();
      if (photos[k].contains("mirror_of"))
        parse_mirror(photos[k], where, scene, static_cast<int>(k), photo);
      else
        parse_photo(photos[k], path, where, photo);
      if (photos[k].contains("params")) read_param_values(photos[k]["params"], where + "params", photo.params, true);
    }
  } else {
    parse_photo(doc, path, name, scene);
  }
  if (doc.contains("symmetry")) {
    const json& sym = doc["symmetry"];
    if (!sym.is_object() || !sym.contains("plane"))
      throw InputError(name + "\"symmetry\" must be an object with \"plane\": [nx, ny, nz, d]");
    Eigen::Vector4d plane = vector_of<4>(sym["plane"], name + "symmetry.plane");
    // Scaled by its largest normal component first: a norm of numbers near 1e300 would overflow.
    const double largest = plane.head<3>().cwiseAbs().maxCoeff();
    if (!(largest > 0)) throw InputError(name + "symmetry.plane: its normal (the first three numbers) is zero");
    plane /= largest;
    const double length = plane.head<3>().norm();
    plane /= length;
    if (!plane.allFinite())
      throw InputError(name + "symmetry.plane: its offset is too large against its normal to be a plane");
    scene.symmetry_plane = core::SymmetryPlane{plane.head<3>(), plane(3)};
  }
  if (doc.contains("up")) {
    Eigen::Vector3d up = vector_of<3>(doc["up"], name + "up");
    const double largest = up.cwiseAbs().maxCoeff(); // scaled first, as the plane's normal
    if (!(largest > 0)) throw InputError(name + "up: the model's vertical [x, y, z] is zero");
    scene.up = (up / largest).normalized();
  }
  scene.params.camera = scene.camera; // photo 0's camera is the scene's
  scene.camera.reset();

  if (doc.contains("params")) {
    const json& p = doc["params"];
    if (!p.is_object()) throw InputError(name + "\"params\" must be an object");
    read_param_values(p, name + "params", scene.params.values, false);
    if (p.contains("deform")) {
      const json& mode = p["deform"];
      const auto parsed = mode.is_string() ? parse_deform_mode(mode.get<std::string>()) : std::nullopt;
      if (!parsed)
        throw InputError(name + "params.deform must be \"arap\", \"asap\", \"laplacian\" or \"sr-arap\", not " +
                         (mode.is_string() ? mode.dump() : std::string("a") + (mode.is_array() ? "n " : " ") + mode.type_name()));
      scene.params.deform = *parsed;
    }
  }
  return scene;
}

std::vector<std::string> Scene::input_files() const {
  std::vector<std::string> files{path, mesh_path};
  for (int k = 0; k < photo_count(); ++k) {
    if (photo_at(k).mirror_of) continue; // its source's files
    files.push_back(photo_at(k).image_path);
    if (!photo_at(k).mask.file_path.empty()) files.push_back(photo_at(k).mask.file_path);
  }
  return files;
}

void check_scene_features(Scene& scene, bool solvable) {
  const bool several = scene.photo_count() > 1;
  // Index ranges are checked here, where the message can say vertex or face.
  const int nv = scene.mesh.vertex_count(), nf = scene.mesh.face_count();
  for (int k = 0; k < scene.photo_count(); ++k) {
    ScenePhoto& photo = scene.photo_at(k);
    const std::string name = scene.path + ": " + (several ? "photo " + std::to_string(k) + ", " : "");
    for (std::size_t j = 0; j < photo.features.size(); ++j) {
      const FeatureSpec& spec = photo.features[j];
      const std::string where = name + "feature " + std::to_string(j);
      if (spec.vertex && (*spec.vertex < 0 || *spec.vertex >= nv))
        throw InputError(where + ": vertex " + std::to_string(*spec.vertex) + " is out of range (the mesh has " +
                         std::to_string(nv) + " vertices)");
      if (spec.face && (*spec.face < 0 || *spec.face >= nf))
        throw InputError(where + ": face " + std::to_string(*spec.face) + " is out of range (the mesh has " +
                         std::to_string(nf) + " faces)");
    }
    for (FeatureSpec& f : photo.features) {
      // A pixel a rounding error outside the photo's border is on the border.
      const Eigen::Vector2d size(photo.image.width, photo.image.height);
      if ((f.pixel.array() >= -kPixelTolerance).all() && (f.pixel.array() <= size.array() + kPixelTolerance).all())
        f.pixel = f.pixel.cwiseMax(Eigen::Vector2d::Zero()).cwiseMin(size);
    }
    for (std::size_t j = 0; j < photo.features.size(); ++j) {
      FeatureSpec& f = photo.features[j];
      if (!f.face) continue;
      // Tools print coordinates rounded (6 decimals: sums of 1 +- 3e-6, corners
      // of -1e-7): such a point is read, and normalised back onto its face.
      if (std::abs(f.bary.sum() - 1.0) > kBaryTolerance)
        throw InputError(name + "feature " + std::to_string(j) + ": barycentric coordinates sum to " +
                         std::to_string(f.bary.sum()) + ", not 1");
      if ((f.bary.array() < -kBaryTolerance).any())
        throw InputError(name + "feature " + std::to_string(j) +
                         ": negative barycentric coordinate (the point is outside its face)");
      f.bary = f.bary.cwiseMax(0.0);
      f.bary /= f.bary.sum();
    }
  }
  if (solvable) {
    try {
      core::check_features(to_problem(scene));
    } catch (const InputError& e) {
      throw InputError(scene.path + ": " + e.what());
    }
  }
}

Scene load_scene(const std::string& path, bool solvable) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw IoError(path + ": scene file not found");
  Scene scene = parse_scene(path, read_file(path, "scene file", kMaxJsonBytes));
  scene.mesh = load_mesh(scene.mesh_path);
  for (int k = 0; k < scene.photo_count(); ++k) {
    ScenePhoto& entry = scene.photo_at(k);
    if (entry.mirror_of) continue; // made from its source below
    Image photo = load_image(entry.image_path, false);
    load_mask_file(entry.mask, photo.width, photo.height);
    set_photo(entry, std::move(photo));
  }
  check_scene_features(scene, false); // the sources' features, before they are mirrored
  update_mirrors(scene);
  check_scene_features(scene, solvable);
  return scene;
}

void set_photo(ScenePhoto& scene, Image photo) {
  scene.photo = std::move(photo);
  update_subject(scene);
}

void update_subject(ScenePhoto& scene) { scene.image = compose_subject(scene.photo, scene.mask); }

std::vector<core::Feature> to_features(const Scene& scene) { return to_features(scene, scene); }

std::vector<core::Feature> to_features(const Scene& scene, const ScenePhoto& photo) {
  std::vector<core::Feature> features;
  for (const FeatureSpec& spec : photo.features) {
    core::Feature feature;
    if (spec.vertex) {
      feature.point = core::SurfacePoint::at_vertex(*spec.vertex);
    } else {
      feature.point.vertices = scene.mesh.F.row(*spec.face).transpose();
      feature.point.bary = spec.bary;
    }
    feature.pixel = spec.pixel;
    features.push_back(feature);
  }
  return features;
}

core::Problem to_problem(const Scene& scene) {
  core::Problem problem;
  problem.mesh = scene.mesh;
  problem.more_photos.resize(scene.more_photos.size());
  for (int k = 0; k < scene.photo_count(); ++k) {
    const ScenePhoto& from = scene.photo_at(k);
    core::Photo& photo = problem.photo(k);
    photo.image_width = from.image.width;
    photo.image_height = from.image.height;
    if (from.image.has_alpha) photo.alpha = from.image.alpha();
    photo.alpha_from_mask = !from.mask.empty();
    photo.features = to_features(scene, from);
  }
  return problem;
}

void apply_photo_cameras(const Scene& scene, core::SolverParams& params) {
  params.more_photos.clear();
  for (const ScenePhoto& photo : scene.more_photos) {
    core::PhotoParams p = params;
    p.known_camera = photo.camera;
    if (photo.mirror_of) p.shape_weight = 0; // it textures, the photos it mirrors shape
    params.more_photos.push_back(p);
  }
}

namespace {

/// A "params" object: whole-number settings as integers, the rest as the
/// shortest decimal of what a slider set.
json params_to_json(const ParamValues& values) {
  json out = json::object();
  for (const auto& [key, value] : values) {
    const core::ParamInfo* info = core::find_param(key);
    if (info && info->integer()) out[key] = static_cast<std::int64_t>(std::llround(value));
    else out[key] = tidy(value);
  }
  return out;
}

/// A photo's entries: "image", "features" and, where set, "mask" and "camera".
void photo_to_json(const ScenePhoto& photo, const std::optional<core::AffineCamera>& camera, json& doc) {
  doc["image"] = photo.image_entry;
  doc["features"] = json::array();
  for (const FeatureSpec& spec : photo.features) {
    json f;
    if (spec.vertex) f["vertex"] = *spec.vertex;
    if (spec.face) {
      f["face"] = *spec.face;
      f["bary"] = {spec.bary(0), spec.bary(1), spec.bary(2)};
    }
    f["pixel"] = {spec.pixel(0), spec.pixel(1)};
    if (!spec.name.empty()) f["name"] = spec.name;
    doc["features"].push_back(f);
  }
  if (!photo.mask.empty()) doc["mask"] = mask_to_json(photo.mask);
  if (camera) doc["camera"] = camera_to_json(*camera);
}

} // namespace

json scene_to_json(const Scene& scene) {
  json doc;
  doc["mesh"] = scene.mesh_entry;
  if (const auto& plane = scene.symmetry_plane)
    doc["symmetry"] = {{"plane", {plane->normal.x(), plane->normal.y(), plane->normal.z(), plane->offset}}};
  if (const auto& up = scene.up) doc["up"] = {up->x(), up->y(), up->z()};
  ParamValues values = scene.params.values;
  // With one photo, its own settings are the scene's: written in the single-photo form's "params".
  if (scene.more_photos.empty())
    for (const auto& [key, value] : static_cast<const ScenePhoto&>(scene).params) values[key] = value;
  json params = params_to_json(values);
  if (scene.params.deform) params["deform"] = deform_mode_name(*scene.params.deform);
  if (scene.more_photos.empty()) {
    // The single-photo form, key for key as scenes were always written.
    json photo;
    photo_to_json(scene, std::nullopt, photo);
    doc["image"] = photo["image"];
    doc["features"] = photo["features"];
    if (!params.empty()) doc["params"] = params;
    if (photo.contains("mask")) doc["mask"] = photo["mask"];
    if (const auto& cam = scene.params.camera) doc["camera"] = camera_to_json(*cam);
    return doc;
  }
  doc["photos"] = json::array();
  for (int k = 0; k < scene.photo_count(); ++k) {
    json photo;
    if (const auto of = scene.photo_at(k).mirror_of) {
      photo["mirror_of"] = *of;
      if (const auto& cam = scene.photo_at(k).camera) photo["camera"] = camera_to_json(*cam);
    } else {
      photo_to_json(scene.photo_at(k), k == 0 ? scene.params.camera : scene.photo_at(k).camera, photo);
    }
    if (!scene.photo_at(k).params.empty()) photo["params"] = params_to_json(scene.photo_at(k).params);
    doc["photos"].push_back(photo);
  }
  if (!params.empty()) doc["params"] = params;
  return doc;
}

void save_scene(const std::string& path, const Scene& scene) {
  const std::string text = scene_to_json(scene).dump(2) + "\n";
  // write_file checks every write and the close: a full disk is an error, never a truncated scene.
  write_file_atomically(path, text);
}

void keep_params(const core::SolverParams& params, Scene& scene) {
  scene.params.values.clear();
  for (const core::ParamInfo& info : core::param_table()) {
    const double value = info.get(params, 0);
    // Only when changed from the default, unless always saved: scenes saved before a setting existed and after stay alike.
    if (info.saved == core::ParamSaved::Always || value != info.fallback()) scene.params.values[std::string(info.key)] = value;
  }
  scene.params.deform = params.deform_mode;
  for (int k = 0; k < scene.photo_count(); ++k) {
    ParamValues& own = scene.photo_at(k).params;
    own.clear(); // photo 0's are the scene's
    for (const core::ParamInfo& info : core::param_table())
      if (k > 0 && info.scope() == core::ParamScope::Photo && info.get(params, k) != info.get(params, 0))
        own[std::string(info.key)] = info.get(params, k);
  }
}

void apply_scene_params(const Scene& scene, core::SolverParams& params) {
  for (const auto& [key, value] : scene.params.values)
    if (const core::ParamInfo* info = core::find_param(key)) info->set(params, 0, value);
  if (scene.params.deform) params.deform_mode = *scene.params.deform;
  if (scene.params.camera) params.known_camera = *scene.params.camera;
  apply_photo_cameras(scene, params); // photos 1, 2, ... start from photo 0's
  for (int k = 0; k < scene.photo_count(); ++k)
    for (const auto& [key, value] : scene.photo_at(k).params)
      if (const core::ParamInfo* info = core::find_param(key)) info->set(params, k, value);
}

const char* deform_mode_name(core::DeformMode mode) {
  switch (mode) {
  case core::DeformMode::Arap: return "arap";
  case core::DeformMode::SrArap: return "sr-arap";
  case core::DeformMode::Laplacian: return "laplacian";
  case core::DeformMode::Asap: return "asap";
  }
  return "arap";
}

std::optional<core::DeformMode> parse_deform_mode(std::string_view name) {
  if (name == "arap") return core::DeformMode::Arap;
  if (name == "laplacian") return core::DeformMode::Laplacian;
  if (name == "sr-arap") return core::DeformMode::SrArap;
  if (name == "asap") return core::DeformMode::Asap;
  return std::nullopt;
}

} // namespace morphotex::io
