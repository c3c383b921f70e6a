#pragma once

#include "app/feature_editor.h"
#include "app/scene_model.h"

#include <imgui.h>

#include <Eigen/Core>

#include <functional>
#include <optional>

namespace morphotex::app {

/// The photo panel: the photo with the features' pixels, where the cameras
/// put them, the textured region's outline and the suggested pairs; it pans
/// and zooms, moves pixels, finishes a pair begun on the mesh, takes or drops
/// suggestions, and has the tool that outlines the photo's subject. It holds
/// only how the photo is shown and what is being drawn; every edit goes to the
/// SceneModel.
class PhotoPanel {
public:
  /// What the window gives the panel for one frame.
  struct Frame {
    unsigned photo_texture = 0;  ///< the composed photo (its subject's alpha)
    unsigned dimmed_texture = 0; ///< the photo as loaded, shown faint behind a mask; 0 if none
    bool show_outline = true;    ///< the textured region's outline
    bool pair_pending = false;   ///< a mesh point waits for its pixel
    /// Where the current cameras put a feature, if they do.
    std::function<std::optional<Eigen::Vector2d>(const io::FeatureSpec&)> feature_uv;
    /// The pixel of the pending pair was clicked.
    std::function<void(const Eigen::Vector2d&)> finish_pair;
    /// The outline tool was turned on: a pending pair gives way.
    std::function<void()> cancel_pair;
  };

  /// The panel's contents inside the current ImGui window. `selected` is the
  /// selected feature's row (the 3D view and the list share it).
  void build(SceneModel& model, const Frame& frame, int& selected);
  /// Enter, Backspace and Esc while the outline tool is on; true when the key was the tool's.
  bool handle_key(SceneModel& model, int key);
  /// Drops the tool and what it drew so far (a new scene, a pair begun on the mesh).
  void stop_drawing() {
    drawing_ = false;
    lasso_.clear();
  }
  [[nodiscard]] bool drawing() const { return drawing_; }

private:
  /// With several photos, a tab per photo; the one in front is the model's active photo.
  void build_tabs(SceneModel& model, int& selected);
  void build_tools(SceneModel& model, const Frame& frame);
  /// Clicks and drags while the outline tool is on; true when it took the mouse.
  bool handle_drawing(SceneModel& model, bool hovered, const Eigen::Vector2d& mouse_pixel, float zoom);
  /// While a pair is placed or a marker dragged on a photo shown small: the
  /// pixels about the cursor enlarged beside it.
  void draw_magnifier(const SceneModel& model, const Frame& frame, const Eigen::Vector2d& pixel, float zoom,
                      ImVec2 mouse) const;
  void close_outline(SceneModel& model);
  /// The suggestion drawn nearest the panel's point, within a marker's reach; -1 if none.
  template <typename ToPanel>
  [[nodiscard]] static int suggestion_at(const SceneModel& model, ImVec2 point, const ToPanel& to_panel);

  ImVec2 pan_{0, 0};
  float zoom_ = 1.0f;          ///< over the zoom that fits the photo
  bool drawing_ = false;       ///< clicks draw the subject's outline
  io::MaskPolygon lasso_;      ///< the outline being drawn, photo pixels
  int dragged_ = -1;           ///< the feature whose pixel is being moved
  int shown_photo_ = 0;        ///< the photo whose tab was in front last frame
  FeatureEditor::Features drag_before_;
};

} // namespace morphotex::app
