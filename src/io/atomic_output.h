#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace morphotex::io {

/// The file morphotex writes into every output folder it makes: its first
/// line names the format, the second the random token of the temporary name
/// the folder was made under, the others every file it was made with (size,
/// hash, name). A folder is replaced only when everything in it is listed
/// there, unchanged.
inline constexpr const char* kResultMarker = ".morphotex-result";

/// Writes `bytes` to `path` (created or truncated; never through a symbolic
/// link), checking every write and
/// the close. Not flushed to disk by itself: write_atomically and
/// write_folder_atomically fsync what they put in place, once.
/// \throw EnvironmentError naming `path` (a full disk, no permission)
void write_file(const std::string& path, std::string_view bytes);

/// Calls write(temporary) with a temporary file beside `path` (created
/// exclusively under a random name, so never a file a link points to), fsyncs
/// it and renames it to `path`. On failure the temporary is removed and `path` is untouched.
/// \throw EnvironmentError naming `path`
void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write);

/// Writes `bytes` to `path` atomically (write_file, then rename).
void write_file_atomically(const std::string& path, std::string_view bytes);

/// Why `dir` may not be replaced by an output folder, or empty when it may:
/// it does not exist, is empty, or is an earlier output folder whose marker
/// lists everything in it with the size and hash it was written with.
[[nodiscard]] std::string why_not_replaceable(const std::string& dir);

/// Refuses, before any work, an output folder that cannot be written or
/// would lose something when replaced: an empty name, a file, a folder that
/// is not an earlier output, a missing or read-only folder above it.
/// \throw InputError or EnvironmentError naming `dir`
void check_output_folder(const std::string& dir);

/// Fills a fresh temporary folder beside `dir` with fill(temporary), writes
/// the marker, fsyncs everything, then puts it in place of `dir` so that at
/// every instant `dir` is either the earlier folder or the new one (an atomic
/// exchange of the two names), and removes the earlier one. Whether `dir`
/// may be replaced is checked just before and after the exchange: a file put
/// into it meanwhile refuses the swap. Leftovers of interrupted runs beside `dir` are removed
/// first. On failure nothing of `dir` changes and
/// the temporary folder is removed.
/// \throw InputError when `dir` may not be replaced, EnvironmentError when it cannot be written
void write_folder_atomically(const std::string& dir, const std::function<void(const std::string&)>& fill);

/// Removes the temporary folders that interrupted runs left beside `dir`:
/// `NAME.tmp-TOKEN` (or `NAME.tmp-TOKEN.old`) whose marker records that same
/// TOKEN and that no live run holds locked. Anything else that merely looks
/// like one is left alone.
/// \return the names removed
std::vector<std::string> remove_interrupted_leftovers(const std::string& dir);

} // namespace morphotex::io
