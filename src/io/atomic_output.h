#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace morphotex::io {

/// The file morphotex writes into every output folder it makes: its first
/// line names the format, the others every file the folder was made with.
/// A folder is replaced only when it has this marker and nothing else that
/// the marker does not list.
inline constexpr const char* kResultMarker = ".morphotex-result";

/// Writes `bytes` to `path` (created or truncated), checking every write and
/// the close. Not flushed to disk by itself: write_atomically and
/// write_folder_atomically fsync what they put in place, once.
/// \throw EnvironmentError naming `path` (a full disk, no permission)
void write_file(const std::string& path, std::string_view bytes);

/// Calls write(temporary) with a temporary file name beside `path`, fsyncs it
/// and renames it to `path`. On failure the temporary is removed and `path` is untouched.
/// \throw EnvironmentError naming `path`
void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write);

/// Writes `bytes` to `path` atomically (write_file, then rename).
void write_file_atomically(const std::string& path, std::string_view bytes);

/// Why `dir` may not be replaced by an output folder, or empty when it may:
/// it does not exist, is empty, or is an earlier output folder (its marker
/// lists everything in it, or it is a result of an earlier release: a
/// report.json with "N", "P" and "iterations" beside only the files that
/// release wrote).
[[nodiscard]] std::string why_not_replaceable(const std::string& dir);

/// Refuses, before any work, an output folder that cannot be written or
/// would lose something when replaced: an empty name, a file, a folder that
/// is not an earlier output, a missing or read-only folder above it.
/// \throw InputError or EnvironmentError naming `dir`
void check_output_folder(const std::string& dir);

/// Fills a fresh temporary folder beside `dir` with fill(temporary), writes
/// the marker, fsyncs everything, then puts it in place of `dir` so that at
/// every instant `dir` is either the earlier folder or the new one (an atomic
/// exchange of the two names), and removes the earlier one. Leftovers of
/// interrupted runs beside `dir` (temporary folders of processes that no
/// longer exist) are removed first. On failure nothing of `dir` changes and
/// the temporary folder is removed.
/// \throw InputError when `dir` may not be replaced, EnvironmentError when it cannot be written
void write_folder_atomically(const std::string& dir, const std::function<void(const std::string&)>& fill);

/// Removes the temporary folders that interrupted runs left beside `dir`
/// (`NAME.tmp-PID-K`, `NAME.tmp-PID-K.old` with no process PID alive).
/// \return the names removed
std::vector<std::string> remove_interrupted_leftovers(const std::string& dir);

} // namespace morphotex::io
