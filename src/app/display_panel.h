#pragma once

#include "render/mesh_view.h"

namespace morphotex::app {

/// How the window shows the model: the view's own state, not the scene's.
struct DisplaySettings {
  render::DrawOptions draw;
  bool show_original = false;  ///< the mesh as loaded, textured by the current cameras
  /// The model wears every photo, each face the one that textures it best
  /// (Snapshot::face_photo); off: only the photo in front, on every face it textures.
  bool every_photo = true;
  bool show_markers = true;
  bool show_outline = true;    ///< the textured region's outline on the photo panel
  bool global_view = false;    ///< the 3D view from the global camera
  float onion_opacity = 0.0f;  ///< the photo over the global view
  bool show_frustum = false;
  bool show_symmetry = false; ///< the mirror plane (scenes with a mirrored photo)
  int screenshot_scale = 1;
  bool screenshot_transparent = false;
};

/// The Display panel over DisplaySettings.
class DisplayPanel {
public:
  /// Returns true when "original shape" or "every photo" was toggled (the window uploads again).
  static bool build(DisplaySettings& display);
};

} // namespace morphotex::app
