#include "io/atomic_output.h"

#include "core/error.h"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <sstream>

namespace fs = std::filesystem;

namespace morphotex::io {

namespace {

constexpr const char* kMarkerFormat = "morphotex output 1";

std::string unique_suffix() {
  static std::atomic<unsigned> counter{0};
  return ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}

std::string errno_text(int error) { return std::strerror(error); }

/// A failed write is the machine's doing (disk full, permissions), not the input's.
[[noreturn]] void fail(const std::string& path, const std::string& what, int error) {
  throw EnvironmentError(path + ": " + what + " (" + errno_text(error) + ")");
}

void fsync_path(const fs::path& path, bool directory) {
  const int fd = ::open(path.c_str(), (directory ? O_DIRECTORY : 0) | O_RDONLY | O_CLOEXEC);
  if (fd < 0) fail(path.string(), "cannot open to flush", errno);
  const int result = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  // Some file systems cannot fsync a folder; a failed file fsync is a lost write.
  if (result != 0 && !(directory && (error == EINVAL || error == EROFS))) fail(path.string(), "cannot flush", error);
}

void fsync_tree(const fs::path& root) {
  for (const auto& entry : fs::recursive_directory_iterator(root)) {
    if (entry.is_symlink()) continue;
    fsync_path(entry.path(), entry.is_directory());
  }
  fsync_path(root, true);
}

/// The names the marker lists, or nullopt when `dir` has no marker of ours.
std::optional<std::set<std::string>> marker_listing(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(dir / kResultMarker, ec))) return std::nullopt;
  std::ifstream in(dir / kResultMarker);
  std::string line;
  if (!in || !std::getline(in, line) || line != kMarkerFormat) return std::nullopt;
  std::set<std::string> names;
  while (std::getline(in, line))
    if (!line.empty()) names.insert(line);
  return names;
}

void write_marker(const fs::path& dir, const std::vector<std::string>& names) {
  std::string text = std::string(kMarkerFormat) + "\n";
  for (const auto& n : names) text += n + "\n";
  write_file((dir / kResultMarker).string(), text);
}

/// A result folder of the release before the marker: report.json with its
/// keys, and besides it only result.obj, result.mtl, preview.png and the photo
/// result.mtl names.
bool is_legacy_result(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(dir / "report.json", ec))) return false;
  std::ifstream report(dir / "report.json");
  if (!report) return false;
  const nlohmann::json doc = nlohmann::json::parse(report, nullptr, false);
  if (!doc.is_object() || !doc.contains("N") || !doc.contains("P") || !doc.contains("iterations")) return false;
  std::set<std::string> allowed = {"report.json", "result.obj", "result.mtl", "preview.png"};
  if (fs::is_regular_file(fs::symlink_status(dir / "result.mtl", ec))) {
    std::ifstream mtl(dir / "result.mtl");
    for (std::string line; std::getline(mtl, line);)
      if (line.rfind("map_Kd ", 0) == 0) allowed.insert(line.substr(7));
  }
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (!entry.is_regular_file() || !allowed.count(entry.path().filename().string())) return false;
  return !ec;
}

/// Makes every folder of a tree writable so that it can be removed (an
/// earlier result a user made read-only is still ours to replace).
void remove_tree(const fs::path& root) {
  std::error_code ec;
  if (fs::is_directory(fs::symlink_status(root, ec))) {
    fs::permissions(root, fs::perms::owner_all, fs::perm_options::add, ec);
    for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::recursive_directory_iterator();
         it.increment(ec))
      if (it->is_directory() && !it->is_symlink())
        fs::permissions(it->path(), fs::perms::owner_all, fs::perm_options::add, ec);
  }
  fs::remove_all(root, ec);
}

/// Exchanges two names atomically (Linux renameat2 RENAME_EXCHANGE).
/// \return false where the file system cannot (then errno says why)
bool exchange(const fs::path& a, const fs::path& b) {
#ifdef SYS_renameat2
  constexpr unsigned kRenameExchange = 2; // RENAME_EXCHANGE from <linux/fs.h>
  return ::syscall(SYS_renameat2, AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), kRenameExchange) == 0;
#else
  errno = ENOSYS;
  return false;
#endif
}

fs::path clean_target(const std::string& dir) {
  if (dir.empty()) throw InputError("the output folder's name is empty");
  const fs::path target = fs::absolute(fs::path(dir)).lexically_normal();
  return target.has_filename() ? target : target.parent_path();
}

} // namespace

void write_file(const std::string& path, std::string_view bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail(path, "cannot create", errno);
  const char* data = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, data, left);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int error = n < 0 ? errno : ENOSPC;
      ::close(fd);
      fail(path, "cannot write", error);
    }
    data += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::close(fd) != 0) fail(path, "cannot write", errno);
}

