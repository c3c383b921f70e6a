// Authoring aid for the demo scenes in examples/: renders a mesh from a chosen
// view on a pixel grid the size of the photo, and turns named landmark pairs
// (a pixel on that render, a pixel on the photo) into a scene file whose
// features are the surface points under the render pixels.
//
//   morphotex_landmarks render LANDMARKS OUT.png [--zoom K]   (prints where each mark went)
//   morphotex_landmarks scene  LANDMARKS OUT.json
//   morphotex_landmarks bottle OUT.off   (the bottle demo's generated mesh)
//
// LANDMARKS is a text file, paths relative to it:
//   mesh  PATH
//   image PATH
//   view  X Y Z        direction from the eye into the scene
//   up    X Y Z
//   frame SCALE DX DY  optional: zoom and shift of the render frame
//   param NAME VALUE   optional, copied into the scene's params
//   camera frame       optional: the render frame's camera is the scene's known camera
//   mask  X,Y X,Y ...  optional: a polygon around the photo's subject (for a photo
//                      without alpha), written as the scene's "mask"
//   mirror             optional: a second photo, the first's mirror image ({"mirror_of": 0})
//   symmetry NX NY NZ D optional with mirror: the mesh's mirror plane (n . x = d), else detected at load
//   vertical X Y Z     optional: the model's vertical, the scene's "up" (the viewer orbits about it; +y if not given)
//   NAME  RX RY  PX PY one landmark: render pixel, photo pixel
//   NAME  vI    PX PY  one landmark on mesh vertex I (for generated meshes)
#include "core/mesh.h"
#include "core/operators.h"
#include "core/raster.h"
#include "core/shapes.h"
#include "io/image.h"
#include "io/subject_mask.h"
#include "io/mesh_io.h"
#include "io/preview.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace morphotex;

namespace {

struct Landmark {
  std::string name;
  Eigen::Vector2d render = Eigen::Vector2d::Zero(), photo = Eigen::Vector2d::Zero();
  int vertex = -1; ///< given by index instead of a render pixel
};

struct Spec {
  fs::path file, mesh, image;
  Eigen::Vector3d view = Eigen::Vector3d::UnitZ(), up = -Eigen::Vector3d::UnitY();
  double frame_scale = 1, frame_dx = 0, frame_dy = 0;
  nlohmann::json params = nlohmann::json::object();
  bool frame_is_camera = false;
  io::SubjectMask mask;
  bool mirror = false;
  std::optional<Eigen::Vector4d> symmetry;
  std::optional<Eigen::Vector3d> vertical;
  std::vector<Landmark> landmarks;
};

Spec read_spec(const fs::path& file) {
  std::ifstream in(file);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  Spec spec;
  spec.file = file;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string key;
    if (!(words >> key)) continue;
    const std::string where = file.string() + ":" + std::to_string(number) + ": ";
    auto fail = [&] { throw std::runtime_error(where + "cannot read \"" + line + "\""); };
    if (key == "mesh" || key == "image") {
      std::string path;
      if (!(words >> path)) fail();
      (key == "mesh" ? spec.mesh : spec.image) = file.parent_path() / path;
    } else if (key == "view" || key == "up") {
      Eigen::Vector3d d;
      if (!(words >> d.x() >> d.y() >> d.z())) fail();
      (key == "view" ? spec.view : spec.up) = d.normalized();
    } else if (key == "frame") {
      if (!(words >> spec.frame_scale >> spec.frame_dx >> spec.frame_dy)) fail();
    } else if (key == "camera") {
      std::string which;
      if (!(words >> which) || which != "frame") fail();
      spec.frame_is_camera = true;
    } else if (key == "mask") {
      io::MaskPolygon polygon;
      std::string point;
      while (words >> point) {
        Eigen::Vector2d p;
        char comma = 0;
        if (!(std::istringstream(point) >> p.x() >> comma >> p.y()) || comma != ',') fail();
        polygon.push_back(p);
      }
      if (polygon.size() < 3) fail();
      spec.mask.polygons.push_back(polygon);
    } else if (key == "mirror") {
      spec.mirror = true;
    } else if (key == "symmetry") {
      Eigen::Vector4d plane;
      if (!(words >> plane(0) >> plane(1) >> plane(2) >> plane(3))) fail();
      spec.symmetry = plane;
    } else if (key == "vertical") {
      Eigen::Vector3d d;
      if (!(words >> d.x() >> d.y() >> d.z())) fail();
      spec.vertical = d;
    } else if (key == "param") {
      std::string name;
      double value = 0;
      if (!(words >> name >> value)) fail();
      spec.params[name] = value;
      if (name == "iterations") spec.params[name] = static_cast<int>(value);
    } else {
      Landmark l;
      l.name = key;
      std::string first;
      if (!(words >> first)) fail();
      if (first.size() > 1 && first[0] == 'v') {
        l.vertex = std::stoi(first.substr(1));
      } else if (!(std::istringstream(first) >> l.render.x()) || !(words >> l.render.y())) {
        fail();
      }
      if (!(words >> l.photo.x() >> l.photo.y())) fail();
      spec.landmarks.push_back(l);
    }
  }
  if (spec.mesh.empty() || spec.image.empty()) throw std::runtime_error(file.string() + ": needs mesh and image");
  return spec;
}

