#include "app/feature_editor.h"

#include <gtest/gtest.h>

using morphotex::app::FeatureEditor;
using morphotex::io::FeatureSpec;

namespace {

bool same(const FeatureEditor::Features& a, const FeatureEditor::Features& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t j = 0; j < a.size(); ++j)
    if (a[j].vertex != b[j].vertex || a[j].face != b[j].face || a[j].bary != b[j].bary || a[j].pixel != b[j].pixel ||
        a[j].name != b[j].name)
      return false;
  return true;
}

} // namespace

TEST(FeatureEditor, UndoRedoRestoresExactly) {
  FeatureEditor editor;
  FeatureEditor::Features start(3);
  for (int j = 0; j < 3; ++j) {
    start[j].vertex = 10 * j;
    start[j].pixel = Eigen::Vector2d(1.25 * j, 7.5 + j);
  }
  editor.reset(start);
  EXPECT_FALSE(editor.dirty());
  FeatureSpec added;
  added.face = 4;
  added.bary = Eigen::Vector3d(0.1, 0.2, 0.7);
  added.pixel = Eigen::Vector2d(3.3, 4.4);
  editor.add(added);
  const auto after_add = editor.features();
  editor.move_pixel(0, Eigen::Vector2d(99.125, 1.0 / 3.0));
  editor.move_point(1, 8, Eigen::Vector3d(0.3, 0.3, 0.4));
  editor.remove(2);
  const auto after_all = editor.features();
  EXPECT_TRUE(editor.dirty());

  for (int k = 0; k < 3; ++k) ASSERT_TRUE(editor.undo());
  EXPECT_TRUE(same(editor.features(), after_add));
  ASSERT_TRUE(editor.undo());
  EXPECT_TRUE(same(editor.features(), start));
  EXPECT_FALSE(editor.undo());
  for (int k = 0; k < 4; ++k) ASSERT_TRUE(editor.redo());
  EXPECT_TRUE(same(editor.features(), after_all));
  EXPECT_FALSE(editor.redo());
  // A new edit after an undo drops the redo branch.
  ASSERT_TRUE(editor.undo());
  editor.move_pixel(0, Eigen::Vector2d(5, 5));
  EXPECT_FALSE(editor.can_redo());
}

TEST(FeatureEditor, DragRecordsOneStep) {
  FeatureEditor editor;
  FeatureEditor::Features start(1);
  start[0].vertex = 1;
  editor.reset(start);
  const auto before = editor.features();
  for (int k = 1; k <= 5; ++k) {
    auto moved = editor.features();
    moved[0].pixel = Eigen::Vector2d(k, k);
    editor.preview(moved);
  }
  editor.commit_drag(before);
  ASSERT_TRUE(editor.undo());
  EXPECT_TRUE(same(editor.features(), before));
  EXPECT_FALSE(editor.can_undo());
}

TEST(FeatureEditor, RenameIsAnUndoableEdit) {
  FeatureEditor editor;
  FeatureEditor::Features start(2);
  start[0].vertex = 1;
  start[1].vertex = 2;
  start[1].name = "tail";
  editor.reset(start);
  editor.rename(0, "trunk tip");
  EXPECT_EQ(editor.features()[0].name, "trunk tip");
  EXPECT_TRUE(editor.dirty());
  editor.rename(1, "tail"); // unchanged: no step
  ASSERT_TRUE(editor.undo());
  EXPECT_TRUE(same(editor.features(), start));
  EXPECT_FALSE(editor.undo());
}

TEST(FeatureEditor, SubjectOutlinesAreUndoneLikeFeatures) {
  FeatureEditor editor;
  FeatureEditor::Features start(1);
  start[0].vertex = 2;
  editor.reset(start, {{{0, 0}, {5, 0}, {5, 5}}});
  const auto original = editor.mask();
  editor.add_mask_polygon({{10, 10}, {20, 10}}); // two points close nothing
  EXPECT_FALSE(editor.dirty());
  editor.add_mask_polygon({{10, 10}, {20, 10}, {20, 20}});
  FeatureSpec added;
  added.vertex = 7;
  editor.add(added);
  editor.clear_mask();
  EXPECT_TRUE(editor.mask().empty());
  EXPECT_EQ(editor.features().size(), 2u);
  ASSERT_TRUE(editor.undo()); // the clear
  EXPECT_EQ(editor.mask().size(), 2u);
  ASSERT_TRUE(editor.undo()); // the feature
  EXPECT_EQ(editor.mask().size(), 2u);
  EXPECT_EQ(editor.features().size(), 1u);
  ASSERT_TRUE(editor.undo()); // the polygon
  EXPECT_EQ(editor.mask(), original);
  EXPECT_FALSE(editor.undo());
  ASSERT_TRUE(editor.redo());
  EXPECT_EQ(editor.mask().size(), 2u);
  EXPECT_EQ(editor.mask()[1][2], Eigen::Vector2d(20, 20));
}
