#include "core/param_table.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace morphotex::core {

namespace {

constexpr double kHuge = 1e300; // finite: every value a file or flag gives is checked as a number

// beta and epsilon say why their bounds are what they are (solver.cpp).
std::string beta_rule(double beta) {
  try {
    check_weight_params(beta, PhotoParams{}.epsilon);
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

std::string epsilon_rule(double epsilon) {
  try {
    check_weight_params(PhotoParams{}.beta, epsilon);
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

// clang-format off
// key, flag, older flag, help, field, low, high, low open, automatic, saved, slider {label, min, max, log, format, hint}
const std::array kTable = {
  ParamInfo{"alpha", "--alpha", "", "Photo term weight in [0, 1]; 0 keeps the shape", &SolverParams::alpha,
         0, 1, false, {}, ParamSaved::Always,
         {"alpha", 0, 1, false, "%.3f",
          "How far the shape follows the photo: E = (1 - alpha) E_detail + alpha E_photo (the paper's Eq. 1).\n"
          "0 keeps the mesh's shape (texture only); towards 1 the features pull harder than the detail resists."}},
  ParamInfo{"beta", "--beta", "", "Exponent of the geodesic distance in the camera weights", &PhotoParams::beta,
         0, kMaxBeta, true, {}, ParamSaved::Always,
         {"beta", 0.25, 6, false, "%.2f",
          "How local each vertex's camera is: weights 1 / (epsilon + D^beta), D the geodesic distance\n"
          "to a feature. Larger beta: the nearest features dominate; smaller: all features blend."},
         &beta_rule},
  ParamInfo{"epsilon", "--epsilon", "", "Regulariser of the camera weights, in bounding-box diagonals^beta",
         &PhotoParams::epsilon, kMinEpsilon, kHuge, false, {}, ParamSaved::Always,
         {"epsilon", 1e-4, 1, true, "%.4f",
          "Regulariser of the camera weights (in bounding-box diagonals^beta): the weight a feature's\n"
          "own vertex gets is 1 / epsilon. Smaller: cameras pass closer through their features."},
         &epsilon_rule},
  ParamInfo{"silhouette", "--outline", "--silhouette",
         "Weight of the outline term: the mesh's contour pulled onto the photo subject's outline (its alpha), "
         "relative to all features together (used when the photo has an alpha channel or a mask); 0 turns it off",
         &PhotoParams::outline, 0, kMaxSilhouette, false, {}, ParamSaved::Always,
         {"outline", 0, 4, false, "%.2f",
          "Pulls the mesh's contour onto the photo subject's outline (its alpha);\n"
          "1 weighs the outline as much as all features together, 0 turns it off"}},
  ParamInfo{"silhouette_max_pairs", "--outline-max-pairs", "--silhouette-max-pairs",
         "The outline term's most pairs per step: contour vertices pulled, spread along the contour (more fit the "
         "outline closer, each costs the deformation a column)",
         &PhotoParams::outline_max_pairs, 1, kMaxOutlinePairs, false, {}, ParamSaved::WhenChanged,
         {"outline pairs", 8, 1024, true, "%d",
          "The most contour vertices the outline pulls per step, spread along it (default 64).\n"
          "More fit the outline closer where there are many features; each costs the deformation a column."}},
  ParamInfo{"iterations", "--iterations", "", "Maximum alternation steps", &SolverParams::iterations,
         1, 1e6, false, {}, ParamSaved::Always,
         {"iterations", 1, 200, false, "%d", "The iteration limit: the alternation stops here if it has not converged"}},
  ParamInfo{"tolerance", "--tolerance", "", "Relative energy change to stop at", &SolverParams::tolerance,
         0, kHuge, false, {}, ParamSaved::Always, {}},
  ParamInfo{"silhouette_reach", "--outline-reach", "",
         "Outline pairs farther apart than this fraction of the photo's diagonal are ignored (outliers)",
         &PhotoParams::outline_reach, 0, 1, true, {}, ParamSaved::WhenChanged, {}},
  ParamInfo{"silhouette_margin", "--silhouette-margin", "",
         "Pixels around the photo's alpha silhouette that still give texture; automatic: 5% of the photo's diagonal",
         &PhotoParams::silhouette_margin, 0, kMaxSilhouette, false, -1.0, ParamSaved::WhenChanged, {}},
  ParamInfo{"grazing_angle", "--grazing-angle", "", "Faces seen more obliquely than this many degrees stay untextured",
         &PhotoParams::grazing_angle_degrees, 0, 90, true, {}, ParamSaved::WhenChanged, {}},
  ParamInfo{"tikhonov", "--tikhonov", "", "Pull of each local camera towards the all-feature camera",
         &PhotoParams::tikhonov, 0, kHuge, false, {}, ParamSaved::WhenChanged, {}},
  ParamInfo{"bending", "--bending", "",
         "Bending stiffness, times the surface area (arap: turned curvature normals; sr-arap: rotation smoothness)",
         &SolverParams::bending, 0, kHuge, false, {}, ParamSaved::WhenChanged, {}},
  ParamInfo{"arap_iterations", "--arap-iterations", "", "Local/global rounds of the deformation per alternation step",
         &SolverParams::arap_iterations, 1, 1000, false, {}, ParamSaved::WhenChanged, {}},
  ParamInfo{"geodesic_tolerance", "--geodesic-tolerance", "",
         "Recompute the geodesic distances when the mean relative edge-length change exceeds this",
         &SolverParams::geodesic_tolerance, 0, kHuge, false, {}, ParamSaved::WhenChanged, {}},
};
// clang-format on

std::string number_text(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

} // namespace

double ParamInfo::get(const SolverParams& params, int photo) const {
  return std::visit(
      [&](auto member) -> double {
        using Owner = std::conditional_t<std::is_same_v<decltype(member), double PhotoParams::*> ||
                                             std::is_same_v<decltype(member), int PhotoParams::*>,
                                         PhotoParams, SolverParams>;
        if constexpr (std::is_same_v<Owner, PhotoParams>) return static_cast<double>(params.photo(photo).*member);
        else return static_cast<double>(params.*member);
      },
      field);
}

void ParamInfo::set(SolverParams& params, int photo, double value) const {
  std::visit(
      [&](auto member) {
        using Value = std::remove_reference_t<decltype(params.*member)>;
        const auto v = static_cast<Value>(std::is_integral_v<Value> ? std::round(value) : value);
        if constexpr (std::is_same_v<decltype(member), double PhotoParams::*> ||
                      std::is_same_v<decltype(member), int PhotoParams::*>) {
          if (photo == 0) {
            params.*member = v;
            return;
          }
          const auto k = static_cast<std::size_t>(photo);
          while (params.more_photos.size() < k) { // photo 0's settings, but not its camera
            params.more_photos.push_back(params);
            params.more_photos.back().known_camera.reset();
          }
          params.more_photos[k - 1].*member = v;
        } else {
          params.*member = v;
        }
      },
      field);
}

void ParamInfo::set_everywhere(SolverParams& params, double value) const {
  set(params, 0, value);
  if (scope() == ParamScope::Photo)
    for (std::size_t k = 0; k < params.more_photos.size(); ++k) set(params, static_cast<int>(k + 1), value);
}

std::string ParamInfo::range_text(bool with_automatic) const {
  std::string text = (low_open ? "(" : "[") + number_text(low) + ", " + number_text(high) + "]";
  if (automatic && with_automatic) text += " or " + number_text(*automatic) + " (automatic)";
  return text;
}

std::string ParamInfo::check(double value) const {
  if (rule) return rule(value);
  if (automatic && value == *automatic) return {};
  const bool inside = std::isfinite(value) && (low_open ? value > low : value >= low) && value <= high;
  if (!inside) return std::string(key) + " must be in " + range_text() + ", got " + number_text(value);
  if (integer() && value != std::round(value)) return std::string(key) + " must be a whole number, got " + number_text(value);
  return {};
}

std::span<const ParamInfo> param_table() { return kTable; }

const ParamInfo* find_param(std::string_view key) {
  for (const ParamInfo& info : kTable)
    if (info.key == key) return &info;
  return nullptr;
}

bool same_table_values(const SolverParams& a, const SolverParams& b, int photos) {
  for (const ParamInfo& info : kTable)
    for (int k = 0; k < (info.scope() == ParamScope::Photo ? photos : 1); ++k)
      if (info.get(a, k) != info.get(b, k)) return false;
  return true;
}

} // namespace morphotex::core
