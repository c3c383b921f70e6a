#include "io/result_colours.h"

#include "core/levelling.h"

#include <cmath>

namespace morphotex::io {

std::vector<ResultPhoto> ResultColours::photos(const Scene& scene) const {
  std::vector<ResultPhoto> out;
  for (int k = 0; k < scene.photo_count(); ++k)
    out.push_back({scene.photo_at(k).image_path,
                   levelled.empty() ? &scene.photo_at(k).image : &levelled[static_cast<std::size_t>(k)]});
  return out;
}

ResultColours colour_result(const Scene& scene, const core::Snapshot& last, bool fill) {
  ResultColours out;
  out.face_photo = last.faces_by_photo();
  std::vector<const Eigen::MatrixXd*> uvs;
  std::vector<core::PhotoPixels> pixels;
  for (int k = 0; k < scene.photo_count(); ++k) {
    uvs.push_back(&last.uv_of(k));
    const Image& image = scene.photo_at(k).image;
    pixels.push_back({image.width, image.height, image.rgba.data()});
  }
  // Several photos meet at seams: a gain and offset per photo level their colours there.
  if (scene.photo_count() > 1) {
    const auto seams = core::seam_samples(scene.mesh.F, out.face_photo, uvs, pixels);
    const std::vector<core::ColourLevels> levels = core::level_photos(seams, scene.photo_count(), scene.exposure_groups());
    out.levels = {{"seam_difference_before", core::seam_difference(seams, {})},
                  {"seam_difference_after", core::seam_difference(seams, levels)},
                  {"photos", nlohmann::json::array()}};
    for (int k = 0; k < scene.photo_count(); ++k) {
      const core::ColourLevels& l = levels[static_cast<std::size_t>(k)];
      out.levels["photos"].push_back({{"gain", {l.gain(0), l.gain(1), l.gain(2)}},
                                      {"offset", {l.offset(0), l.offset(1), l.offset(2)}}});
      Image image = scene.photo_at(k).image;
      if (!l.identity()) {
        image.file_bytes.clear(); // not the file's picture any more
        for (std::size_t p = 0; p + 3 < image.rgba.size(); p += 4) {
          const Eigen::Vector3f c = l.apply(Eigen::Vector3f(image.rgba[p], image.rgba[p + 1], image.rgba[p + 2]) / 255.0f);
          for (int ch = 0; ch < 3; ++ch) image.rgba[p + ch] = static_cast<std::uint8_t>(std::lround(c(ch) * 255.0f));
        }
      }
      out.levelled.push_back(std::move(image));
    }
    for (int k = 0; k < scene.photo_count(); ++k)
      pixels[static_cast<std::size_t>(k)].rgba = out.levelled[static_cast<std::size_t>(k)].rgba.data();
  }
  // The fill: the (levelled) photos' colours diffused over what no photo textures.
  if (fill) out.fill = core::fill_surface(scene.mesh.F, last.V.rows(), out.face_photo, uvs, pixels);
  return out;
}

} // namespace morphotex::io
