#pragma once

// Starting a scene from files: what a drop or `morphotex view MESH PHOTO`
// means, and a fresh scene for a mesh and a photo. No GL: tested on its own.

#include "io/scene.h"

#include <optional>
#include <string>
#include <vector>

namespace morphotex::app {

enum class FileKind { Scene, Mesh, Photo, Unknown };

/// By extension, case-insensitively: .json; .off .obj .ply .stl; .png .jpg .jpeg .bmp .tga.
[[nodiscard]] FileKind file_kind(const std::string& path);

/// The extensions (lower case, with the dot) of a kind, for the file dialogs.
[[nodiscard]] const std::vector<std::string>& extensions_of(FileKind kind);

/// What a set of files (dropped together, or named on the command line) asks for.
struct OpenPlan {
  std::string scene;       ///< open this scene file; or else
  std::string mesh, photo; ///< start a new scene from these
  std::string error;       ///< why the files cannot be used (nothing else is set)
};

/// A scene file opens that scene. A mesh and a photo start a new scene; a
/// mesh or a photo alone starts one with the current scene's other file (so
/// that the current scene, its features and its files are never changed).
[[nodiscard]] OpenPlan plan_open(const std::vector<std::string>& paths, const std::string& current_mesh,
                                 const std::string& current_photo);

/// Where a new scene for these files is saved: MESH-STEM.json beside the
/// mesh, or MESH-STEM-PHOTO-STEM[-K].json when that name (or its autosave)
/// is taken: never an existing file.
[[nodiscard]] std::string new_scene_path(const std::string& mesh, const std::string& photo);

/// The scene a new scene of these files was given before, when it was never
/// saved but its edits wait in its autosave (the viewer was closed or
/// killed): `view MESH PHOTO` again opens that scene with its edits.
[[nodiscard]] std::optional<std::string> unsaved_scene_path(const std::string& mesh, const std::string& photo);

/// The iteration limit a new scene starts with (saved with it).
inline constexpr int kNewSceneIterations = 100;

/// A scene with the mesh and the photo and no features, at new_scene_path;
/// entries relative to its folder. Nothing is written.
/// \throw IoError, InputError as io::load_mesh and io::load_image do
[[nodiscard]] io::Scene new_scene(const std::string& mesh, const std::string& photo);

} // namespace morphotex::app