void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  const std::string temporary = path + unique_suffix();
  try {
    write(temporary);
    fsync_path(temporary, false);
    if (::rename(temporary.c_str(), path.c_str()) != 0) fail(path, "cannot write", errno);
    const fs::path parent = fs::absolute(path).parent_path();
    fsync_path(parent, true);
  } catch (...) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
  write_atomically(path, [&](const std::string& temporary) { write_file(temporary, bytes); });
}

std::string why_not_replaceable(const std::string& dir) {
  const fs::path target = clean_target(dir);
  std::error_code ec;
  const auto status = fs::symlink_status(target, ec);
  if (!fs::exists(status)) return {};
  if (!fs::is_directory(status)) return "exists and is not a folder";
  if (fs::is_empty(target, ec)) return {};
  if (const auto listed = marker_listing(target)) {
    for (const auto& entry : fs::directory_iterator(target, ec)) {
      const std::string name = entry.path().filename().string();
      if (name != kResultMarker && !listed->count(name))
        return "holds " + name + ", which morphotex did not write there; move it or choose another output folder";
    }
    return {};
  }
  if (is_legacy_result(target)) return {};
  return "exists and is not an earlier morphotex output (no " + std::string(kResultMarker) +
         "); refusing to replace it";
}

void check_output_folder(const std::string& dir) {
  const fs::path target = clean_target(dir);
  if (const std::string why = why_not_replaceable(dir); !why.empty()) throw InputError(dir + ": " + why);
  const fs::path parent = target.parent_path();
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) throw InputError(dir + ": the folder above it does not exist");
  // The one sure test that the folder can be written: make a folder beside it.
  const fs::path probe = target.string() + unique_suffix() + "-probe";
  if (::mkdir(probe.c_str(), 0755) != 0)
    throw EnvironmentError(dir + ": cannot write beside it (" + errno_text(errno) + ")");
  ::rmdir(probe.c_str());
}

std::vector<std::string> remove_interrupted_leftovers(const std::string& dir) {
  const fs::path target = clean_target(dir);
  const std::string prefix = target.filename().string() + ".tmp-";
  std::vector<std::string> removed;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(target.parent_path(), ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || !entry.is_directory() || entry.is_symlink()) continue;
    const std::string rest = name.substr(prefix.size()); // PID-K, PID-K.old or PID-K-probe
    char* end = nullptr;
    const long pid = std::strtol(rest.c_str(), &end, 10);
    if (end == rest.c_str() || *end != '-' || pid <= 0) continue;
    if (pid == ::getpid() || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue; // still running
    if (!marker_listing(entry.path())) continue; // not a folder of ours
    const bool earlier = rest.size() > 4 && rest.compare(rest.size() - 4, 4, ".old") == 0;
    // A run killed between the two renames of the fallback left DIR away: put it back.
    if (earlier && !fs::exists(fs::symlink_status(target, ec)) && ::rename(entry.path().c_str(), target.c_str()) == 0)
      continue;
    remove_tree(entry.path());
    removed.push_back(name);
  }
  return removed;
}

void write_folder_atomically(const std::string& dir, const std::function<void(const std::string&)>& fill) {
  const fs::path target = clean_target(dir);
  const fs::path parent = target.parent_path();
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) throw InputError(dir + ": the folder above it does not exist");
  remove_interrupted_leftovers(dir);
  if (const std::string why = why_not_replaceable(dir); !why.empty()) throw InputError(dir + ": " + why);

  const fs::path temporary = target.string() + unique_suffix();
  if (::mkdir(temporary.c_str(), 0755) != 0)
    throw EnvironmentError(dir + ": cannot create a folder beside it (" + errno_text(errno) + ")");
  try {
    write_marker(temporary, {}); // ours from the start, so that a later run may clean it up
    fill(temporary.string());
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(temporary))
      if (entry.path().filename() != kResultMarker) names.push_back(entry.path().filename().string());
    std::sort(names.begin(), names.end());
    write_marker(temporary, names);
    fsync_tree(temporary);

    if (!fs::exists(fs::symlink_status(target, ec))) {
      if (::rename(temporary.c_str(), target.c_str()) != 0) fail(dir, "cannot move the result into place", errno);
    } else if (exchange(temporary, target)) {
      remove_tree(temporary); // now the earlier folder
    } else {
      // No atomic exchange on this file system: move the earlier folder aside
      // first; a run killed in between leaves it as NAME.tmp-PID-K.old, which
      // the next run puts back.
      const fs::path old = target.string() + unique_suffix() + ".old";
      if (::rename(target.c_str(), old.c_str()) != 0) fail(dir, "cannot replace the earlier result", errno);
      if (::rename(temporary.c_str(), target.c_str()) != 0) {
        const int error = errno;
        ::rename(old.c_str(), target.c_str());
        fail(dir, "cannot move the result into place", error);
      }
      remove_tree(old);
    }
    fsync_path(parent, true);
  } catch (...) {
    remove_tree(temporary);
    throw;
  }
}

} // namespace morphotex::io
