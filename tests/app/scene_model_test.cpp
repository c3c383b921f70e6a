// The viewer's model without a window: snapshot adoption by generation and
// mesh, Reset, a switch of scene, edits while a step runs, undo across a
// switch, outlines and the autosave.
#include "app/new_scene.h"
#include "app/scene_model.h"
#include "app/wait_for.h"
#include "core/synthetic_scene.h"
#include "io/mesh_io.h"
#include "io/read_file.h"

#include <gtest/gtest.h>

#include <sys/stat.h>

#include <algorithm>
#include <fstream>
#include <chrono>
#include <filesystem>
#include <thread>

namespace fs = std::filesystem;
using namespace morphotex;
using namespace std::chrono_literals;
using morphotex::testing::wait_for;

namespace {

/// The model, its protected state readable, the window's hooks counted.
class TestModel : public app::SceneModel {
public:
  int scenes_adopted = 0, photos_changed = 0, shape_resets = 0;
  [[nodiscard]] std::uint64_t requested() const { return requested_generation_; }
  void flush_autosave() { autosave_writer_.flush(); }

protected:
  void on_scene_adopted() override { ++scenes_adopted; }
  void on_photo_changed() override { ++photos_changed; }
  void on_shape_reset() override { ++shape_resets; }
};

io::Scene scene_of(int segments, const fs::path& path) {
  core::SyntheticSceneOptions o;
  o.segments = segments;
  o.rings = 16;
  o.width = 320;
  o.height = 240;
  const core::SyntheticScene synthetic = core::make_bent_tube_scene(o);
  io::Scene scene;
  scene.path = path.string();
  scene.mesh_entry = "mesh.off";
  scene.image_entry = "photo.png";
  scene.mesh = synthetic.problem.mesh;
  io::set_photo(scene, io::Image{o.width, o.height, synthetic.rgba, true});
  for (const auto& f : synthetic.problem.features) {
    io::FeatureSpec spec;
    spec.vertex = f.point.vertices(0);
    spec.pixel = f.pixel;
    scene.features.push_back(spec);
  }
  return scene;
}

/// dir/a.json: the generated scene with a second photo (side.png, the same
/// picture) whose pairs are the first `side_pairs` of photo 0's (all: -1).
void write_two_photo_scene(const fs::path& dir, int side_pairs = -1) {
  io::Scene made = scene_of(24, dir / "a.json");
  io::save_mesh((dir / "mesh.off").string(), made.mesh);
  io::save_png((dir / "photo.png").string(), made.photo);
  io::save_png((dir / "side.png").string(), made.photo);
  made.more_photos.emplace_back();
  made.more_photos[0].image_entry = "side.png";
  made.more_photos[0].features.assign(made.features.begin(),
                                      side_pairs < 0 ? made.features.end() : made.features.begin() + side_pairs);
  io::save_scene((dir / "a.json").string(), made);
}

fs::path fresh(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("morphotex_model_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

} // namespace

TEST(SceneModel, AdoptsOnlySnapshotsOfTheRequestedSolveAndTheShownMesh) {
  const fs::path dir = fresh("adopt");
  TestModel model;
  model.adopt_scene(scene_of(24, dir / "a.json"));
  EXPECT_EQ(model.scenes_adopted, 1);
  model.restart(true);
  ASSERT_TRUE(wait_for([&] { return model.take_snapshot(); }));
  EXPECT_EQ(model.snapshot()->V.rows(), model.scene().mesh.V.rows());
  // A switch to a mesh of another size while the first one solves: nothing of it is shown after.
  model.adopt_scene(scene_of(32, dir / "b.json"));
  EXPECT_EQ(model.snapshot(), nullptr) << "the earlier scene's shape stays on screen";
  model.restart(true);
  const std::uint64_t asked = model.requested();
  ASSERT_TRUE(wait_for([&] { return model.take_snapshot(); }));
  EXPECT_EQ(model.snapshot()->V.rows(), model.scene().mesh.V.rows());
  EXPECT_GE(model.snapshot()->generation, asked);
  model.flush_autosave(); // before its folder goes: the writer may still be on it
  fs::remove_all(dir);
}

TEST(SceneModel, ResetShowsNoShapeOfTheEarlierSolve) {
  const fs::path dir = fresh("reset");
  TestModel model;
  model.adopt_scene(scene_of(24, dir / "a.json"));
  model.restart(true);
  ASSERT_TRUE(wait_for([&] { return model.take_snapshot(); }));
  model.reset_solve();
  EXPECT_EQ(model.snapshot(), nullptr);
  EXPECT_EQ(model.shape_resets, 1) << "the window is told to show the original shape";
  // Paused at the original shape: for a while, nothing is offered (a step in flight is stale).
  const auto until = std::chrono::steady_clock::now() + 300ms;
  while (std::chrono::steady_clock::now() < until) EXPECT_FALSE(model.take_snapshot());
  EXPECT_FALSE(model.worker().status().running);
  model.flush_autosave(); // before its folder goes: the writer may still be on it
  fs::remove_all(dir);
}

TEST(SceneModel, AnEditWhileAStepRunsIsWhatTheNextShownSnapshotSolves) {
  const fs::path dir = fresh("edit");
  TestModel model;
  model.adopt_scene(scene_of(32, dir / "a.json"));
  model.mutable_params().tolerance = 0; // runs until told otherwise
  model.restart(true);
  ASSERT_TRUE(wait_for([&] { return model.worker().status().busy; }));
  auto moved = model.editor().features().front();
  moved.pixel += Eigen::Vector2d(3, -2);
  model.editor().move_pixel(0, moved.pixel);
  model.restart(false);
  const std::uint64_t asked = model.requested();
  ASSERT_TRUE(wait_for([&] { return model.take_snapshot(); }));
  EXPECT_GE(model.snapshot()->generation, asked) << "a step of the features before the edit was shown";
  EXPECT_EQ(model.scene().features.front().pixel, moved.pixel);
  model.worker().pause();
  model.flush_autosave(); // before its folder goes: the writer may still be on it
  fs::remove_all(dir);
}

TEST(SceneModel, UndoNeverCrossesASwitchOfScene) {
  const fs::path dir = fresh("undo");
  TestModel model;
  model.adopt_scene(scene_of(24, dir / "a.json"));
  model.editor().remove(0);
  model.restart(false);
  EXPECT_TRUE(model.editor().can_undo());
  io::Scene b = scene_of(32, dir / "b.json");
  const std::size_t b_features = b.features.size();
  model.adopt_scene(std::move(b));
  EXPECT_FALSE(model.undo_edit(false));
  EXPECT_EQ(model.message(), "nothing to undo");
  EXPECT_EQ(model.editor().features().size(), b_features);
  EXPECT_FALSE(model.editor().dirty());
  model.flush_autosave(); // before its folder goes: the writer may still be on it
  fs::remove_all(dir);
}

TEST(SceneModel, AnOutlineRecomposesThePhotoAndUndoTakesItBack) {
  const fs::path dir = fresh("outline");
  TestModel model;
  model.adopt_scene(scene_of(24, dir / "a.json"));
  const std::vector<std::uint8_t> alpha = model.scene().image.alpha();
  model.editor().add_mask_polygon({{10, 10}, {50, 10}, {50, 50}, {10, 50}});
  ASSERT_TRUE(model.sync_mask());
  EXPECT_EQ(model.photos_changed, 1);
  const std::vector<std::uint8_t> square = model.scene().image.alpha();
  EXPECT_EQ(std::count(square.begin(), square.end(), 255), 40 * 40) << "the drawn outline replaces the photo's alpha";
  EXPECT_FALSE(model.sync_mask()) << "nothing changed since";
  ASSERT_TRUE(model.undo_edit(false));
  EXPECT_EQ(model.photos_changed, 2);
  EXPECT_EQ(model.scene().image.alpha(), alpha);
  model.flush_autosave(); // before its folder goes: the writer may still be on it
  fs::remove_all(dir);
}

TEST(SceneModel, UnsavedEditsComeBackFromTheAutosave) {
  const fs::path dir = fresh("autosave");
  {
    TestModel model;
    model.adopt_scene(scene_of(24, dir / "a.json"));
    ASSERT_TRUE(model.write_scene());
    model.editor().remove(0);
    model.editor().add_mask_polygon({{10, 10}, {50, 10}, {50, 50}});
    model.restart(false); // writes the autosave
    model.flush_autosave();
    EXPECT_TRUE(fs::exists(model.autosave_path()));
  }
  TestModel reopened;
  io::Scene scene = scene_of(24, dir / "a.json");
  const std::size_t saved = scene.features.size();
  reopened.adopt_scene(std::move(scene));
  ASSERT_TRUE(reopened.restore_autosave());
  EXPECT_EQ(reopened.editor().features().size(), saved - 1);
  EXPECT_EQ(reopened.scene().mask.polygons.size(), 1u);
  EXPECT_TRUE(reopened.editor().dirty());
  ASSERT_TRUE(reopened.undo_edit(false)) << "the restore is one undoable step";
  EXPECT_EQ(reopened.editor().features().size(), saved);
  ASSERT_TRUE(reopened.write_scene());
  reopened.flush_autosave();
  EXPECT_FALSE(fs::exists(reopened.autosave_path())) << "a save removes the autosave";
  reopened.flush_autosave(); // before its folder goes: the writer may still be on it
  fs::remove_all(dir);
}

// The photo panel's outline tool and its suggested pairs are commands of the
// model: an outline of fewer than 3 points is refused and changes nothing;
// suggestions along a subject wider than the model are on its outline,
// taken one by one or all as one undoable edit, and go with an undo.
TEST(SceneModel, SuggestedPairsAlongADrawnSubjectAreTakenAsOneUndoableEdit) {
  const fs::path dir = fresh("suggest");
  TestModel model;
  model.adopt_scene(scene_of(24, dir / "a.json"));
  const std::size_t features = model.editor().features().size();
  EXPECT_FALSE(model.add_subject_outline({{10, 10}, {50, 10}}));
  EXPECT_TRUE(model.editor().mask().empty());
  EXPECT_EQ(model.photos_changed, 0);

  model.restart(true);
  ASSERT_TRUE(wait_for([&] { return model.take_snapshot(); }));
  // The subject: the model's box on the photo grown by 12 px, so that its contour misses it.
  const core::AffineCamera& camera = model.snapshot()->global_camera;
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (Eigen::Index i = 0; i < model.snapshot()->V.rows(); ++i) {
    const Eigen::Vector2d p = camera.project(model.snapshot()->V.row(i).transpose());
    lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  }
  lo.array() -= 12, hi.array() += 12;
  ASSERT_TRUE(model.add_subject_outline({lo, {hi.x(), lo.y()}, hi, {lo.x(), hi.y()}}));
  EXPECT_EQ(model.photos_changed, 1);
  ASSERT_TRUE(wait_for([&] { return model.take_snapshot(); }));

  model.suggest_features();
  const auto suggested = model.suggestions();
  ASSERT_GE(suggested.size(), 2u) << model.message();
  for (const auto& s : suggested) {
    const bool on_side = std::abs(s.pixel.x() - lo.x()) < 1.5 || std::abs(s.pixel.x() - hi.x()) < 1.5 ||
                         std::abs(s.pixel.y() - lo.y()) < 1.5 || std::abs(s.pixel.y() - hi.y()) < 1.5;
    EXPECT_TRUE(on_side) << "not on the subject's outline: " << s.pixel.transpose();
    EXPECT_GT(s.gap, 2.0);
  }
  model.take_suggestions(0);
  ASSERT_EQ(model.editor().features().size(), features + 1);
  EXPECT_EQ(model.editor().features().back().vertex, suggested[0].vertex);
  EXPECT_EQ(model.editor().features().back().pixel, suggested[0].pixel);
  EXPECT_EQ(model.suggestions().size(), suggested.size() - 1);
  model.drop_suggestions(0);
  EXPECT_EQ(model.suggestions().size(), suggested.size() - 2);
  model.take_suggestions(-1);
  EXPECT_TRUE(model.suggestions().empty());
  EXPECT_EQ(model.editor().features().size(), features + suggested.size() - 1);
  ASSERT_TRUE(model.undo_edit(false));
  EXPECT_EQ(model.editor().features().size(), features + 1) << "all taken at once, undone at once";
  ASSERT_TRUE(model.undo_edit(false));
  EXPECT_EQ(model.editor().features().size(), features);
  ASSERT_TRUE(model.undo_edit(false));
  EXPECT_TRUE(model.editor().mask().empty()) << "then the outline";
  model.flush_autosave();
  fs::remove_all(dir);
}

// A name is an edit like any other: undoable, autosaved at once, and no new
// solve (the solver reads no names).
TEST(SceneModel, ARenamedFeatureIsAutosavedWithoutANewSolve) {
  const fs::path dir = fresh("rename");
  TestModel model;
  model.adopt_scene(scene_of(24, dir / "a.json"));
  ASSERT_TRUE(model.write_scene());
  const std::uint64_t asked = model.requested();
  model.rename_feature(1, "left ear");
  model.rename_feature(99, "nothing"); // out of range: ignored
  EXPECT_EQ(model.editor().features()[1].name, "left ear");
  EXPECT_EQ(model.requested(), asked) << "a name starts no solve";
  model.flush_autosave();
  ASSERT_TRUE(fs::exists(model.autosave_path()));
  const io::Scene saved = io::parse_scene(model.autosave_path(), io::read_file(model.autosave_path(), "autosave"));
  ASSERT_GT(saved.features.size(), 1u);
  EXPECT_EQ(saved.features[1].name, "left ear");
  ASSERT_TRUE(model.undo_edit(false));
  EXPECT_EQ(model.editor().features()[1].name, "");
  model.flush_autosave();
  fs::remove_all(dir);
}

// Step and Pause leave the solver paused through later edits; Run lets them start it again.
TEST(SceneModel, AfterStepOrPauseAnEditWaitsForRun) {
  const fs::path dir = fresh("transport");
  TestModel model;
  model.adopt_scene(scene_of(24, dir / "a.json"));
  model.restart(true);
  model.step_once();
  ASSERT_TRUE(wait_for([&] { return model.take_snapshot(); }));
  ASSERT_TRUE(wait_for([&] { return !model.worker().status().busy; }));
  EXPECT_FALSE(model.auto_run());
  model.editor().remove(0);
  model.restart(false);
  std::this_thread::sleep_for(1000ms);
  EXPECT_FALSE(model.worker().status().running) << "an edit after Step must not start the solver";
  EXPECT_FALSE(model.take_snapshot()) << "a step of the edit was taken without Run or Step";
  model.run();
  EXPECT_TRUE(model.auto_run());
  ASSERT_TRUE(wait_for([&] { return model.take_snapshot() && model.snapshot()->iteration >= 2; }));
  model.pause();
  EXPECT_FALSE(model.auto_run());
  model.flush_autosave();
  fs::remove_all(dir);
}

// An autosave that is a FIFO hung the start; one nested 100,000 deep crashed it.
TEST(SceneModel, AnAutosaveThatIsAPipeOrTooDeepIsRefusedAtOnce) {
  const fs::path dir = fresh("hostile_autosave");
  TestModel model;
  model.adopt_scene(scene_of(24, dir / "a.json"));
  ASSERT_TRUE(model.write_scene());
  model.flush_autosave();
  std::this_thread::sleep_for(20ms); // the autosave is newer than the scene
  ASSERT_EQ(::mkfifo(model.autosave_path().c_str(), 0644), 0);
  EXPECT_FALSE(model.restore_autosave());
  EXPECT_NE(model.message().find("is not a regular file"), std::string::npos) << model.message();
  fs::remove(model.autosave_path());
  std::ofstream(model.autosave_path()) << std::string(100000, '[') << std::string(100000, ']');
  EXPECT_FALSE(model.restore_autosave());
  EXPECT_NE(model.message().find("nested deeper than 64 levels"), std::string::npos) << model.message();
  EXPECT_EQ(model.editor().features().size(), model.scene().features.size()) << "the scene's own features stay";
  fs::remove_all(dir);
}

// Step on a solve at its limit was remembered and replayed after the next edit.
TEST(SceneModel, StepOnAFinishedSolveIsNotReplayedAfterAnEdit) {
  const fs::path dir = fresh("replay");
  TestModel model;
  model.adopt_scene(scene_of(24, dir / "a.json"));
  model.mutable_params().iterations = 1;
  model.restart(true);
  model.step_once();
  ASSERT_TRUE(wait_for([&] { return model.take_snapshot(); }));
  ASSERT_TRUE(wait_for([&] { return !model.worker().status().busy; }));
  model.step_once(); // at the limit: nothing to do
  model.editor().remove(0);
  model.restart(false);
  std::this_thread::sleep_for(1000ms);
  EXPECT_FALSE(model.take_snapshot()) << "the Step pressed before the edit ran after it";
  model.flush_autosave();
  fs::remove_all(dir);
}

// Defaults once set 20 iterations where a new scene starts with 100; an undo
// of a move said "17 pairs (were 17)".
TEST(SceneModel, DefaultsKeepTheViewersLimitAndUndoSaysWhatChanged) {
  const fs::path dir = fresh("defaults");
  TestModel model;
  model.adopt_scene(scene_of(24, dir / "a.json"));
  model.mutable_params().iterations = 7;
  model.reset_params(false);
  EXPECT_EQ(model.params().iterations, app::kNewSceneIterations);
  const auto before = model.editor().features();
  model.editor().move_pixel(2, before[2].pixel + Eigen::Vector2d(5, 5));
  model.restart(false);
  ASSERT_TRUE(model.undo_edit(false));
  EXPECT_EQ(model.message(), "undone: pair 3 moved") << model.message();
  model.editor().rename(1, "left ear");
  ASSERT_TRUE(model.undo_edit(false));
  EXPECT_EQ(model.message(), "undone: pair 2 renamed") << model.message();
  model.flush_autosave();
  fs::remove_all(dir);
}

// Undo did not cover slider changes: a finished slider edit (or Defaults) is
// one undoable step among the pair edits, and says what it changes back.
TEST(SceneModel, UndoCoversSliderChangesAmongPairEdits) {
  const fs::path dir = fresh("undo_params");
  TestModel model;
  model.adopt_scene(scene_of(24, dir / "a.json"));
  const double alpha = model.params().alpha;
  const std::size_t pairs = model.editor().features().size();
  // A slider released at 0.8.
  core::SolverParams before = model.params();
  model.mutable_params().alpha = 0.8;
  model.apply_params(true);
  model.record_params_edit(before);
  // A pair removed after it.
  model.editor().remove(0);
  model.restart(false);
  ASSERT_TRUE(model.undo_edit(false));
  EXPECT_EQ(model.editor().features().size(), pairs);
  EXPECT_DOUBLE_EQ(model.params().alpha, 0.8) << "the pair's undo leaves the slider";
  ASSERT_TRUE(model.undo_edit(false));
  EXPECT_DOUBLE_EQ(model.params().alpha, alpha);
  EXPECT_NE(model.message().find("undone: alpha 0.8 -> 0.5"), std::string::npos) << model.message();
  EXPECT_EQ(model.message().find("pairs (were"), std::string::npos) << model.message();
  ASSERT_TRUE(model.undo_edit(true));
  EXPECT_DOUBLE_EQ(model.params().alpha, 0.8);
  // Defaults is one step too.
  model.mutable_params().beta = 3;
  model.reset_params(false);
  ASSERT_TRUE(model.undo_edit(false));
  EXPECT_DOUBLE_EQ(model.params().beta, 3);
  model.flush_autosave();
  fs::remove_all(dir);
}

// Save As into another folder rewrites every photo's entries to reach the
// same files from there, photo 0's included, and keeps every photo.
TEST(SceneModel, SaveAsElsewhereKeepsEveryPhotoReachable) {
  const fs::path dir = fresh("save_as_photos");
  io::Scene made = scene_of(24, dir / "a.json");
  io::save_mesh((dir / "mesh.off").string(), made.mesh);
  io::save_png((dir / "photo.png").string(), made.photo);
  io::save_png((dir / "side.png").string(), made.photo);
  fs::create_directories(dir / "elsewhere");
  {
    // One photo, as every scene had.
    io::save_scene((dir / "one.json").string(), made);
    TestModel model;
    model.adopt_scene(io::load_scene((dir / "one.json").string()));
    ASSERT_TRUE(model.write_scene_as((dir / "elsewhere" / "one.json").string()));
    model.flush_autosave();
    const io::Scene back = io::load_scene((dir / "elsewhere" / "one.json").string());
    EXPECT_TRUE(fs::equivalent(back.image_path, dir / "photo.png")) << back.image_path;
  }
  made.more_photos.emplace_back();
  made.more_photos[0].image_entry = "side.png";
  made.more_photos[0].features = made.features;
  io::save_scene((dir / "a.json").string(), made);
  TestModel model;
  model.adopt_scene(io::load_scene((dir / "a.json").string()));
  ASSERT_TRUE(model.write_scene_as((dir / "elsewhere" / "b.json").string()));
  model.flush_autosave();
  const io::Scene back = io::load_scene((dir / "elsewhere" / "b.json").string());
  ASSERT_EQ(back.photo_count(), 2);
  EXPECT_TRUE(fs::equivalent(back.image_path, dir / "photo.png")) << back.image_path;
  EXPECT_TRUE(fs::equivalent(back.more_photos[0].image_path, dir / "side.png")) << back.more_photos[0].image_path;
  EXPECT_TRUE(fs::equivalent(back.mesh_path, dir / "mesh.off"));
  EXPECT_EQ(back.more_photos[0].features.size(), made.features.size());
  fs::remove_all(dir);
}

// With several photos, the photo panel's tab in front takes the edits: a pair
// added there is that photo's, reaches the solve (its photo term), is saved
// with it, and an undo made while another photo is in front brings back the
// photo it changes.
TEST(SceneModel, EditsGoToThePhotoInFrontAndUndoBringsBackThePhotoItChanges) {
  const fs::path dir = fresh("photo_in_front");
  write_two_photo_scene(dir, 6);
  const io::Scene made = io::load_scene((dir / "a.json").string());

  TestModel model;
  model.adopt_scene(io::load_scene((dir / "a.json").string()));
  ASSERT_EQ(model.active_photo_index(), 0);
  model.restart(true);
  ASSERT_TRUE(wait_for([&] { return model.take_snapshot(); }));
  const std::size_t front_pairs = model.editor().features().size();

  const int changes = model.photos_changed;
  model.set_active_photo(1);
  EXPECT_EQ(model.active_photo_index(), 1);
  EXPECT_EQ(model.photos_changed, changes + 1) << "the window shows the other photo";
  EXPECT_EQ(model.editor().features().size(), 6u);
  // A new pair, on photo 1 only.
  io::FeatureSpec added = made.features[10];
  model.editor().add(added);
  model.restart(false);
  EXPECT_EQ(model.scene().photo_at(1).features.size(), 7u);
  EXPECT_EQ(model.scene().photo_at(0).features.size(), front_pairs) << "photo 0's pairs are as they were";
  // The solve takes it: photo 1's term has 7 features.
  ASSERT_TRUE(wait_for([&] {
    model.take_snapshot();
    return model.snapshot() && model.snapshot()->generation == model.requested();
  }));
  EXPECT_EQ(model.worker().status().error, "");

  // Saved with its photo.
  ASSERT_TRUE(model.write_scene());
  const io::Scene saved = io::load_scene((dir / "a.json").string());
  ASSERT_EQ(saved.photo_count(), 2);
  EXPECT_EQ(saved.photo_at(1).features.size(), 7u);
  EXPECT_EQ(saved.photo_at(0).features.size(), front_pairs);

  // Back to photo 0; an undo changes photo 1 and brings it to the front.
  model.set_active_photo(0);
  ASSERT_TRUE(model.undo_edit(false));
  EXPECT_EQ(model.active_photo_index(), 1);
  EXPECT_EQ(model.editor().features().size(), 6u);
  EXPECT_EQ(model.scene().photo_at(1).features.size(), 6u) << "the scene follows the undo";
  EXPECT_NE(model.message().find("photo 1"), std::string::npos) << model.message();
  ASSERT_TRUE(model.undo_edit(true));
  EXPECT_EQ(model.scene().photo_at(1).features.size(), 7u);
  // The worker solves photo 1's pairs as edited: three are too few, and it says so for photo 1.
  for (int j = 0; j < 4; ++j) model.editor().remove(0);
  model.restart(false);
  ASSERT_TRUE(wait_for([&] { return !model.worker().status().error.empty(); })) << "photo 1's edit reached the solver";
  EXPECT_NE(model.worker().status().error.find("photo 1, need at least 4 features"), std::string::npos)
      << model.worker().status().error;
  EXPECT_EQ(model.scene().photo_at(0).features.size(), front_pairs);
  model.flush_autosave();
  fs::remove_all(dir);
}

// A subject outline drawn on photo 1 reaches the solve that is already
// running: photo 1 then textures only what the outline holds (the living
// solver once took photo 0's subject alone, and photo 1 kept its old one).
TEST(SceneModel, ASubjectOutlineDrawnOnTheSecondPhotoReachesTheRunningSolve) {
  const fs::path dir = fresh("outline_photo_1");
  write_two_photo_scene(dir);
  TestModel model;
  model.adopt_scene(io::load_scene((dir / "a.json").string()));
  model.restart(true);
  const auto textured = [&](int k) {
    const auto& t = model.snapshot()->photo(k).textured;
    return std::count(t.begin(), t.end(), 1);
  };
  ASSERT_TRUE(wait_for([&] { return model.take_snapshot() && model.snapshot()->generation == model.requested(); }));
  const auto before = textured(1);
  ASSERT_GT(before, 100);
  // A small square in the photo's corner: next to nothing of the model is inside it.
  model.set_active_photo(1);
  ASSERT_TRUE(model.add_subject_outline({{1, 1}, {20, 1}, {20, 20}, {1, 20}}));
  ASSERT_TRUE(wait_for([&] {
    model.take_snapshot();
    return model.snapshot() && model.snapshot()->generation == model.requested();
  }));
  EXPECT_LT(textured(1), before / 4) << "photo 1 textures only its new subject";
  EXPECT_GT(textured(0), before / 2) << "photo 0 keeps its own";
  model.flush_autosave();
  fs::remove_all(dir);
}

// A mirrored photo's pairs are its source's, mirrored: an edit of the source
// reaches them (and the solve), an edit on the mirror's tab changes nothing,
// and the save keeps the mirror as the entry it is.
namespace {

/// A scene of 24 pairs and photo 0's mirror image, the mesh's mid plane in z
/// as its symmetry, saved as DIR/a.json with its mesh and photo.
io::Scene save_mirrored_scene(const fs::path& dir) {
  io::Scene made = scene_of(24, dir / "a.json");
  io::save_mesh((dir / "mesh.off").string(), made.mesh);
  io::save_png((dir / "photo.png").string(), made.photo);
  made.more_photos.emplace_back().mirror_of = 0;
  const Eigen::MatrixXd& V = made.mesh.V;
  made.symmetry_plane = core::SymmetryPlane{Eigen::Vector3d::UnitZ(), (V.col(2).maxCoeff() + V.col(2).minCoeff()) / 2};
  io::save_scene((dir / "a.json").string(), made);
  return made;
}

/// That mirrored scene's mirror plane shifted by 2 % of the tube's depth: still a mirror of it.
core::SymmetryPlane shifted_plane(const io::Scene& made) {
  const Eigen::MatrixXd& V = made.mesh.V;
  return {Eigen::Vector3d::UnitZ(), made.symmetry_plane->offset + 0.02 * (V.col(2).maxCoeff() - V.col(2).minCoeff())};
}

/// Waits for the snapshot of the newest restart.
bool solved_newest(TestModel& model) {
  return wait_for([&] {
    model.take_snapshot();
    return model.snapshot() && model.snapshot()->generation == model.requested();
  });
}

/// The same surface points, pair by pair.
void expect_same_points(const std::vector<io::FeatureSpec>& got, const std::vector<io::FeatureSpec>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t j = 0; j < got.size(); ++j) {
    EXPECT_EQ(got[j].face, want[j].face) << "pair " << j;
    EXPECT_EQ(got[j].bary, want[j].bary) << "pair " << j;
  }
}

} // namespace

TEST(SceneModel, AMirroredPhotosPairsFollowThePhotoItMirrors) {
  const fs::path dir = fresh("mirror");
  const io::Scene made = save_mirrored_scene(dir);

  TestModel model;
  model.adopt_scene(io::load_scene((dir / "a.json").string()));
  const std::size_t pairs = model.scene().features.size();
  ASSERT_EQ(model.scene().photo_at(1).features.size(), pairs);
  model.restart(true);
  ASSERT_TRUE(wait_for([&] { return model.take_snapshot(); }));

  // On the mirror's tab, an edit is no edit.
  model.set_active_photo(1);
  model.editor().add(made.features[0]);
  model.editor().remove(0);
  EXPECT_EQ(model.editor().features().size(), pairs);
  EXPECT_FALSE(model.editor().can_undo());

  // An edit of photo 0 reaches its mirror, mirrored, and the solve takes both.
  model.set_active_photo(0);
  model.editor().move_pixel(0, Eigen::Vector2d(100.25, 50.5));
  model.editor().remove(1);
  model.restart(false);
  const io::ScenePhoto& mirror = model.scene().photo_at(1);
  ASSERT_EQ(mirror.features.size(), pairs - 1);
  EXPECT_DOUBLE_EQ(mirror.features[0].pixel.x(), 320 - 100.25);
  EXPECT_DOUBLE_EQ(mirror.features[0].pixel.y(), 50.5);
  EXPECT_EQ(model.editor().features(1).size(), pairs - 1) << "the mirror's tab shows them";
  ASSERT_TRUE(wait_for([&] {
    model.take_snapshot();
    return model.snapshot() && model.snapshot()->generation == model.requested();
  }));
  EXPECT_EQ(model.worker().status().error, "");

  ASSERT_TRUE(model.write_scene());
  const nlohmann::json saved = nlohmann::json::parse(std::ifstream(dir / "a.json"));
  ASSERT_EQ(saved["photos"].size(), 2u);
  EXPECT_EQ(saved["photos"][1], nlohmann::json({{"mirror_of", 0}}));
  EXPECT_EQ(saved["photos"][0]["features"].size(), pairs - 1);
  ASSERT_TRUE(saved.contains("symmetry"));

  // Save As elsewhere keeps the mirror an entry (not a copy of photo 0's
  // picture with mirrored pairs) and the plane.
  fs::create_directories(dir / "elsewhere");
  ASSERT_TRUE(model.write_scene_as((dir / "elsewhere" / "b.json").string()));
  const nlohmann::json moved = nlohmann::json::parse(std::ifstream(dir / "elsewhere" / "b.json"));
  EXPECT_EQ(moved["photos"][1], nlohmann::json({{"mirror_of", 0}}));
  EXPECT_TRUE(moved.contains("symmetry"));
  EXPECT_EQ(io::load_scene((dir / "elsewhere" / "b.json").string()).photo_at(1).features.size(), pairs - 1);

  // An unsaved edit of photo 0 comes back from the autosave, its mirror with it.
  model.set_active_photo(0);
  model.editor().remove(0);
  model.restart(false);
  model.flush_autosave();
  TestModel again;
  again.adopt_scene(io::load_scene((dir / "elsewhere" / "b.json").string()));
  ASSERT_TRUE(again.restore_autosave()) << again.message();
  EXPECT_EQ(again.editor().features(0).size(), pairs - 2);
  EXPECT_EQ(again.editor().features(1).size(), pairs - 2) << "the mirror follows the restored pairs";
  model.flush_autosave();
  again.flush_autosave();
  fs::remove_all(dir);
}

// The mirror plane is edited in the viewer: the mirror's pairs go through the
// new plane, the scene is unsaved and saves it, the solve starts again; a
// plane that maps too little of the mesh is refused and the plane before it
// kept; "find" takes the plane the mesh's symmetry gives.
TEST(SceneModel, AnEditedMirrorPlaneMirrorsThePairsAgainOrIsRefused) {
  const fs::path dir = fresh("mirror_plane");
  const io::Scene made = save_mirrored_scene(dir);
  const Eigen::MatrixXd& V = made.mesh.V;
  const double mid = made.symmetry_plane->offset, depth = V.col(2).maxCoeff() - V.col(2).minCoeff();

  TestModel model;
  model.adopt_scene(io::load_scene((dir / "a.json").string()));
  model.restart(true);
  ASSERT_TRUE(wait_for([&] { return model.take_snapshot(); }));
  const auto before = model.scene().photo_at(1).features;
  const int generation = model.requested();

  // Slightly off the middle: still a mirror of the mesh, the pairs' points move with it.
  ASSERT_TRUE(model.set_symmetry_plane(core::SymmetryPlane{Eigen::Vector3d::UnitZ(), mid + 0.02 * depth}))
      << model.message();
  EXPECT_NE(model.message().find("mirror plane: maps"), std::string::npos) << model.message();
  EXPECT_TRUE(model.editor().dirty());
  EXPECT_GT(model.requested(), generation) << "solved again";
  const auto& after = model.scene().photo_at(1).features;
  ASSERT_EQ(after.size(), before.size());
  bool moved = false;
  for (std::size_t j = 0; j < after.size(); ++j) moved |= after[j].bary != before[j].bary || after[j].face != before[j].face;
  EXPECT_TRUE(moved) << "the mirror's points went through the new plane";
  EXPECT_EQ(model.editor().features(1).size(), after.size());

  // A plane across the tube's length maps too little: refused, the plane before kept.
  const auto kept = model.scene().photo_at(1).features;
  EXPECT_FALSE(model.set_symmetry_plane(core::SymmetryPlane{Eigen::Vector3d(1, 0, 0), V.col(0).maxCoeff() - 1e-3}));
  EXPECT_NE(model.message().find("mirror plane refused: it maps 0.8 % of the surface (at least 10 % needed)"), std::string::npos)
      << model.message();
  ASSERT_TRUE(model.scene().symmetry_plane);
  EXPECT_NEAR(model.scene().symmetry_plane->offset, mid + 0.02 * depth, 1e-12);
  ASSERT_EQ(model.scene().photo_at(1).features.size(), kept.size());
  for (std::size_t j = 0; j < kept.size(); ++j) EXPECT_EQ(model.scene().photo_at(1).features[j].face, kept[j].face);

  // Unsaved, it comes back from the autosave.
  model.flush_autosave();
  {
    TestModel again;
    again.adopt_scene(io::load_scene((dir / "a.json").string()));
    ASSERT_TRUE(again.restore_autosave()) << again.message();
    ASSERT_TRUE(again.scene().symmetry_plane);
    EXPECT_NEAR(again.scene().symmetry_plane->offset, mid + 0.02 * depth, 1e-9);
    ASSERT_EQ(again.editor().features(1).size(), kept.size());
    for (std::size_t j = 0; j < kept.size(); ++j) EXPECT_EQ(again.editor().features(1)[j].face, kept[j].face);
    again.flush_autosave();
  }

  // Saved with the scene.
  ASSERT_TRUE(model.write_scene());
  const nlohmann::json saved = nlohmann::json::parse(std::ifstream(dir / "a.json"));
  EXPECT_NEAR(saved["symmetry"]["plane"][3].get<double>(), mid + 0.02 * depth, 1e-9);

  // Found instead of given.
  ASSERT_TRUE(model.set_symmetry_plane(std::nullopt)) << model.message();
  EXPECT_TRUE(model.scene().symmetry->detected);
  ASSERT_TRUE(model.scene().symmetry_plane) << "a plane found is kept as given: saved and autosaved so";
  EXPECT_EQ(model.scene().symmetry_plane->normal, model.scene().symmetry->symmetry.plane.normal);
  ASSERT_TRUE(solved_newest(model));
  EXPECT_EQ(model.worker().status().error, "");
  model.flush_autosave();
  fs::remove_all(dir);
}

// A mirror plane edit is one step of the history: undone, the plane before it
// is back with the mirror's pairs through it and the solve starts again;
// redone, the new plane again.
TEST(SceneModel, AMirrorPlaneEditIsUndoneAndRedone) {
  const fs::path dir = fresh("mirror_plane_undo");
  const io::Scene made = save_mirrored_scene(dir);
  const core::SymmetryPlane shifted = shifted_plane(made);

  TestModel model;
  model.adopt_scene(io::load_scene((dir / "a.json").string()));
  model.restart(true);
  ASSERT_TRUE(wait_for([&] { return model.take_snapshot(); }));
  const auto original = model.scene().photo_at(1).features;
  const auto sources = model.editor().features(0);

  ASSERT_TRUE(model.set_symmetry_plane(shifted)) << model.message();
  const auto moved = model.scene().photo_at(1).features;
  ASSERT_TRUE(model.editor().can_undo());
  ASSERT_EQ(moved.size(), original.size());
  bool differs = false;
  for (std::size_t j = 0; j < moved.size(); ++j) differs |= moved[j].face != original[j].face || moved[j].bary != original[j].bary;
  ASSERT_TRUE(differs) << "the new plane moved the mirror's points";

  const int generation = model.requested();
  ASSERT_TRUE(model.undo_edit(false));
  EXPECT_EQ(model.message().rfind("undone: mirror plane: maps", 0), 0u) << model.message();
  ASSERT_TRUE(model.scene().symmetry_plane);
  EXPECT_NEAR(model.scene().symmetry_plane->offset, made.symmetry_plane->offset, 1e-12);
  EXPECT_GT(model.requested(), generation) << "solved again";
  expect_same_points(model.scene().photo_at(1).features, original); // through the plane before
  expect_same_points(model.editor().features(1), original);
  ASSERT_EQ(model.editor().features(0).size(), sources.size()) << "the pairs themselves are untouched";
  EXPECT_EQ(model.editor().active(), 0) << "the mirror's tab, which takes no edits, is not brought to the front";
  EXPECT_TRUE(model.editor().can_redo());

  ASSERT_TRUE(model.undo_edit(true));
  EXPECT_EQ(model.message().rfind("redone: mirror plane: maps", 0), 0u) << model.message();
  EXPECT_NEAR(model.scene().symmetry_plane->offset, shifted.offset, 1e-12);
  expect_same_points(model.scene().photo_at(1).features, moved);
  // The same plane again is no step of the history.
  ASSERT_TRUE(model.set_symmetry_plane(shifted));
  ASSERT_TRUE(model.undo_edit(false));
  EXPECT_NEAR(model.scene().symmetry_plane->offset, made.symmetry_plane->offset, 1e-12) << "one undo takes the plane back";
  ASSERT_TRUE(solved_newest(model));
  EXPECT_EQ(model.worker().status().error, "");
  model.flush_autosave();
  fs::remove_all(dir);
}

// An autosave that brought a mirror plane back is one step: undone, the
// plane of the file is back with the mirror's pairs through it.
TEST(SceneModel, UndoingARestoredAutosaveTakesItsMirrorPlaneBack) {
  const fs::path dir = fresh("mirror_plane_restore_undo");
  const io::Scene made = save_mirrored_scene(dir);
  const core::SymmetryPlane shifted = shifted_plane(made);
  {
    TestModel model;
    model.adopt_scene(io::load_scene((dir / "a.json").string()));
    ASSERT_TRUE(model.set_symmetry_plane(shifted));
    model.flush_autosave();
  }
  TestModel again;
  again.adopt_scene(io::load_scene((dir / "a.json").string()));
  const auto original = again.scene().photo_at(1).features;
  ASSERT_TRUE(again.restore_autosave()) << again.message();
  ASSERT_NEAR(again.scene().symmetry_plane->offset, shifted.offset, 1e-9);
  ASSERT_TRUE(again.undo_edit(false));
  EXPECT_NE(again.message().find("mirror plane: maps"), std::string::npos) << again.message();
  ASSERT_TRUE(again.scene().symmetry_plane);
  EXPECT_NEAR(again.scene().symmetry_plane->offset, made.symmetry_plane->offset, 1e-12);
  expect_same_points(again.scene().photo_at(1).features, original); // through the file's plane
  // Redone, the restored plane again.
  ASSERT_TRUE(again.undo_edit(true));
  EXPECT_NEAR(again.scene().symmetry_plane->offset, shifted.offset, 1e-9) << again.message();
  again.flush_autosave();
  fs::remove_all(dir);
}
