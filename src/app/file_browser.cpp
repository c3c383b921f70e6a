#include "app/file_browser.h"

#include "io/atomic_output.h"
#include "io/read_file.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace morphotex::app {

namespace {

std::string lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

/// `~` and `~/...` as a shell reads them.
fs::path expand_home(const std::string& typed) {
  const char* home = std::getenv("HOME");
  if (home && (typed == "~" || typed.rfind("~/", 0) == 0)) return fs::path(home) / typed.substr(std::min<std::size_t>(2, typed.size()));
  return typed;
}

} // namespace

bool path_inside(const fs::path& inner, const fs::path& outer) {
  std::error_code ec;
  const fs::path a = fs::weakly_canonical(inner, ec), b = fs::weakly_canonical(outer, ec);
  auto i = a.begin(), j = b.begin();
  for (; j != b.end(); ++i, ++j) {
    if (j->empty()) break; // a trailing separator: the last element
    if (i == a.end() || *i != *j) return false;
  }
  return true;
}

FileBrowser::FileBrowser(Mode mode, const fs::path& folder, std::vector<std::string> extensions)
    : mode_(mode), extensions_(std::move(extensions)) {
  for (auto& e : extensions_) e = lower(e);
  set_folder(folder);
}

void FileBrowser::set_folder(const fs::path& folder) {
  std::error_code ec;
  fs::path f = fs::absolute(folder.empty() ? fs::current_path(ec) : folder, ec).lexically_normal();
  while (!fs::is_directory(f, ec) && f.has_parent_path() && f.parent_path() != f) f = f.parent_path();
  folder_ = f;
  list();
}

void FileBrowser::up() {
  if (folder_.has_parent_path() && folder_.parent_path() != folder_) set_folder(folder_.parent_path());
}

void FileBrowser::protect(const fs::path& folder, std::string reason) {
  protected_.emplace_back(folder, std::move(reason));
}

bool FileBrowser::of_kind(const fs::path& path) const {
  if (extensions_.empty()) return true;
  const std::string ext = lower(path.extension().string());
  return std::find(extensions_.begin(), extensions_.end(), ext) != extensions_.end();
}

std::string FileBrowser::protected_reason(const fs::path& path) const {
  for (const auto& [folder, reason] : protected_)
    if (path_inside(path, folder)) return reason;
  return {};
}

void FileBrowser::list() {
  entries_.clear();
  listing_error_.clear();
  std::error_code ec;
  fs::directory_iterator it(folder_, fs::directory_options::skip_permission_denied, ec);
  if (ec) {
    listing_error_ = "cannot read " + folder_.string() + ": " + ec.message();
    return;
  }
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    if (ec) break;
    const std::string name = it->path().filename().string();
    if (name.empty() || name[0] == '.') continue;
    std::error_code type_error;
    const bool folder = it->is_directory(type_error);
    if (!folder && (mode_ == Mode::Folder || !of_kind(it->path()))) continue;
    Entry e{name, folder, 0};
    if (!folder) e.bytes = it->file_size(type_error);
    entries_.push_back(std::move(e));
  }
  std::sort(entries_.begin(), entries_.end(), [](const Entry& a, const Entry& b) {
    if (a.folder != b.folder) return a.folder;
    const std::string la = lower(a.name), lb = lower(b.name);
    return la != lb ? la < lb : a.name < b.name;
  });
}

FileBrowser::Choice FileBrowser::choose(const std::string& typed) const {
  Choice c;
  if (typed.empty()) {
    c.error = mode_ == Mode::Open ? "pick a file or type its name" : "type a name";
    return c;
  }
  fs::path path = expand_home(typed);
  if (path.is_relative()) path = folder_ / path;
  path = path.lexically_normal();
  if (path.filename().empty()) path = path.parent_path(); // "photos/"
  std::error_code ec;
  const bool is_folder = fs::is_directory(path, ec);
  if (mode_ != Mode::Folder && is_folder) {
    c.path = path;
    c.enter = true;
    return c;
  }
  switch (mode_) {
  case Mode::Open:
    if (!fs::exists(path, ec)) c.error = path.filename().string() + ": no such file in " + path.parent_path().string();
    else if (!of_kind(path)) c.error = path.filename().string() + " is not of a kind this asks for";
    else c.path = path;
    return c;
  case Mode::Save: {
    if (!extensions_.empty() && !of_kind(path)) path += extensions_.front();
    if (!fs::is_directory(path.parent_path(), ec)) {
      c.error = "no folder " + path.parent_path().string();
      return c;
    }
    if (const std::string why = protected_reason(path); !why.empty()) {
      c.error = why;
      return c;
    }
    if (fs::exists(path, ec)) c.warning = "replaces " + path.filename().string();
    c.path = path;
    return c;
  }
  case Mode::Folder:
    if (!is_folder && !fs::is_directory(path.parent_path(), ec)) {
      c.error = "no folder " + path.parent_path().string();
      return c;
    }
    if (const std::string why = protected_reason(path); !why.empty()) {
      c.error = why;
      return c;
    }
    if (is_folder) c.warning = path.filename().string() + " exists: replaced only if it holds an earlier result";
    c.path = path;
    return c;
  }
  return c;
}

RecentFiles::RecentFiles(fs::path store) : store_(std::move(store)) {
  // Read only as a regular file of sane size: a FIFO or /dev/zero here must not hang the start.
  std::string text;
  try {
    text = io::read_file(store_.string(), "recent-files list", kMaxStoreBytes);
  } catch (const std::exception&) {
    return; // none yet, or not a list: start with none
  }
  std::istringstream in(text);
  for (std::string line; std::getline(in, line) && paths_.size() < kLimit;)
    if (!line.empty()) paths_.emplace_back(line);
}

fs::path RecentFiles::default_store() {
  if (const char* config = std::getenv("XDG_CONFIG_HOME"); config && *config)
    return fs::path(config) / "morphotex" / "recent.txt";
  const char* home = std::getenv("HOME");
  return fs::path(home && *home ? home : ".") / ".config" / "morphotex" / "recent.txt";
}

void RecentFiles::add(const fs::path& path) {
  std::error_code ec;
  const fs::path absolute = fs::absolute(path, ec).lexically_normal();
  std::erase(paths_, absolute);
  paths_.insert(paths_.begin(), absolute);
  if (paths_.size() > kLimit) paths_.resize(kLimit);
  std::string text;
  for (const auto& p : paths_) text += p.string() + "\n";
  try {
    fs::create_directories(store_.parent_path(), ec);
    io::write_file_atomically(store_.string(), text);
  } catch (const std::exception&) {
    // A read-only home: the list is kept for this session only.
  }
}

std::vector<fs::path> RecentFiles::existing() const {
  std::vector<fs::path> out;
  std::error_code ec;
  for (const auto& p : paths_)
    if (fs::exists(p, ec)) out.push_back(p);
  return out;
}

} // namespace morphotex::app
