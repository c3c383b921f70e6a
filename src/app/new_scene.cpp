#include "app/new_scene.h"

#include "io/image.h"
#include "io/mesh_io.h"
#include "io/read_file.h"
#include "io/scene.h"

#include <filesystem>

namespace fs = std::filesystem;

namespace morphotex::app {

const std::vector<std::string>& extensions_of(FileKind kind) {
  static const std::vector<std::string> scenes{".json"}, meshes{".off", ".obj", ".ply", ".stl"},
      photos{".png", ".jpg", ".jpeg", ".bmp", ".tga"}, none;
  switch (kind) {
  case FileKind::Scene: return scenes;
  case FileKind::Mesh: return meshes;
  case FileKind::Photo: return photos;
  case FileKind::Unknown: return none;
  }
  return none;
}

FileKind file_kind(const std::string& path) {
  if (io::is_mesh_path(path)) return FileKind::Mesh;
  const std::string ext = io::lower_extension(path);
  for (const FileKind kind : {FileKind::Scene, FileKind::Photo})
    for (const auto& e : extensions_of(kind))
      if (ext == e) return kind;
  return FileKind::Unknown;
}

OpenPlan plan_open(const std::vector<std::string>& paths, const std::string& current_mesh,
                   const std::string& current_photo) {
  OpenPlan plan;
  std::vector<std::string> scenes, meshes, photos;
  for (const auto& p : paths) {
    switch (file_kind(p)) {
    case FileKind::Scene: scenes.push_back(p); break;
    case FileKind::Mesh: meshes.push_back(p); break;
    case FileKind::Photo: photos.push_back(p); break;
    case FileKind::Unknown:
      plan.error = p + ": not a scene (.json), a mesh (.off .obj .ply .stl) or a photo (.png .jpg .bmp .tga)";
      return plan;
    }
  }
  if (paths.empty()) {
    plan.error = "no files";
  } else if (!scenes.empty()) {
    if (paths.size() > 1) plan.error = "open one scene at a time (" + scenes.front() + " came with other files)";
    else plan.scene = scenes.front();
  } else if (meshes.size() > 1 || photos.size() > 1) {
    plan.error = "a new scene takes one mesh and one photo (" + std::to_string(meshes.size()) + " meshes and " +
                 std::to_string(photos.size()) + " photos given)";
  } else {
    plan.mesh = meshes.empty() ? current_mesh : meshes.front();
    plan.photo = photos.empty() ? current_photo : photos.front();
    if (plan.mesh.empty() || plan.photo.empty()) {
      plan.error = plan.mesh.empty() ? "a new scene needs a mesh too" : "a new scene needs a photo too";
      plan.mesh.clear();
      plan.photo.clear();
    }
  }
  return plan;
}

namespace {

/// The k-th name a new scene of `mesh` and `photo` may take (stems, no
/// extension): MESH, MESH-PHOTO, MESH-PHOTO-2, ...
std::string candidate_name(const std::string& mesh, const std::string& photo, int k) {
  const std::string stem = fs::path(mesh).stem().string();
  if (k == 0) return stem;
  const std::string both = stem + "-" + fs::path(photo).stem().string();
  return k == 1 ? both : both + "-" + std::to_string(k);
}

} // namespace

std::string new_scene_path(const std::string& mesh, const std::string& photo) {
  const fs::path folder = fs::absolute(mesh).parent_path();
  for (int k = 0;; ++k) {
    const std::string name = candidate_name(mesh, photo, k);
    if (!fs::exists(folder / (name + ".json")) && !fs::exists(folder / (name + ".autosave.json")))
      return (folder / (name + ".json")).string();
  }
}

std::optional<std::string> unsaved_scene_path(const std::string& mesh, const std::string& photo) {
  const fs::path folder = fs::absolute(mesh).parent_path();
  std::error_code ec;
  // The names new scenes took, up to the first free one: an autosave among
  // them without its scene file, of these very files, is an unsaved new scene.
  for (int k = 0;; ++k) {
    const std::string name = candidate_name(mesh, photo, k);
    const fs::path scene = folder / (name + ".json"), autosave = folder / (name + ".autosave.json");
    const bool saved = fs::exists(scene, ec), unsaved = fs::exists(autosave, ec);
    if (!saved && !unsaved) return std::nullopt;
    if (saved || !unsaved) continue;
    try {
      const io::Scene edits =
          io::parse_scene(scene.string(), io::read_file(autosave.string(), "autosave", io::kMaxJsonBytes));
      std::error_code same;
      if (fs::equivalent(edits.mesh_path, mesh, same) && fs::equivalent(edits.image_path, photo, same))
        return scene.string();
    } catch (const std::exception&) {
      // Not an autosave of these files: not this scene.
    }
  }
}

io::Scene new_scene(const std::string& mesh, const std::string& photo) {
  io::Scene scene;
  scene.mesh = io::load_mesh(mesh);
  io::set_photo(scene, io::load_image(photo, false));
  // An unsaved new scene of the same files, closed with its edits in its autosave, is that scene again.
  scene.path = unsaved_scene_path(mesh, photo).value_or(new_scene_path(mesh, photo));
  const fs::path folder = fs::path(scene.path).parent_path();
  scene.mesh_path = fs::absolute(mesh).string();
  scene.image_path = fs::absolute(photo).string();
  scene.mesh_entry = fs::relative(scene.mesh_path, folder).string();
  scene.image_entry = fs::relative(scene.image_path, folder).string();
  // The command line's default of 20 stops most real scenes short (the demos converge in 21 to 61).
  scene.params.values["iterations"] = kNewSceneIterations;
  return scene;
}

} // namespace morphotex::app
