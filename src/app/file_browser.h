#pragma once

// The viewer's file dialogs without the drawing: a folder, its entries of the
// kinds asked for, and what a typed or picked name means. No GL: tested on
// its own; viewer_dialogs.cpp draws it with ImGui.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace morphotex::app {

class FileBrowser {
public:
  enum class Mode {
    Open,   ///< an existing file of the kinds
    Save,   ///< a file name in an existing folder (the first kind's extension added when missing)
    Folder, ///< a folder, existing or to be made in an existing one
  };
  struct Entry {
    std::string name;
    bool folder = false;
    std::uintmax_t bytes = 0;
  };
  /// What a name means: a path to take, a folder to go into, or an error.
  struct Choice {
    std::filesystem::path path; ///< the file or folder chosen (empty with an error)
    bool enter = false;         ///< `path` is a folder to show, not the choice (Open, Save)
    std::string error;          ///< why the name cannot be taken
    std::string warning;        ///< what taking it does besides (replaces a file, ...)
  };

  /// \param extensions lower case with the dot (".json"); empty: every file
  FileBrowser(Mode mode, const std::filesystem::path& folder, std::vector<std::string> extensions);

  /// Shows `folder`, or the nearest existing folder above it.
  void set_folder(const std::filesystem::path& folder);
  /// Shows the folder above (nothing at the root).
  void up();
  /// Folders the dialog refuses to write into, with the reason (the demos' folder).
  void protect(const std::filesystem::path& folder, std::string reason);

  [[nodiscard]] Mode mode() const { return mode_; }
  [[nodiscard]] const std::filesystem::path& folder() const { return folder_; }
  /// Folders first, then files of the kinds, each by name ignoring case;
  /// hidden ones (a leading dot) left out.
  [[nodiscard]] const std::vector<Entry>& entries() const { return entries_; }
  /// Set when the folder could not be read (the entries are then empty).
  [[nodiscard]] const std::string& listing_error() const { return listing_error_; }

  /// What `typed` (a name in the folder, a relative or an absolute path, ~ for home) means.
  [[nodiscard]] Choice choose(const std::string& typed) const;

private:
  void list();
  [[nodiscard]] bool of_kind(const std::filesystem::path& path) const;
  [[nodiscard]] std::string protected_reason(const std::filesystem::path& path) const;

  Mode mode_;
  std::filesystem::path folder_;
  std::vector<std::string> extensions_;
  std::vector<std::pair<std::filesystem::path, std::string>> protected_;
  std::vector<Entry> entries_;
  std::string listing_error_;
};

/// True when `inner` is `outer` or lies under it (both made absolute and
/// normal, links resolved where they exist).
[[nodiscard]] bool path_inside(const std::filesystem::path& inner, const std::filesystem::path& outer);

/// The files opened or saved lately, newest first, kept in a small text file
/// (one path per line) so that File > Open Recent lives across sessions.
class RecentFiles {
public:
  static constexpr std::size_t kLimit = 10;
  /// Ten paths never need more; a larger file is not a list of ours.
  static constexpr std::uint64_t kMaxStoreBytes = 1 << 20;
  /// \param store the list's file; read now, written on every add
  explicit RecentFiles(std::filesystem::path store);
  /// $XDG_CONFIG_HOME/morphotex/recent.txt, else ~/.config/morphotex/recent.txt.
  [[nodiscard]] static std::filesystem::path default_store();

  /// Puts `path` (made absolute) first; the oldest past kLimit are dropped.
  /// A store that cannot be written is not an error: the list lives on in memory.
  void add(const std::filesystem::path& path);
  /// The paths that still exist, newest first.
  [[nodiscard]] std::vector<std::filesystem::path> existing() const;

private:
  std::filesystem::path store_;
  std::vector<std::filesystem::path> paths_;
};

} // namespace morphotex::app