/// The render frame's camera: framing the mesh in the photo's size, then zoomed and shifted.
core::AffineCamera frame_camera(const Spec& spec, const core::Mesh& mesh, const io::Image& photo) {
  core::AffineCamera cam = io::framing_camera(mesh.V, spec.view, spec.up, photo.width, photo.height);
  const Eigen::Vector2d centre(photo.width / 2.0, photo.height / 2.0);
  cam.M *= spec.frame_scale;
  cam.c = centre + spec.frame_scale * (cam.c - centre) + Eigen::Vector2d(spec.frame_dx, spec.frame_dy);
  return cam;
}

/// Nearest face at every pixel of a zoomed frame (-1 where empty).
struct FaceBuffer {
  int width = 0, height = 0, zoom = 1;
  std::vector<int> face;
  std::vector<Eigen::Vector3d> bary;
};

FaceBuffer rasterize_faces(const core::Mesh& mesh, core::AffineCamera cam, int width, int height, int zoom) {
  cam.M *= zoom;
  cam.c *= zoom;
  FaceBuffer buffer{width * zoom, height * zoom, zoom, {}, {}};
  const std::size_t n = static_cast<std::size_t>(buffer.width) * buffer.height;
  buffer.face.assign(n, -1);
  buffer.bary.assign(n, Eigen::Vector3d::Zero());
  std::vector<double> depth(n, std::numeric_limits<double>::infinity());
  const Eigen::Vector3d view = cam.view_direction();
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    Eigen::Vector2d p[3];
    double z[3];
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d x = mesh.V.row(mesh.F(f, k)).transpose();
      p[k] = cam.project(x);
      z[k] = view.dot(x);
    }
    core::rasterize_triangle(p[0], p[1], p[2], buffer.width, buffer.height,
                             [&](int x, int y, const Eigen::Vector3d& b) {
                               const std::size_t k = static_cast<std::size_t>(y) * buffer.width + x;
                               const double d = b(0) * z[0] + b(1) * z[1] + b(2) * z[2];
                               if (d >= depth[k]) return;
                               depth[k] = d;
                               buffer.face[k] = static_cast<int>(f);
                               buffer.bary[k] = b;
                             });
  }
  return buffer;
}

void draw_grid(io::Image& image, int zoom) {
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const bool major = (x % (50 * zoom) == 0) || (y % (50 * zoom) == 0);
      const bool minor = (x % (10 * zoom) == 0) || (y % (10 * zoom) == 0);
      if (!major && !minor) continue;
      std::uint8_t* p = &image.rgba[4 * (static_cast<std::size_t>(y) * image.width + x)];
      if (major) {
        p[0] = 220, p[1] = 40, p[2] = 40;
      } else {
        for (int c = 0; c < 3; ++c) p[c] = static_cast<std::uint8_t>((p[c] + 160) / 2);
      }
    }
}

