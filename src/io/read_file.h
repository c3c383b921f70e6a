#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <string>
#include <string_view>

namespace morphotex::io {

/// The most bytes read_file takes by default: a mesh of tens of millions of faces.
inline constexpr std::uint64_t kMaxFileBytes = std::uint64_t{4} << 30;
/// The most bytes of a JSON document (scene, autosave, marker) or of the recent-files list.
inline constexpr std::uint64_t kMaxJsonBytes = std::uint64_t{256} << 20;
/// The deepest nesting a JSON document may have: scenes nest four levels.
inline constexpr int kMaxJsonDepth = 64;

/// The whole file's bytes. Only a regular file is read (never a FIFO, a
/// device or a folder, which could block or never end), and only up to
/// `max_bytes`, checked before reading.
/// \param what what the file is, for the message ("photo", "mesh", "scene file")
/// \throw IoError "PATH: cannot open the WHAT", "is not a regular file", "is too large", "cannot read the WHAT"
[[nodiscard]] std::string read_file(const std::string& path, const std::string& what,
                                    std::uint64_t max_bytes = kMaxFileBytes);

/// Parses a JSON document after checking that it nests at most kMaxJsonDepth
/// levels (deeper documents overflow the stack of the JSON library's
/// recursive parser and printer).
/// \throw InputError "PATH: not valid JSON (...)" or "PATH: nested deeper than 64 levels"
[[nodiscard]] nlohmann::json parse_json(const std::string& path, std::string_view text);

} // namespace morphotex::io
