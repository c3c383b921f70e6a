#include "io/read_file.h"

#include "core/error.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace morphotex::io {

namespace {

/// Closes a file descriptor on every way out.
struct Descriptor {
  int fd;
  ~Descriptor() {
    if (fd >= 0) ::close(fd);
  }
};

} // namespace

std::string read_file(const std::string& path, const std::string& what, std::uint64_t max_bytes) {
  // O_NONBLOCK: opening a FIFO with no writer must not wait for one.
  Descriptor file{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC)};
  if (file.fd < 0) {
    const int error = errno;
    if (error == ENOENT) throw IoError(path + ": cannot open the " + what + " (no such file)");
    throw IoError(path + ": cannot open the " + what + " (" + std::strerror(error) + ")");
  }
  struct stat info {};
  if (::fstat(file.fd, &info) != 0) throw IoError(path + ": cannot read the " + what);
  if (S_ISDIR(info.st_mode)) throw IoError(path + ": is a folder; the " + what + " must be a file");
  if (!S_ISREG(info.st_mode)) throw IoError(path + ": is not a regular file (a pipe or a device); the " + what + " must be one");
  const auto size = static_cast<std::uint64_t>(info.st_size);
  if (size > max_bytes)
    throw IoError(path + ": the " + what + " is too large (" + std::to_string(size) + " bytes, at most " +
                  std::to_string(max_bytes) + ")");
  std::string bytes(static_cast<std::size_t>(size), '\0');
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::read(file.fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw IoError(path + ": cannot read the " + what + " (" + std::strerror(errno) + ")");
    if (n == 0) break; // shrank while read: what is there
    done += static_cast<std::size_t>(n);
  }
  bytes.resize(done);
  return bytes;
}

nlohmann::json parse_json(const std::string& path, std::string_view text) {
  // One pass over the text, outside strings, counting open brackets.
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth)
        throw InputError(path + ": not valid JSON (nested deeper than " + std::to_string(kMaxJsonDepth) +
                         " levels at byte " + std::to_string(i) + ")");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    // parse_error, and out_of_range for a number beyond a double (1e400).
    throw InputError(path + ": not valid JSON (" + std::string(e.what()) + ")");
  }
}

} // namespace morphotex::io
