#include "io/subject_mask.h"

#include "core/error.h"
#include "io/read_file.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

using nlohmann::json;

namespace morphotex::io {

std::vector<std::uint8_t> rasterize_polygons(const std::vector<MaskPolygon>& polygons, int width, int height) {
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0);
  // A scanline fill over an edge table: each edge enters the active list at
  // its first row and leaves after its last, so that a row costs only the
  // edges that cross it (points log points + pixels, not rows x points).
  struct Edge {
    int first_row, last_row;
    Eigen::Vector2d a, b;
  };
  std::vector<Edge> edges, active;
  std::vector<double> crossings;
  for (const MaskPolygon& polygon : polygons) {
    if (polygon.size() < 3) continue;
    edges.clear();
    for (std::size_t k = 0; k < polygon.size(); ++k) {
      const Eigen::Vector2d& a = polygon[k];
      const Eigen::Vector2d& b = polygon[(k + 1) % polygon.size()];
      if (a.y() == b.y()) continue;
      // Rows whose centre line y + 0.5 lies in [low, high): half-open, so a vertex on the line counts once.
      const double low = std::max(std::min(a.y(), b.y()), -1.0), high = std::min(std::max(a.y(), b.y()), height + 1.0);
      const int first = std::max(0, static_cast<int>(std::ceil(low - 0.5)));
      const int last = std::min(height - 1, static_cast<int>(std::ceil(high - 0.5)) - 1);
      if (first <= last) edges.push_back({first, last, a, b});
    }
    std::sort(edges.begin(), edges.end(), [](const Edge& l, const Edge& r) { return l.first_row < r.first_row; });
    active.clear();
    std::size_t next = 0;
    for (int y = edges.empty() ? height : edges.front().first_row; y < height; ++y) {
      std::erase_if(active, [y](const Edge& e) { return e.last_row < y; });
      while (next < edges.size() && edges[next].first_row == y) active.push_back(edges[next++]);
      if (active.empty()) {
        if (next == edges.size()) break;
        y = edges[next].first_row - 1;
        continue;
      }
      const double yc = y + 0.5;
      crossings.clear();
      for (const Edge& e : active) crossings.push_back(e.a.x() + (yc - e.a.y()) * (e.b.x() - e.a.x()) / (e.b.y() - e.a.y()));
      std::sort(crossings.begin(), crossings.end());
      std::uint8_t* row = mask.data() + static_cast<std::size_t>(y) * width;
      for (std::size_t k = 0; k + 1 < crossings.size(); k += 2) {
        // Pixels whose centre x + 0.5 lies in [left, right).
        const double left = std::clamp(crossings[k], -1.0, double(width) + 1);
        const double right = std::clamp(crossings[k + 1], -1.0, double(width) + 1);
        const int x0 = std::max(0, static_cast<int>(std::ceil(left - 0.5)));
        const int x1 = std::min(width, static_cast<int>(std::ceil(right - 0.5)));
        if (x0 < x1) std::fill(row + x0, row + x1, std::uint8_t{255});
      }
    }
  }
  return mask;
}

std::vector<std::uint8_t> subject_of_mask_image(const Image& mask) {
  std::vector<std::uint8_t> subject(static_cast<std::size_t>(mask.width) * mask.height);
  for (std::size_t k = 0; k < subject.size(); ++k) {
    const std::uint8_t* p = &mask.rgba[4 * k];
    const bool white = p[0] + p[1] + p[2] >= 3 * 128;
    subject[k] = white && (!mask.has_alpha || p[3] >= 128) ? 255 : 0;
  }
  return subject;
}

Image compose_subject(const Image& photo, const SubjectMask& mask) {
  Image image = photo;
  if (!mask.empty()) {
    std::vector<std::uint8_t> alpha = rasterize_polygons(mask.polygons, photo.width, photo.height);
    if (mask.file_alpha.size() == alpha.size())
      for (std::size_t k = 0; k < alpha.size(); ++k) alpha[k] = std::max(alpha[k], mask.file_alpha[k]);
    for (std::size_t k = 0; k < alpha.size(); ++k) image.rgba[4 * k + 3] = alpha[k];
    image.has_alpha = true;
  }
  if (image.has_alpha) bleed_subject_colours(image);
  return image;
}

