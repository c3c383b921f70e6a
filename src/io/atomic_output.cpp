#include "io/atomic_output.h"

#include "core/error.h"
#include "io/read_file.h"

#include <fcntl.h>
#include <stdio.h>
#include <sys/file.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <sstream>

namespace fs = std::filesystem;

namespace morphotex::io {

namespace {

constexpr const char* kMarkerFormat = "morphotex output 2";
constexpr const char* kEarlierMarkerFormat = "morphotex output 1";

std::string errno_text(int error) { return std::strerror(error); }

/// A failed write is the machine's doing (disk full, permissions), not the input's.
[[noreturn]] void fail(const std::string& path, const std::string& what, int error) {
  throw EnvironmentError(path + ": " + what + " (" + errno_text(error) + ")");
}

/// 16 hex digits from the kernel's random source: a temporary name nobody can
/// guess, so that nothing can be planted under it beforehand.
std::string random_token() {
  std::uint64_t bits = 0;
  auto* bytes = reinterpret_cast<unsigned char*>(&bits);
  std::size_t got = 0;
  while (got < sizeof bits) {
    const ssize_t n = ::getrandom(bytes + got, sizeof bits - got, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) fail("getrandom", "cannot make a temporary name", errno);
    got += static_cast<std::size_t>(n);
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016" PRIx64, bits);
  return text;
}

constexpr const char* kTemporaryInfix = ".tmp-";

/// Closes a descriptor on every way out; holds a lock while open.
struct Descriptor {
  int fd = -1;
  Descriptor() = default;
  explicit Descriptor(int f) : fd(f) {}
  Descriptor(const Descriptor&) = delete;
  Descriptor& operator=(const Descriptor&) = delete;
  Descriptor(Descriptor&& o) noexcept : fd(std::exchange(o.fd, -1)) {}
  ~Descriptor() {
    if (fd >= 0) ::close(fd);
  }
};

/// An exclusive lock on a folder while a run works in or on it: how a later
/// run tells a live run's temporary folder from a dead one's, whatever the
/// process ids (a container's first process always has the same).
Descriptor lock_folder(const fs::path& dir, bool wait) {
  Descriptor d(::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_NOFOLLOW | O_CLOEXEC));
  if (d.fd < 0) return d;
  if (::flock(d.fd, LOCK_EX | (wait ? 0 : LOCK_NB)) != 0) return Descriptor();
  return d;
}

void fsync_path(const fs::path& path, bool directory) {
  const int fd = ::open(path.c_str(), (directory ? O_DIRECTORY : 0) | O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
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

/// FNV-1a over a file's bytes: enough to see that a file was edited (this
/// guards against mistakes, not against an adversary who may write the folder).
std::optional<std::uint64_t> content_hash(const fs::path& path) {
  Descriptor file(::open(path.c_str(), O_RDONLY | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC));
  if (file.fd < 0) return std::nullopt;
  struct stat info {};
  if (::fstat(file.fd, &info) != 0 || !S_ISREG(info.st_mode)) return std::nullopt;
  std::uint64_t hash = 14695981039346656037ull;
  char buffer[1 << 16];
  while (true) {
    const ssize_t n = ::read(file.fd, buffer, sizeof buffer);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) return std::nullopt;
    if (n == 0) break;
    for (ssize_t k = 0; k < n; ++k) hash = (hash ^ static_cast<unsigned char>(buffer[k])) * 1099511628211ull;
  }
  return hash;
}

/// What a marker says of its folder.
struct Marker {
  int format = 0;                   ///< 2 today; 1 for the release that listed names only
  std::string token;                ///< the random suffix of the temporary name the folder was made under
  struct Entry {
    std::uint64_t size = 0;
    std::uint64_t hash = 0;
  };
  std::map<std::string, Entry> files; ///< name -> size and hash (format 2)
};

/// The marker of `dir`, or nullopt when it has none of ours.
std::optional<Marker> read_marker(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_regular_file(fs::symlink_status(dir / kResultMarker, ec))) return std::nullopt; // a link is not ours
  std::string text;
  try {
    text = read_file((dir / kResultMarker).string(), "marker", kMaxJsonBytes);
  } catch (const Error&) {
    return std::nullopt;
  }
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line)) return std::nullopt;
  Marker marker;
  if (line == kEarlierMarkerFormat) {
    marker.format = 1;
    return marker;
  }
  if (line != kMarkerFormat) return std::nullopt;
  marker.format = 2;
  if (!std::getline(in, line) || line.rfind("token ", 0) != 0) return std::nullopt;
  marker.token = line.substr(6);
  while (std::getline(in, line)) {
    // SIZE HASH NAME: the name last, so that it may hold spaces.
    std::istringstream fields(line);
    Marker::Entry entry;
    std::string hash;
    if (!(fields >> entry.size >> hash)) return std::nullopt;
    entry.hash = std::strtoull(hash.c_str(), nullptr, 16);
    std::string name;
    std::getline(fields >> std::ws, name);
    if (name.empty()) return std::nullopt;
    marker.files[name] = entry;
  }
  return marker;
}

