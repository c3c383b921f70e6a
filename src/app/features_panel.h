#pragma once

#include "app/scene_model.h"

#include <Eigen/Core>

#include <functional>
#include <optional>

namespace morphotex::app {

/// The Features panel: the pairs with their names and how far each lands
/// from its pixel under the current cameras (the worst in red), renaming,
/// Clear all and the suggested pairs. It holds nothing: the selection is the
/// window's (the 3D view and the photo share it), every edit a model command.
class FeaturesPanel {
public:
  struct Frame {
    bool pair_pending = false; ///< a mesh point waits for its pixel
    /// Where the current cameras put a feature, if they do.
    std::function<std::optional<Eigen::Vector2d>(const io::FeatureSpec&)> feature_uv;
    /// Clear all: the window also drops its selection and a pending pair.
    std::function<void()> clear_all;
  };
  /// Returns the mean distance in photo pixels from the features the cameras
  /// place to their pixels (-1 if none), for the status bar, the panel open or not.
  static double build(SceneModel& model, const Frame& frame, int& selected);
};

} // namespace morphotex::app
