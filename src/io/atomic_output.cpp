#include "io/atomic_output.h"

#include "core/error.h"

#include <unistd.h>

#include <atomic>
#include <filesystem>

namespace fs = std::filesystem;

namespace morphotex::io {

namespace {

std::string unique_suffix() {
  static std::atomic<unsigned> counter{0};
  return ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
}

} // namespace

void write_atomically(const std::string& path, const std::function<void(const std::string&)>& write) {
  const std::string temporary = path + unique_suffix();
  try {
    write(temporary);
    std::error_code ec;
    fs::rename(temporary, path, ec);
    if (ec) throw IoError(path + ": cannot write (" + ec.message() + ")");
  } catch (...) {
    std::error_code ignored;
    fs::remove(temporary, ignored);
    throw;
  }
}

void write_folder_atomically(const std::string& dir, const std::function<void(const std::string&)>& fill) {
  const fs::path target = fs::absolute(fs::path(dir)).lexically_normal();
  const fs::path target_clean = target.has_filename() ? target : target.parent_path();
  if (fs::exists(target_clean) && !fs::is_directory(target_clean))
    throw IoError(dir + ": exists and is not a folder");
  const fs::path parent = target_clean.parent_path();
  if (!fs::is_directory(parent)) throw IoError(dir + ": the folder above it does not exist");
  const fs::path temporary = target_clean.string() + unique_suffix();
  std::error_code ec;
  fs::create_directory(temporary, ec);
  if (ec) throw IoError(dir + ": cannot create a folder beside it (" + ec.message() + ")");
  try {
    fill(temporary.string());
    fs::path old;
    if (fs::exists(target_clean)) {
      old = target_clean.string() + unique_suffix() + ".old";
      fs::rename(target_clean, old, ec);
      if (ec) throw IoError(dir + ": cannot replace the earlier result (" + ec.message() + ")");
    }
    fs::rename(temporary, target_clean, ec);
    if (ec) {
      if (!old.empty()) fs::rename(old, target_clean);
      throw IoError(dir + ": cannot move the result into place (" + ec.message() + ")");
    }
    if (!old.empty()) fs::remove_all(old, ec);
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(temporary, ignored);
    throw;
  }
}

} // namespace morphotex::io
