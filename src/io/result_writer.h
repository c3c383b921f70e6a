#pragma once

#include "core/fill.h"
#include "core/solver.h"
#include "io/image.h"
#include "io/scene.h"
#include "io/texture_atlas.h"

#include <nlohmann/json.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

namespace morphotex::io {

/// report.json's "format": tells an earlier result from any other report.json.
inline constexpr const char* kReportFormat = "morphotex report 1";

/// One step's statistics: what the report lists per iteration (the shape and
/// cameras of a step are not kept; only the last step's are written).
using StepRecord = core::StepStats;

/// One photo's part of a solve record: its features, their names, its subject.
struct PhotoRecord {
  std::vector<core::Feature> features;
  std::vector<std::string> feature_names;
  std::vector<std::uint8_t> subject; ///< alpha >= 128, 0 / 1, row-major; empty without alpha
  int photo_width = 0, photo_height = 0;
  std::optional<int> mirror_of; ///< the photo this one is the mirror image of
};

/// What a solve produced, for the report (photo 0's part inline, as with one photo).
struct SolveRecord {
  std::string scene_path;
  core::SolverParams params;
  int vertex_count = 0, feature_count = 0;
  bool converged = false;
  std::vector<StepRecord> steps;
  std::vector<std::string> warnings;
  /// The features and their optional names, for the reprojection errors
  std::vector<core::Feature> features;
  std::vector<std::string> feature_names;
  Eigen::MatrixXi faces; ///< for the folds in the texture
  /// The photo subject's silhouette (alpha >= 128, 0 / 1, row-major), empty when the photo has no alpha.
  std::vector<std::uint8_t> subject;
  int photo_width = 0, photo_height = 0;
  std::vector<PhotoRecord> more_photos; ///< photos 1, 2, ...
  std::optional<SceneSymmetry> symmetry; ///< with a mirrored photo (its map not kept)
};

/// A record of what the scene brings: its path, the counts, the features (as
/// surface points) with their names, the faces; steps and outcome to be added.
[[nodiscard]] SolveRecord start_record(const Scene& scene, const core::SolverParams& params);

/// report.json's content. With several photos it gains "photos" (each photo's
/// errors, IoU, camera, faces and share of the area it textures) and
/// "textured_area"; the top-level fields stay photo 0's.
/// With `fill`, "filled_area" is the share of the surface it fills; "untextured_area" is what is left grey.
[[nodiscard]] nlohmann::json make_report(const SolveRecord& record, const core::Snapshot& last,
                                         const core::SurfaceFill* fill = nullptr);

/// Writes result.obj (vertices in input order at their deformed positions, one
/// vt per vertex, faces under "photo" or "untextured"), result.mtl, a copy of
/// the photo, report.json and preview.png into `dir`, atomically: either the
/// whole folder appears or nothing changes.
/// \throw IoError naming the folder
/// With `glb`, also result.glb (write_glb: the same result as one binary glTF with the photo embedded).
void write_result(const std::string& dir, const Eigen::MatrixXi& F, const core::Snapshot& last,
                  const std::string& photo_path, const Image& photo, const nlohmann::json& report,
                  const Image* preview, bool glb = false);

/// A photo of the result: its file (never replaced) and its image as textured with.
struct ResultPhoto {
  std::string path;
  const Image* image = nullptr;
};

/// The same for a result of several photos (photos[k] is photo k, as
/// levelled): everything the model wears baked into one picture, atlas.png
/// (bake_atlas), result.obj with the atlas's vt and each face under its
/// source's material (`usemtl photo0`, `photo1`, ..., `fill`, `untextured`),
/// result.mtl with every textured material on the atlas; the photos are
/// copied too, as photo0.*, photo1.*, ... With one photo and no fill,
/// exactly the single-photo result.
/// \param fill where given, the faces it fills are baked (io::bake_fill_texture)
///        into the atlas under material "fill"
void write_result(const std::string& dir, const Eigen::MatrixXi& F, const core::Snapshot& last,
                  const std::vector<ResultPhoto>& photos, const nlohmann::json& report, const Image* preview,
                  bool glb = false, const core::SurfaceFill* fill = nullptr);

/// Refuses, before any work, an output folder that would lose something when
/// replaced or cannot be written: one that contains any of the inputs, a file,
/// a folder that is not an earlier output (io::check_output_folder).
/// \throw InputError or EnvironmentError naming the folder
void check_result_folder(const std::string& dir, const std::vector<std::string>& inputs);

/// Refuses, before any work, an output file (a screenshot, a glTF, a saved
/// scene) that is one of the inputs, or whose folder does not exist.
/// 	hrow InputError "PATH: is the input INPUT; choose another name" or "PATH: no folder F"
void check_output_file(const std::string& path, const std::vector<std::string>& inputs);

/// Writes the OBJ text of a result: v, vt (u = x / W, v = 1 - y / H) and vn
/// (area-weighted vertex normals) one per vertex in input order, faces
/// `f a/a/a b/b/b c/c/c` under "photo" or "untextured".
void write_obj(std::ostream& out, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const Eigen::MatrixXd& uv,
               const std::vector<std::uint8_t>& textured, int width, int height, const std::string& mtllib);

/// The OBJ text of a result on its atlas (bake_atlas): v and vn per vertex,
/// the atlas's vt, each face under its source's material (`photo0`, `photo1`,
/// ... or `photo` for one photo, `fill`, `untextured`), `f a//a ...` where none colours it.
void write_obj(std::ostream& out, const Eigen::MatrixXd& V, const Eigen::MatrixXi& F, const TextureAtlas& atlas,
               int photo_count, const std::string& mtllib);

} // namespace morphotex::io
