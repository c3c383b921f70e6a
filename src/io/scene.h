#pragma once

#include "core/solver.h"
#include "core/symmetry.h"
#include "io/image.h"
#include "io/subject_mask.h"

#include <nlohmann/json.hpp>

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace morphotex::io {

/// How far a face feature's barycentric coordinates may be from summing to 1
/// (or below 0) and still be read, as rounded by the tool that wrote them.
inline constexpr double kBaryTolerance = 1e-4;

/// How far (pixels) a feature's pixel may be outside the photo and still be
/// read, as on its border: the rounding of a tool that printed it.
inline constexpr double kPixelTolerance = 0.01;

/// A feature as the scene file writes it: on a vertex, or on a face at
/// barycentric coordinates; and its pixel.
struct FeatureSpec {
  std::optional<int> vertex;
  std::optional<int> face;
  Eigen::Vector3d bary = Eigen::Vector3d(1, 0, 0);
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();
  std::string name; ///< optional landmark name ("left eye"), kept through a save
};

/// Numeric settings by their key in core::param_table() ("alpha",
/// "silhouette", ...): only those a file gives.
using ParamValues = std::map<std::string, double, std::less<>>;

/// The "params" object of a scene; every field optional.
struct SceneParams {
  ParamValues values; ///< the solve's, and every photo's unless a photo gives its own
  std::optional<core::DeformMode> deform; ///< "deform": "arap", "laplacian" or "sr-arap"
  /// The scene's "camera": the photo's viewpoint where it is known (for
  /// instance measured from a circle in the photo); replaces the fitted global camera.
  std::optional<core::AffineCamera> camera;

  [[nodiscard]] std::optional<double> value(std::string_view key) const {
    const auto it = values.find(key);
    return it == values.end() ? std::nullopt : std::optional<double>(it->second);
  }
};

/// One photo of a scene: its file, what it shows (the subject, through an
/// optional mask) and its features.
struct ScenePhoto {
  std::string image_path;  ///< as resolved against the scene's folder
  std::string image_entry; ///< as written in the file
  Image photo;      ///< as decoded: the colours and alpha of the file
  SubjectMask mask; ///< where the scene says what the subject is
  Image image;      ///< what is textured with: the photo, the mask as its alpha (set_photo, update_subject)
  std::vector<FeatureSpec> features;
  /// Photos 1, 2, ... only: the photo's known camera (photo 0's is params.camera).
  std::optional<core::AffineCamera> camera;
  /// In the "photos" form, the photo's own "params": settings of a photo
  /// (core::ParamScope::Photo) that differ from the scene's.
  ParamValues params;
  /// Photos 1, 2, ... only: {"mirror_of": k}, the mirror image of photo k
  /// (update_mirrors): its photo and mask flipped left to right, its
  /// features photo k's on the mesh points symmetric to them. Only the
  /// entry, its camera and params are written.
  std::optional<int> mirror_of;
};

/// How a scene's mirrored photos found their features.
struct SceneSymmetry {
  core::Symmetry symmetry;  ///< the plane used and how well it maps the mesh
  bool detected = false;    ///< found by core::detect_symmetry, not given by the scene
  int mirrored_features = 0; ///< features mirrored
  int intrinsic_features = 0; ///< of those, found by geodesic distances (the pose not symmetric there)
  std::shared_ptr<const core::MirrorMap> map; ///< kept for the edits that follow
};

/// The least share of the surface a mirror plane must map onto the surface
/// (core::Symmetry::matched) for a mirrored photo: below it the mesh is not
/// the mirror image of itself and the mirrored photo would paint the wrong parts.
inline constexpr double kMinMirrorMatch = 0.1;

/// SCENE.json, with one photo: {"mesh": ..., "image": ..., "features": [...],
/// "params": {...}, "camera": {"M": [[3], [3]], "c": [2]}, "mask": ...}; with
/// several: {"mesh": ..., "photos": [{"image": ..., "features": [...],
/// "mask": ..., "camera": ...}, ...], "params": {...}}. Paths are relative to
/// the scene file; params, camera and mask optional. Photo 0 is the scene
/// itself (the single-photo form), further photos are in more_photos; a
/// scene with one photo is written in the single-photo form.
struct Scene : ScenePhoto {
  std::string path;       ///< the scene file
  std::string mesh_path;  ///< as resolved against the scene's folder
  std::string mesh_entry; ///< as written in the file
  core::Mesh mesh;
  SceneParams params;
  std::vector<ScenePhoto> more_photos;
  /// "symmetry": {"plane": [nx, ny, nz, d]} as the file gives it (n . x = d in mesh units).
  std::optional<core::SymmetryPlane> symmetry_plane;
  /// With a mirrored photo: the symmetry its features were mirrored through (update_mirrors).
  std::optional<SceneSymmetry> symmetry;
  /// "up": [x, y, z], the model's vertical (unit): the viewer orbits about it. None: +y.
  std::optional<Eigen::Vector3d> up;

  [[nodiscard]] int photo_count() const { return 1 + static_cast<int>(more_photos.size()); }
  [[nodiscard]] const ScenePhoto& photo_at(int k) const {
    return k == 0 ? *this : more_photos[static_cast<std::size_t>(k - 1)];
  }
  [[nodiscard]] ScenePhoto& photo_at(int k) { return k == 0 ? *this : more_photos[static_cast<std::size_t>(k - 1)]; }
  /// Per photo, the photo whose exposure it shares: its own index, or its source's for a mirror.
  [[nodiscard]] std::vector<int> exposure_groups() const {
    std::vector<int> out;
    for (int k = 0; k < photo_count(); ++k) out.push_back(photo_at(k).mirror_of.value_or(k));
    return out;
  }
  /// Every file the scene reads: the scene, the mesh, each photo and mask.
  [[nodiscard]] std::vector<std::string> input_files() const;
};

/// The scene file's content alone (entries resolved against `path`; no mesh
/// or photo loaded, features not yet checked against them).
/// \throw InputError naming the file and the field
[[nodiscard]] Scene parse_scene(const std::string& path, std::string_view text);

/// Checks the features against the scene's mesh and photo, and normalises
/// rounded barycentric coordinates (see kBaryTolerance).
/// \param solvable also core::check_features
/// \throw InputError naming the file and the feature
void check_scene_features(Scene& scene, bool solvable);

/// Reads the scene, its mesh and its photo and checks the features against them.
/// \param solvable also require a solvable feature set (at least 4, not on
///        one line, no duplicates: core::check_features); the viewer opens
///        scenes still being authored without it
/// \throw IoError for files that are missing or unreadable
/// \throw InputError naming the file and feature for bad content
[[nodiscard]] Scene load_scene(const std::string& path, bool solvable = true);

/// Sets a photo (as decoded, colours untouched) and composes the image
/// textured with from it and the photo's mask.
void set_photo(ScenePhoto& scene, Image photo);

/// Composes the image again after the mask changed.
void update_subject(ScenePhoto& scene);

/// Derives every mirrored photo (ScenePhoto::mirror_of) from its source: the
/// photo, mask and features flipped, the features' mesh points mirrored
/// (core::MirrorMap). The symmetry is the scene's plane, or detected once and kept.
/// \throw InputError naming the scene when the mesh is not symmetric enough
///        (kMinMirrorMatch), with the share and RMS measured
void update_mirrors(Scene& scene);

/// Photo 0's features as surface points with their pixels.
[[nodiscard]] std::vector<core::Feature> to_features(const Scene& scene);
/// A photo's features as surface points on the scene's mesh.
[[nodiscard]] std::vector<core::Feature> to_features(const Scene& scene, const ScenePhoto& photo);

/// The solver settings of photos 1, 2, ...: photo 0's, each with its own known camera.
void apply_photo_cameras(const Scene& scene, core::SolverParams& params);

/// Turns the scene into the solver's problem (features as surface points, the
/// photo's alpha as silhouette).
/// \throw InputError naming the scene file and the feature
[[nodiscard]] core::Problem to_problem(const Scene& scene);

/// The scene as JSON (mesh and image entries as written, features, params).
[[nodiscard]] nlohmann::json scene_to_json(const Scene& scene);

/// Writes the scene file atomically.
void save_scene(const std::string& path, const Scene& scene);

/// Keeps what a user tuned with the scene, for saving: every setting of
/// core::param_table() saved always or changed from its default (the
/// scene's "params", photo 0's included), the deformation mode, and each
/// further photo's settings where they differ from photo 0's (its own
/// "params"). The scene's cameras are left as they are.
void keep_params(const core::SolverParams& params, Scene& scene);

/// Applies the scene's settings over `params`: the scene's "params" (the
/// solve's and photo 0's), its deformation mode and camera, then each further
/// photo's camera and own "params" (apply_photo_cameras first).
void apply_scene_params(const Scene& scene, core::SolverParams& params);

/// The deformation mode as scenes, flags and reports spell it: "arap", "laplacian", "sr-arap".
[[nodiscard]] const char* deform_mode_name(core::DeformMode mode);
[[nodiscard]] std::optional<core::DeformMode> parse_deform_mode(std::string_view name);

} // namespace morphotex::io