void dot(io::Image& image, double cx, double cy, int radius) {
  for (int y = static_cast<int>(cy) - radius; y <= static_cast<int>(cy) + radius; ++y)
    for (int x = static_cast<int>(cx) - radius; x <= static_cast<int>(cx) + radius; ++x) {
      if (x < 0 || y < 0 || x >= image.width || y >= image.height) continue;
      const double r2 = (x + 0.5 - cx) * (x + 0.5 - cx) + (y + 0.5 - cy) * (y + 0.5 - cy);
      if (r2 > radius * radius) continue;
      std::uint8_t* p = &image.rgba[4 * (static_cast<std::size_t>(y) * image.width + x)];
      const bool rim = r2 > (radius - 1.5) * (radius - 1.5);
      p[0] = rim ? 0 : 40, p[1] = rim ? 0 : 230, p[2] = rim ? 0 : 255, p[3] = 255;
    }
}

/// The photo (over white) and the render, each zoomed, side by side, on grids.
int render(const Spec& spec, const fs::path& out, int zoom) {
  const core::Mesh mesh = io::load_mesh(spec.mesh.string());
  const io::Image photo = io::load_image(spec.image.string());
  core::AffineCamera cam = frame_camera(spec, mesh, photo);
  cam.M *= zoom;
  cam.c *= zoom;
  const int w = photo.width * zoom, h = photo.height * zoom;
  io::Image left;
  left.width = w, left.height = h;
  left.rgba.resize(static_cast<std::size_t>(w) * h * 4);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::uint8_t* s = &photo.rgba[4 * (static_cast<std::size_t>(y / zoom) * photo.width + x / zoom)];
      std::uint8_t* d = &left.rgba[4 * (static_cast<std::size_t>(y) * w + x)];
      const int a = photo.has_alpha ? s[3] : 255;
      for (int c = 0; c < 3; ++c) d[c] = static_cast<std::uint8_t>((s[c] * a + 255 * (255 - a)) / 255);
      d[3] = 255;
    }
  io::Image right = io::render_mesh(mesh.V, mesh.F, Eigen::MatrixXd::Zero(mesh.V.rows(), 2), {}, photo, cam, w, h);
  draw_grid(left, zoom);
  draw_grid(right, zoom);
  for (const Landmark& l : spec.landmarks) {
    dot(left, l.photo.x() * zoom, l.photo.y() * zoom, 5);
    const Eigen::Vector2d r =
        l.vertex >= 0 ? cam.project(mesh.V.row(l.vertex).transpose()) : Eigen::Vector2d(l.render * zoom);
    dot(right, r.x(), r.y(), 5);
    // Where the marks went, in the picture's pixels, for labelling (tools/landmark-sheet.sh).
    std::cout << l.photo.x() * zoom << " " << l.photo.y() * zoom << " " << r.x() + w + 8 << " " << r.y() << "\n";
  }
  io::Image canvas;
  canvas.width = 2 * w + 8, canvas.height = h;
  canvas.rgba.assign(static_cast<std::size_t>(canvas.width) * h * 4, 255);
  for (int y = 0; y < h; ++y) {
    std::copy_n(&left.rgba[4 * static_cast<std::size_t>(y) * w], 4 * w,
                &canvas.rgba[4 * static_cast<std::size_t>(y) * canvas.width]);
    std::copy_n(&right.rgba[4 * static_cast<std::size_t>(y) * w], 4 * w,
                &canvas.rgba[4 * (static_cast<std::size_t>(y) * canvas.width + w + 8)]);
  }
  io::save_png(out.string(), canvas);
  return 0;
}

