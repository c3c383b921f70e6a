#include "io/default_scene.h"

#include "core/synthetic_scene.h"
#include "io/atomic_output.h"
#include "io/image.h"
#include "io/mesh_io.h"
#include "io/scene.h"

#include <filesystem>

namespace morphotex::io {

void write_default_scene(const std::string& dir) {
  const core::SyntheticScene synthetic = core::make_bent_tube_scene();
  write_folder_atomically(dir, [&](const std::string& tmp) {
    const std::filesystem::path folder(tmp);
    save_mesh((folder / "mesh.off").string(), synthetic.problem.mesh);
    Image photo;
    photo.width = synthetic.problem.image_width;
    photo.height = synthetic.problem.image_height;
    photo.rgba = synthetic.rgba;
    photo.has_alpha = true;
    save_png((folder / "photo.png").string(), photo);
    Scene scene;
    scene.mesh_entry = "mesh.off";
    scene.image_entry = "photo.png";
    for (const auto& f : synthetic.problem.features) {
      FeatureSpec spec;
      spec.vertex = f.point.vertices(0);
      spec.pixel = f.pixel;
      scene.features.push_back(spec);
    }
    save_scene((folder / "scene.json").string(), scene);
  });
}

} // namespace morphotex::io
