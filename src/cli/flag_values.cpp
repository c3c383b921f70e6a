#include "cli/flag_values.h"

#include "core/error.h"

#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace morphotex::cli {

namespace {

bool whole_int(std::string_view text, int& value) {
  if (text.empty() || text.front() == '+' || text.front() == '-') return false;
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), value);
  return error == std::errc() && end == text.data() + text.size();
}

} // namespace

std::pair<int, int> parse_size(const std::string& flag, const std::string& text, int min_width, int min_height,
                               int max_width, int max_height) {
  const auto x = text.find_first_of("xX");
  int w = 0, h = 0;
  const bool ok = x != std::string::npos && whole_int(std::string_view(text).substr(0, x), w) &&
                  whole_int(std::string_view(text).substr(x + 1), h) && w >= min_width && h >= min_height &&
                  w <= max_width && h <= max_height;
  if (!ok)
    throw InputError(flag + ": expected WxH between " + std::to_string(min_width) + "x" + std::to_string(min_height) +
                     " and " + std::to_string(max_width) + "x" + std::to_string(max_height) + ", got '" + text + "'");
  return {w, h};
}

CLI::Validator finite_in(double low, double high) {
  std::ostringstream description;
  description << "NUMBER in [" << low << ", " << high << "]";
  return CLI::Validator(
      [low, high](std::string& text) -> std::string {
        char* end = nullptr;
        const double x = text.empty() ? NAN : std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(x))
          return "expected a finite number, got '" + text + "'";
        if (x < low || x > high) {
          std::ostringstream out;
          out << "expected a number in [" << low << ", " << high << "], got " << text;
          return out.str();
        }
        return {};
      },
      description.str());
}

std::string number_text(double x) {
  std::ostringstream out;
  out << x;
  return out.str();
}

CLI::Validator param_value(const core::ParamInfo& info) {
  // What the setting is, from its help up to the first ':' or ';', for a refused value.
  std::string what(info.help.substr(0, info.help.find_first_of(":;(")));
  while (!what.empty() && what.back() == ' ') what.pop_back();
  if (!what.empty()) what[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(what[0])));
  return CLI::Validator(
      [&info, what](std::string& text) -> std::string {
        char* end = nullptr;
        const double x = text.empty() ? NAN : std::strtod(text.c_str(), &end);
        if (text.empty() || end != text.c_str() + text.size() || !std::isfinite(x))
          return "expected a finite number, got '" + text + "'";
        if (info.check(x).empty()) return {};
        if (info.rule) return info.check(x);
        return std::string("expected a ") + (info.integer() ? "whole " : "") + "number in " + info.range_text(false) +
               ", got " + text + " (" + what + ")";
      },
      "NUMBER in " + info.range_text(false));
}

} // namespace morphotex::cli