namespace {

/// Pixels this far outside any photo mean a broken file; beyond them the
/// rasteriser's crossings would overflow to inf and NaN.
constexpr double kMaxCoordinate = 1e7;

double coordinate(const json& value, const std::string& where) {
  if (!value.is_number()) throw InputError(where + " must be a number");
  const double x = value.get<double>();
  if (!std::isfinite(x)) throw InputError(where + " is not finite");
  if (std::abs(x) > kMaxCoordinate) throw InputError(where + " is " + value.dump() + " pixels, outside any photo");
  return x;
}

} // namespace

SubjectMask parse_mask(const json& value, const std::string& where) {
  SubjectMask mask;
  const std::string name = where + "mask";
  if (value.is_string()) {
    mask.file_entry = value.get<std::string>();
    if (mask.file_entry.empty()) throw InputError(name + " is empty: it must name a file");
    return mask;
  }
  if (!value.is_object())
    throw InputError(name + " must be a file name or {\"file\": ..., \"polygons\": [[[x, y], ...], ...]}");
  if (value.contains("file")) {
    if (!value["file"].is_string() || value["file"].get<std::string>().empty())
      throw InputError(name + ".file must be a file name");
    mask.file_entry = value["file"].get<std::string>();
  }
  if (value.contains("polygons")) {
    const json& polygons = value["polygons"];
    if (!polygons.is_array()) throw InputError(name + ".polygons must be an array of polygons");
    std::size_t total = 0;
    for (std::size_t k = 0; k < polygons.size(); ++k) {
      const std::string at = name + " polygon " + std::to_string(k);
      const json& points = polygons[k];
      if (!points.is_array() || points.size() < 3) throw InputError(at + " must be an array of at least 3 points");
      total += points.size();
      if (total > kMaxMaskPoints)
        throw InputError(at + ": the mask's polygons have more than " + std::to_string(kMaxMaskPoints) +
                         " points in all; simplify the outline");
      MaskPolygon polygon;
      for (std::size_t j = 0; j < points.size(); ++j) {
        const std::string point = at + " point " + std::to_string(j);
        if (!points[j].is_array() || points[j].size() != 2) throw InputError(point + " must be [x, y]");
        polygon.emplace_back(coordinate(points[j][0], point), coordinate(points[j][1], point));
      }
      mask.polygons.push_back(std::move(polygon));
    }
  }
  return mask;
}

json mask_to_json(const SubjectMask& mask) {
  if (mask.empty()) return nullptr;
  if (mask.polygons.empty()) return mask.file_entry;
  json out = json::object();
  if (!mask.file_entry.empty()) out["file"] = mask.file_entry;
  json polygons = json::array();
  for (const MaskPolygon& polygon : mask.polygons) {
    json points = json::array();
    // A tenth of a pixel is finer than any hand draws; the file stays readable.
    for (const auto& p : polygon) points.push_back({std::round(p.x() * 10) / 10, std::round(p.y() * 10) / 10});
    polygons.push_back(points);
  }
  out["polygons"] = polygons;
  return out;
}

void load_mask_file(SubjectMask& mask, int photo_width, int photo_height) {
  mask.file_alpha.clear();
  if (mask.file_entry.empty()) return;
  std::error_code ec;
  if (!std::filesystem::exists(mask.file_path, ec)) throw IoError(mask.file_path + ": mask not found");
  const std::string bytes = read_file(mask.file_path, "mask");
  // The header's size first: a mask of the wrong size is refused before it is decoded.
  const auto [width, height] = photo_size(mask.file_path, bytes);
  if (width != photo_width || height != photo_height)
    throw InputError(mask.file_path + ": the mask is " + std::to_string(width) + " x " + std::to_string(height) +
                     " pixels, but the photo is " + std::to_string(photo_width) + " x " +
                     std::to_string(photo_height));
  mask.file_alpha = subject_of_mask_image(decode_image(mask.file_path, bytes));
}

} // namespace morphotex::io
