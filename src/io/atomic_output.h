#pragma once

#include <functional>
#include <string>

namespace morphotex::io {

/// Calls write(temporary) with a temporary file name beside `path`, then
/// renames it to `path`. On failure the temporary is removed and `path` is untouched.
/// \throw IoError naming `path`
void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write);

/// Fills a fresh temporary folder beside `dir` with fill(temporary), then
/// swaps it in for `dir` (replacing an earlier result). On failure nothing of
/// `dir` changes and the temporary folder is removed.
/// \throw IoError naming `dir`
void write_folder_atomically(const std::string& dir, const std::function<void(const std::string&)>& fill);

} // namespace morphotex::io
