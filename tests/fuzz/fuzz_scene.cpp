// libFuzzer harness for the scene JSON: parsing, then the feature checks
// against a fixed tetrahedron and a 64 x 48 photo for every photo, and the
// mirrored photos made from theirs, as load_scene does.
#include "core/error.h"
#include "io/scene.h"

#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    morphotex::io::Scene scene =
        morphotex::io::parse_scene("fuzz.json", std::string(reinterpret_cast<const char*>(data), size));
    scene.mesh.V.resize(4, 3);
    scene.mesh.V << 0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1;
    scene.mesh.F.resize(4, 3);
    scene.mesh.F << 0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3;
    for (int k = 0; k < scene.photo_count(); ++k) {
      if (scene.photo_at(k).mirror_of) continue; // made from its source, as load_scene does
      morphotex::io::Image& image = scene.photo_at(k).image;
      image.width = 64;
      image.height = 48;
      image.rgba.assign(64 * 48 * 4, 255);
      scene.photo_at(k).photo = image;
    }
    morphotex::io::check_scene_features(scene, false);
    morphotex::io::update_mirrors(scene);
    morphotex::io::check_scene_features(scene, true);
    (void)morphotex::io::scene_to_json(scene).dump();
  } catch (const morphotex::Error&) {
  }
  return 0;
}
