#pragma once

#include "core/param_table.h"

#include <CLI/CLI.hpp>

#include <string>
#include <utility>

namespace morphotex::cli {

/// One strict reading of the numbers and sizes flags take: the whole text is
/// the value (no trailing junk), finite, in range; nothing wraps.

/// "WxH" (or "WXH") with both sides plain decimal integers within the bounds.
/// \throw InputError "FLAG: expected WxH between AxB and CxD, got 'TEXT'"
[[nodiscard]] std::pair<int, int> parse_size(const std::string& flag, const std::string& text, int min_width,
                                             int min_height, int max_width, int max_height);

/// A CLI11 check: a finite decimal number in [low, high] ("nan", "inf", "1e999"
/// and "3abc" refused).
[[nodiscard]] CLI::Validator finite_in(double low, double high);

/// A CLI11 check of a setting of core::param_table(): a finite decimal number
/// its entry accepts. "expected a number in [0, 1], got 1.5 (photo term
/// weight ...)", or the entry's own rule in its own words.
[[nodiscard]] CLI::Validator param_value(const core::ParamInfo& info);

/// A number as the messages and --help print it: 0.01, 1e+06.
[[nodiscard]] std::string number_text(double x);

} // namespace morphotex::cli
