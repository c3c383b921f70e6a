#pragma once

#include "render/mesh_view.h"

namespace morphotex::app {

/// How the window shows the model: the view's own state, not the scene's.
struct DisplaySettings {
  render::DrawOptions draw;
  bool show_original = false;  ///< the mesh as loaded, textured by the current cameras
  bool show_markers = true;
  bool show_outline = true;    ///< the textured region's outline on the photo panel
  bool global_view = false;    ///< the 3D view from the global camera
  float onion_opacity = 0.0f;  ///< the photo over the global view
  bool show_frustum = false;
  int screenshot_scale = 1;
  bool screenshot_transparent = false;
};

/// The Display panel over DisplaySettings.
class DisplayPanel {
public:
  /// Returns true when "original shape" was toggled (the window uploads the other shape).
  static bool build(DisplaySettings& display);
};

} // namespace morphotex::app
