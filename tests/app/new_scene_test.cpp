// Starting scenes from files: a drop or `view MESH PHOTO` never changes the
// open scene, and a new scene never takes an existing file's name.
#include "app/demo_scenes.h"
#include "app/new_scene.h"
#include "core/synthetic_scene.h"
#include "io/image.h"
#include "io/mesh_io.h"
#include "io/scene.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using namespace morphotex;
using namespace morphotex::app;

TEST(NewScene, FilesAreKnownByExtensionInAnyCase) {
  EXPECT_EQ(file_kind("a/cow.OFF"), FileKind::Mesh);
  EXPECT_EQ(file_kind("cow.Ply"), FileKind::Mesh);
  EXPECT_EQ(file_kind("photo.JPEG"), FileKind::Photo);
  EXPECT_EQ(file_kind("s.json"), FileKind::Scene);
  EXPECT_EQ(file_kind("notes.txt"), FileKind::Unknown);
  EXPECT_EQ(file_kind("no-extension"), FileKind::Unknown);
  // The dialogs' lists name exactly what file_kind knows (meshes: what the reader reads).
  for (const FileKind kind : {FileKind::Scene, FileKind::Mesh, FileKind::Photo})
    for (const auto& ext : extensions_of(kind)) EXPECT_EQ(file_kind("x" + ext), kind) << ext;
  for (const auto& ext : extensions_of(FileKind::Mesh)) EXPECT_TRUE(io::is_mesh_path("x" + ext)) << ext;
}

TEST(NewScene, ADropOrACommandLineIsPlanned) {
  const std::string mesh = "/s/elephant.off", photo = "/s/elephant.png";
  OpenPlan p = plan_open({"/d/cow.off", "/d/cow.png"}, mesh, photo);
  EXPECT_EQ(p.mesh, "/d/cow.off");
  EXPECT_EQ(p.photo, "/d/cow.png");
  EXPECT_TRUE(p.scene.empty() && p.error.empty());
  p = plan_open({"/d/cow.png", "/d/cow.off"}, mesh, photo); // either order
  EXPECT_EQ(p.mesh, "/d/cow.off");
  EXPECT_EQ(p.photo, "/d/cow.png");
  // One file: a new scene with the current scene's other file.
  p = plan_open({"/d/cow.off"}, mesh, photo);
  EXPECT_EQ(p.mesh, "/d/cow.off");
  EXPECT_EQ(p.photo, photo);
  p = plan_open({"/d/tiger.jpg"}, mesh, photo);
  EXPECT_EQ(p.mesh, mesh);
  EXPECT_EQ(p.photo, "/d/tiger.jpg");
  p = plan_open({"/d/other.json"}, mesh, photo);
  EXPECT_EQ(p.scene, "/d/other.json");
  EXPECT_TRUE(p.mesh.empty());
  // Refused, with the reason.
  EXPECT_NE(plan_open({"/d/cow.off"}, "", "").error.find("needs a photo"), std::string::npos);
  EXPECT_NE(plan_open({"/d/a.off", "/d/b.off"}, mesh, photo).error.find("one mesh and one photo"), std::string::npos);
  EXPECT_NE(plan_open({"/d/notes.txt"}, mesh, photo).error.find("notes.txt: not a scene"), std::string::npos);
  EXPECT_NE(plan_open({"/d/a.json", "/d/cow.png"}, mesh, photo).error.find("one scene at a time"), std::string::npos);
  EXPECT_FALSE(plan_open({}, mesh, photo).error.empty());
}

TEST(NewScene, ANewSceneNeverTakesAnExistingName) {
  const fs::path dir = fs::temp_directory_path() / "morphotex_new_scene";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string mesh = (dir / "cow.off").string(), photo = (dir / "spots.png").string();
  EXPECT_EQ(new_scene_path(mesh, photo), (dir / "cow.json").string());
  std::ofstream(dir / "cow.json") << "{}";
  EXPECT_EQ(new_scene_path(mesh, photo), (dir / "cow-spots.json").string());
  std::ofstream(dir / "cow-spots.autosave.json") << "{}"; // an autosave holds a name too
  EXPECT_EQ(new_scene_path(mesh, photo), (dir / "cow-spots-2.json").string());
  std::ofstream(dir / "cow-spots-2.json") << "{}";
  EXPECT_EQ(new_scene_path(mesh, photo), (dir / "cow-spots-3.json").string());
  fs::remove_all(dir);
}

