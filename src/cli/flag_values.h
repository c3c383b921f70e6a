#pragma once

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

} // namespace morphotex::cli
