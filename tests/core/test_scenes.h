#pragma once
// The generated scene several solver tests share, made once per test binary.
#include "core/synthetic_scene.h"

namespace morphotex::testing {

inline const core::SyntheticScene& bent_tube() {
  static const core::SyntheticScene scene = core::make_bent_tube_scene();
  return scene;
}

} // namespace morphotex::testing
