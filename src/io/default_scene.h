#pragma once

#include <string>

namespace morphotex::io {

/// Writes the generated default scene (a straight capsule, a photo rendered
/// from it bent by 60 degrees, and 12 features) into dir: mesh.off, photo.png,
/// scene.json. Atomic: the folder appears whole or not at all.
void write_default_scene(const std::string& dir);

} // namespace morphotex::io