TEST(NewScene, ANewSceneHasTheFilesAndNoFeatures) {
  const fs::path dir = fs::temp_directory_path() / "morphotex_new_scene_files";
  fs::remove_all(dir);
  fs::create_directories(dir / "photos");
  const core::SyntheticScene synthetic = core::make_bent_tube_scene();
  io::save_mesh((dir / "tube.obj").string(), synthetic.problem.mesh);
  io::Image photo;
  photo.width = 64;
  photo.height = 48;
  photo.rgba.assign(64 * 48 * 4, 200);
  io::save_png((dir / "photos" / "tube.png").string(), photo);
  const io::Scene scene = new_scene((dir / "tube.obj").string(), (dir / "photos" / "tube.png").string());
  EXPECT_EQ(scene.path, (dir / "tube.json").string());
  EXPECT_EQ(scene.mesh_entry, "tube.obj");
  EXPECT_EQ(scene.image_entry, "photos/tube.png");
  EXPECT_EQ(scene.mesh.vertex_count(), synthetic.problem.mesh.vertex_count());
  EXPECT_EQ(scene.image.width, 64);
  EXPECT_TRUE(scene.features.empty());
  EXPECT_EQ(scene.params.value("iterations"), kNewSceneIterations);
  EXPECT_FALSE(fs::exists(scene.path)) << "nothing is written until the user saves";
  EXPECT_THROW((void)new_scene((dir / "missing.off").string(), (dir / "photos" / "tube.png").string()), std::exception);
  fs::remove_all(dir);
}

// An unsaved new scene whose viewer was closed could not be found again:
// `view MESH PHOTO` made a fresh scene beside its autosave.
TEST(NewScene, AnUnsavedNewSceneOfTheSameFilesIsOpenedAgain) {
  const fs::path dir = fs::temp_directory_path() / "morphotex_new_scene_unsaved";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const core::SyntheticScene synthetic = core::make_bent_tube_scene();
  io::save_mesh((dir / "tube.obj").string(), synthetic.problem.mesh);
  io::Image photo;
  photo.width = 64;
  photo.height = 48;
  photo.rgba.assign(64 * 48 * 4, 200);
  io::save_png((dir / "tube.png").string(), photo);
  io::save_png((dir / "other.png").string(), photo);
  const std::string mesh = (dir / "tube.obj").string(), image = (dir / "tube.png").string();
  EXPECT_FALSE(unsaved_scene_path(mesh, image));
  // The first session: a new scene, closed unsaved, its edits in its autosave.
  io::Scene first = new_scene(mesh, image);
  ASSERT_EQ(first.path, (dir / "tube.json").string());
  io::FeatureSpec pair;
  pair.vertex = 3;
  pair.pixel = {10, 20};
  first.features = {pair};
  std::ofstream(dir / "tube.autosave.json") << io::scene_to_json(first).dump(2);
  // The same files again: the same scene; another photo: a new one.
  EXPECT_EQ(unsaved_scene_path(mesh, image), (dir / "tube.json").string());
  EXPECT_EQ(new_scene(mesh, image).path, (dir / "tube.json").string());
  EXPECT_FALSE(unsaved_scene_path(mesh, (dir / "other.png").string()));
  EXPECT_EQ(new_scene(mesh, (dir / "other.png").string()).path, (dir / "tube-other.json").string());
  // Once saved, it is a scene of its own, opened as one: a new scene takes the next name.
  std::ofstream(dir / "tube.json") << "{}";
  EXPECT_FALSE(unsaved_scene_path(mesh, image));
  EXPECT_EQ(new_scene(mesh, image).path, (dir / "tube-tube.json").string());
  fs::remove_all(dir);
}

// Without the elephant's assets the viewer opened any
// $TMPDIR/morphotex-default-scene/scene.json, whoever wrote it.
TEST(DefaultScene, IsGeneratedIntoAPrivateFolderNeverOneAnyoneCouldPlant) {
  const fs::path root = fs::temp_directory_path() / "morphotex_default_scene_test";
  fs::remove_all(root);
  const fs::path planted = fs::temp_directory_path() / "morphotex-default-scene";
  fs::create_directories(planted);
  std::ofstream(planted / "scene.json") << "{\"planted\": true}";
  const char* old_state = std::getenv("XDG_STATE_HOME");
  const std::string saved = old_state ? old_state : "";
  ::setenv("XDG_STATE_HOME", (root / "state").c_str(), 1);
  const fs::path scene = generated_default_scene();
  EXPECT_NE(scene.parent_path(), planted);
  EXPECT_EQ(scene.parent_path().parent_path(), root / "state" / "morphotex");
  struct stat info {};
  ASSERT_EQ(::stat(scene.parent_path().c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0077, 0u) << "the folder is the user's alone";
  EXPECT_TRUE(fs::exists(scene.parent_path() / "mesh.off"));
  EXPECT_EQ(generated_default_scene(), scene.string()) << "the same folder the next time: its autosave waits there";
  // A state folder others may write is not used: a fresh private folder instead.
  fs::permissions(root / "state" / "morphotex", fs::perms::others_write, fs::perm_options::add);
  const fs::path elsewhere = generated_default_scene();
  EXPECT_NE(elsewhere.parent_path(), scene.parent_path());
  ASSERT_EQ(::stat(elsewhere.parent_path().parent_path().c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0077, 0u);
  if (old_state) ::setenv("XDG_STATE_HOME", saved.c_str(), 1);
  else ::unsetenv("XDG_STATE_HOME");
  fs::remove_all(elsewhere.parent_path().parent_path());
  fs::remove_all(root);
  fs::remove_all(planted);
}