void write_marker(const fs::path& dir, const std::string& token, const std::vector<std::string>& names) {
  std::string text = std::string(kMarkerFormat) + "\ntoken " + token + "\n";
  for (const auto& name : names) {
    const fs::path file = dir / name;
    std::error_code ec;
    const auto hash = content_hash(file);
    if (!hash) fail(file.string(), "cannot read back what was written", errno ? errno : EIO);
    char line[64];
    std::snprintf(line, sizeof line, "%" PRIuMAX " %016" PRIx64 " ", static_cast<std::uintmax_t>(fs::file_size(file, ec)),
                  *hash);
    text += line + name + "\n";
  }
  write_file((dir / kResultMarker).string(), text);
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

/// Why the folder at `dir` (a real folder, not empty) may not be replaced.
std::string why_not_ours(const fs::path& dir) {
  const auto marker = read_marker(dir);
  if (!marker)
    return "exists and is not an earlier morphotex output (no " + std::string(kResultMarker) + "); refusing to replace it";
  if (marker->format < 2)
    return "was written by an earlier release of morphotex that did not record what it wrote, so edits to it "
           "cannot be told apart; remove it or choose another output folder";
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name == kResultMarker) continue;
    const auto listed = marker->files.find(name);
    if (listed == marker->files.end())
      return "holds " + name + ", which morphotex did not write there; move it or choose another output folder";
    const auto status = entry.symlink_status(ec);
    const auto hash = fs::is_regular_file(status) ? content_hash(entry.path()) : std::nullopt;
    if (!hash || *hash != listed->second.hash || fs::file_size(entry.path(), ec) != listed->second.size)
      return "holds " + name + ", changed since morphotex wrote it; move it or choose another output folder";
  }
  if (ec) return "cannot be listed (" + ec.message() + ")";
  return {};
}

} // namespace

void write_file(const std::string& path, std::string_view bytes) {
  // O_NOFOLLOW: a link planted under the name is refused, never written through.
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0644);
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
  const fs::path parent = fs::absolute(path).parent_path();
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) throw EnvironmentError(path + ": cannot write (no folder " + parent.string() + ")");
  // Claimed exclusively under a name nobody can guess: `write` fills a file
  // that is ours, never one a link points to.
  std::string temporary;
  for (int attempt = 0;; ++attempt) {
    temporary = path + kTemporaryInfix + random_token();
    const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd >= 0) {
      ::close(fd);
      break;
    }
    if (errno != EEXIST || attempt == 8) fail(path, "cannot write", errno);
  }
  try {
    write(temporary);
    // A file replaced keeps its permissions (a private scene stays private).
    struct stat existing {};
    if (::stat(path.c_str(), &existing) == 0 && S_ISREG(existing.st_mode))
      ::chmod(temporary.c_str(), existing.st_mode & 07777);
    fsync_path(temporary, false);
    if (::rename(temporary.c_str(), path.c_str()) != 0) fail(path, "cannot write", errno);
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
  if (fs::is_symlink(status)) return "is a symbolic link; give the folder it points to, or another name";
  if (!fs::is_directory(status)) return "exists and is not a folder";
  if (fs::is_empty(target, ec)) return {};
  return why_not_ours(target);
}

void check_output_folder(const std::string& dir) {
  const fs::path target = clean_target(dir);
  if (const std::string why = why_not_replaceable(dir); !why.empty()) throw InputError(dir + ": " + why);
  const fs::path parent = target.parent_path();
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) throw InputError(dir + ": the folder above it does not exist");
  // The one sure test that the folder can be written: make a folder beside it.
  const fs::path probe = target.string() + kTemporaryInfix + random_token() + "-probe";
  if (::mkdir(probe.c_str(), 0755) != 0)
    throw EnvironmentError(dir + ": cannot write beside it (" + errno_text(errno) + ")");
  ::rmdir(probe.c_str());
}