int scene(const Spec& spec, const fs::path& out) {
  const core::Mesh mesh = io::load_mesh(spec.mesh.string());
  const io::Image photo = io::load_image(spec.image.string());
  const core::AffineCamera frame = frame_camera(spec, mesh, photo);
  const FaceBuffer buffer = rasterize_faces(mesh, frame, photo.width, photo.height, 8);
  const fs::path base = fs::absolute(out).parent_path();
  nlohmann::json doc;
  doc["mesh"] = fs::relative(fs::absolute(spec.mesh), base).generic_string();
  doc["image"] = fs::relative(fs::absolute(spec.image), base).generic_string();
  doc["features"] = nlohmann::json::array();
  int failures = 0;
  for (const Landmark& l : spec.landmarks) {
    if (l.vertex >= 0) {
      if (l.vertex >= mesh.V.rows()) {
        std::cerr << spec.file.string() << ": landmark " << l.name << ": no vertex " << l.vertex << "\n";
        ++failures;
        continue;
      }
      doc["features"].push_back({{"vertex", l.vertex}, {"pixel", {l.photo.x(), l.photo.y()}}, {"name", l.name}});
      continue;
    }
    // The covered sample nearest to the landmark, within three frame pixels:
    // a landmark on the outline snaps onto the surface.
    const int cx = static_cast<int>(l.render.x() * buffer.zoom), cy = static_cast<int>(l.render.y() * buffer.zoom);
    const int reach = 3 * buffer.zoom;
    std::size_t best = std::numeric_limits<std::size_t>::max();
    int best_d2 = std::numeric_limits<int>::max();
    for (int y = cy - reach; y <= cy + reach; ++y)
      for (int x = cx - reach; x <= cx + reach; ++x) {
        if (x < 0 || y < 0 || x >= buffer.width || y >= buffer.height) continue;
        const std::size_t k = static_cast<std::size_t>(y) * buffer.width + x;
        const int d2 = (x - cx) * (x - cx) + (y - cy) * (y - cy);
        if (buffer.face[k] >= 0 && d2 < best_d2) best = k, best_d2 = d2;
      }
    if (best_d2 == std::numeric_limits<int>::max()) {
      std::cerr << spec.file.string() << ": landmark " << l.name << " at (" << l.render.x() << ", " << l.render.y()
                << ") misses the mesh\n";
      ++failures;
      continue;
    }
    if (best_d2 > buffer.zoom * buffer.zoom)
      std::cerr << "note: landmark " << l.name << " snapped " << std::sqrt(best_d2) / buffer.zoom
                << " pixels onto the mesh\n";
    const Eigen::Vector3d b = buffer.bary[best];
    doc["features"].push_back({{"face", buffer.face[best]},
                               {"bary", {b(0), b(1), b(2)}},
                               {"pixel", {l.photo.x(), l.photo.y()}},
                               {"name", l.name}});
  }
  if (failures) return 1;
  if (!spec.params.empty()) doc["params"] = spec.params;
  if (!spec.mask.empty()) doc["mask"] = io::mask_to_json(spec.mask);
  if (spec.frame_is_camera)
    doc["camera"] = {{"M", {{frame.M(0, 0), frame.M(0, 1), frame.M(0, 2)}, {frame.M(1, 0), frame.M(1, 1), frame.M(1, 2)}}},
                     {"c", {frame.c(0), frame.c(1)}}};
  if (spec.mirror) {
    // The photos form: the photo's own entries, then its mirror image.
    nlohmann::json photo;
    for (const char* key : {"image", "features", "mask", "camera"})
      if (doc.contains(key)) photo[key] = doc[key], doc.erase(key);
    doc["photos"] = {photo, {{"mirror_of", 0}}};
    if (spec.symmetry) doc["symmetry"] = {{"plane", {(*spec.symmetry)(0), (*spec.symmetry)(1), (*spec.symmetry)(2), (*spec.symmetry)(3)}}};
  }
  if (spec.vertical) doc["up"] = {spec.vertical->x(), spec.vertical->y(), spec.vertical->z()};
  const fs::path tmp = out.string() + ".tmp";
  std::ofstream(tmp) << doc.dump(1) << "\n";
  fs::rename(tmp, out);
  std::cout << out.string() << ": " << spec.landmarks.size() << " features\n";
  return 0;
}

} // namespace

int main(int argc, char** argv) {
  try {
    if (argc < 3 || (argc < 4 && std::string(argv[1]) != "bottle")) {
      std::cerr << "usage: morphotex_landmarks render LANDMARKS OUT.png [--zoom K] | scene LANDMARKS OUT.json | bottle OUT.off\n";
      return 2;
    }
    const std::string command = argv[1];
    if (command == "bottle") {
      // About the paper's bottle: 1,500 vertices, as tall as 2.4 radii.
      io::save_mesh(argv[2], core::closed_cylinder(0.5, 1.2, 48, 20, 6));
      return 0;
    }
    const Spec spec = read_spec(argv[2]);
    if (command == "render") {
      const int zoom = (argc >= 6 && std::string(argv[4]) == "--zoom") ? std::stoi(argv[5]) : 4;
      return render(spec, argv[3], zoom);
    }
    if (command == "scene") return scene(spec, argv[3]);
    std::cerr << "morphotex_landmarks: unknown command " << command << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "morphotex_landmarks: " << e.what() << "\n";
    return 1;
  }
}
