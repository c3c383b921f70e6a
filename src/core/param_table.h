#pragma once

#include "core/solver.h"

#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <variant>

namespace morphotex::core {

/// Who a setting belongs to: the whole solve, or each photo (PhotoParams).
enum class ParamScope { Solve, Photo };

/// Whether a saved scene writes a setting every time or only when it differs
/// from its default (scenes saved before it existed and after stay alike).
enum class ParamSaved { Always, WhenChanged };

/// How the viewer's Solver panel shows a setting; no label: not shown.
struct ParamSlider {
  std::string_view label;
  double min = 0, max = 1;
  bool logarithmic = false;
  std::string_view format = "%.3f";
  std::string_view hint; ///< the tooltip; empty: the parameter's help
};

/// One numeric setting, as every surface names it: the scene's "params" and
/// report.json's "params" (key), the command line (flag), the viewer
/// (slider). The table of these drives all of them, so that a new setting is
/// one line of param_table.cpp. Choices (the deformation mode, the global
/// camera, the linear solver) are not numbers and stay with their readers.
struct ParamInfo {
  using Field = std::variant<double PhotoParams::*, int PhotoParams::*, double SolverParams::*, int SolverParams::*>;

  std::string_view key;   ///< "beta": the key in a scene's and a report's "params"
  std::string_view flag;  ///< "--beta"
  std::string_view alias; ///< an older flag still accepted ("--silhouette"), or empty
  std::string_view help;  ///< one line, for --help
  Field field;
  double low = 0, high = 0; ///< the accepted range
  bool low_open = false;    ///< (low, high] rather than [low, high]
  /// A value outside the range that means "let the solver choose" (-1 for
  /// the silhouette margin), or none.
  std::optional<double> automatic;
  ParamSaved saved = ParamSaved::WhenChanged;
  ParamSlider slider;
  /// A parameter's own check in its own words (beta, epsilon), instead of the range's.
  std::string (*rule)(double) = nullptr;

  [[nodiscard]] ParamScope scope() const {
    return std::holds_alternative<double PhotoParams::*>(field) || std::holds_alternative<int PhotoParams::*>(field)
               ? ParamScope::Photo
               : ParamScope::Solve;
  }
  [[nodiscard]] bool integer() const {
    return std::holds_alternative<int PhotoParams::*>(field) || std::holds_alternative<int SolverParams::*>(field);
  }
  /// The value for photo `photo` (a solve-wide setting ignores it).
  [[nodiscard]] double get(const SolverParams& params, int photo = 0) const;
  /// Sets photo `photo`'s value, or the solve's; photo k > 0 gets its own
  /// PhotoParams (a copy of photo 0's) where it had none.
  void set(SolverParams& params, int photo, double value) const;
  /// Sets the value for the solve and every photo (a command-line flag).
  void set_everywhere(SolverParams& params, double value) const;
  /// The default, from SolverParams itself (never written twice).
  [[nodiscard]] double fallback() const { return get(SolverParams{}); }
  /// Empty when `value` is accepted, otherwise why not ("beta must be in ...").
  [[nodiscard]] std::string check(double value) const;
  /// "[0, 1]", "(0, 90]" or, with the automatic value, "[0, 1e+06] or -1 (automatic)".
  [[nodiscard]] std::string range_text(bool with_automatic = true) const;
};

/// Every numeric setting, in the order the Solver panel shows its sliders.
[[nodiscard]] std::span<const ParamInfo> param_table();

/// The entry with this key, or nullptr.
[[nodiscard]] const ParamInfo* find_param(std::string_view key);

/// Whether two settings differ in any table entry (for any of `photos` photos).
[[nodiscard]] bool same_table_values(const SolverParams& a, const SolverParams& b, int photos);

} // namespace morphotex::core