std::vector<std::string> remove_interrupted_leftovers(const std::string& dir) {
  const fs::path target = clean_target(dir);
  const std::string prefix = target.filename().string() + kTemporaryInfix;
  std::vector<std::string> removed;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(target.parent_path(), ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0 || entry.is_symlink(ec) || !entry.is_directory(ec)) continue;
    std::string token = name.substr(prefix.size());
    const bool earlier = token.size() > 4 && token.compare(token.size() - 4, 4, ".old") == 0;
    if (earlier) token.resize(token.size() - 4);
    // Ours only if its marker records the very name it was made under: a
    // user's copy named like a temporary folder (out.tmp-2026-12-18) is not.
    const auto marker = read_marker(entry.path());
    if (!marker || marker->format < 2 || marker->token != token) continue;
    const Descriptor lock = lock_folder(entry.path(), false);
    if (lock.fd < 0) continue; // a live run holds it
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
  // Whether DIR may be replaced is checked at the swap (callers check before their work too):
  // checking here as well would only read and hash the earlier result once more.

  const std::string token = random_token();
  const fs::path temporary = target.string() + kTemporaryInfix + token;
  if (::mkdir(temporary.c_str(), 0755) != 0)
    throw EnvironmentError(dir + ": cannot create a folder beside it (" + errno_text(errno) + ")");
  const Descriptor lock = lock_folder(temporary, true); // ours while this run lives
  if (lock.fd < 0) {
    const int error = errno;
    ::rmdir(temporary.c_str());
    fail(dir, "cannot lock a folder beside it", error);
  }
  bool temporary_is_ours = true; // false once it holds the user's earlier folder and it could not go back
  try {
    write_marker(temporary, token, {}); // ours from the start, so that a later run may clean it up
    fill(temporary.string());
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(temporary)) {
      const std::string name = entry.path().filename().string();
      if (name == kResultMarker) continue;
      if (!entry.is_regular_file() || entry.is_symlink())
        throw EnvironmentError(dir + ": " + name + " is not a plain file (a bug; please report it)");
      names.push_back(name);
    }
    std::sort(names.begin(), names.end());
    write_marker(temporary, token, names);
    fsync_tree(temporary);

    // Checked again now: something put into DIR while the result was made is refused, never deleted.
    if (const std::string why = why_not_replaceable(dir); !why.empty()) throw InputError(dir + ": " + why);
    if (!fs::exists(fs::symlink_status(target, ec))) {
      if (::rename(temporary.c_str(), target.c_str()) != 0) fail(dir, "cannot move the result into place", errno);
    } else if (exchange(temporary, target)) {
      // The earlier folder is now under the temporary name: what it holds
      // must still be what was checked, or it goes back untouched.
      if (const std::string why = fs::is_empty(temporary, ec) ? std::string() : why_not_ours(temporary);
          !why.empty()) {
        if (!exchange(temporary, target)) {
          // DIR was moved meanwhile: the earlier folder stays where it is, named, never removed.
          temporary_is_ours = false;
          throw InputError(dir + ": " + why + "; the earlier folder is now " + temporary.string());
        }
        throw InputError(dir + ": " + why);
      }
      remove_tree(temporary);
    } else if (errno != EINVAL && errno != ENOSYS && errno != EOPNOTSUPP) {
      fail(dir, "cannot move the result into place", errno); // not a file system without the exchange
    } else {
      // No atomic exchange on this file system: move the earlier folder aside
      // first, under the name its own marker records, so that a run killed in
      // between leaves a folder the next run recognises and puts back.
      const auto earlier = read_marker(target);
      const fs::path old = target.string() + kTemporaryInfix + (earlier ? earlier->token : random_token()) + ".old";
      const Descriptor old_lock = lock_folder(target, true);
      if (!earlier) {
        if (::rmdir(target.c_str()) != 0) fail(dir, "cannot replace the earlier (empty) folder", errno);
      } else if (::rename(target.c_str(), old.c_str()) != 0) {
        fail(dir, "cannot replace the earlier result", errno);
      }
      // Checked again, moved aside: a file put in meanwhile sends it back.
      if (const std::string why = earlier ? why_not_ours(old) : std::string(); !why.empty()) {
        ::rename(old.c_str(), target.c_str());
        throw InputError(dir + ": " + why);
      }
      if (::rename(temporary.c_str(), target.c_str()) != 0) {
        const int error = errno;
        if (earlier) ::rename(old.c_str(), target.c_str());
        fail(dir, "cannot move the result into place", error);
      }
      if (earlier) remove_tree(old);
    }
    fsync_path(parent, true);
  } catch (...) {
    if (temporary_is_ours) remove_tree(temporary);
    throw;
  }
}

} // namespace morphotex::io
