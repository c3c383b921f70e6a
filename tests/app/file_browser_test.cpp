#include "app/file_browser.h"

#include <sys/stat.h>

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

namespace fs = std::filesystem;
using morphotex::app::FileBrowser;
using morphotex::app::RecentFiles;

namespace {

fs::path fresh(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("morphotex_browser_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void touch(const fs::path& p) { std::ofstream(p) << "x"; }

std::vector<std::string> names(const FileBrowser& b) {
  std::vector<std::string> out;
  for (const auto& e : b.entries()) out.push_back(e.name + (e.folder ? "/" : ""));
  return out;
}

} // namespace

TEST(FileBrowser, ListsFoldersFirstThenFilesOfTheKindsByNameIgnoringCase) {
  const fs::path dir = fresh("list");
  fs::create_directories(dir / "photos");
  fs::create_directories(dir / "Meshes");
  fs::create_directories(dir / ".cache");
  for (const char* f : {"cow.json", "Bull.JSON", "notes.txt", ".hidden.json", "a.json.bak"}) touch(dir / f);
  FileBrowser b(FileBrowser::Mode::Open, dir, {".json"});
  EXPECT_EQ(names(b), (std::vector<std::string>{"Meshes/", "photos/", "Bull.JSON", "cow.json"}));
  FileBrowser any(FileBrowser::Mode::Open, dir, {});
  EXPECT_EQ(any.entries().size(), 6u) << "every file, hidden ones left out";
  FileBrowser folders(FileBrowser::Mode::Folder, dir, {});
  EXPECT_EQ(names(folders), (std::vector<std::string>{"Meshes/", "photos/"}));
  fs::remove_all(dir);
}

TEST(FileBrowser, NavigatesIntoFoldersAndUpAndFallsBackToAnExistingFolder) {
  const fs::path dir = fresh("nav");
  fs::create_directories(dir / "a" / "b");
  FileBrowser b(FileBrowser::Mode::Open, dir / "a" / "b" / "gone" / "deeper", {".json"});
  EXPECT_EQ(b.folder(), dir / "a" / "b") << "the nearest folder that exists";
  b.up();
  EXPECT_EQ(b.folder(), dir / "a");
  const auto into = b.choose("b");
  EXPECT_TRUE(into.enter);
  EXPECT_EQ(into.path, dir / "a" / "b");
  const auto parent = b.choose("..");
  EXPECT_TRUE(parent.enter);
  EXPECT_EQ(parent.path, dir);
  fs::remove_all(dir);
}

TEST(FileBrowser, OpenTakesOnlyAnExistingFileOfTheKinds) {
  const fs::path dir = fresh("open");
  touch(dir / "cow.off");
  touch(dir / "cow.png");
  FileBrowser b(FileBrowser::Mode::Open, dir, {".off", ".obj"});
  EXPECT_EQ(b.choose("cow.off").path, dir / "cow.off");
  EXPECT_EQ(b.choose((dir / "cow.off").string()).path, dir / "cow.off") << "an absolute path";
  EXPECT_FALSE(b.choose("cow.png").error.empty()) << "not a mesh";
  EXPECT_NE(b.choose("horse.off").error.find("no such file"), std::string::npos);
  EXPECT_FALSE(b.choose("").error.empty());
  fs::remove_all(dir);
}

TEST(FileBrowser, SaveAddsTheExtensionWarnsBeforeReplacingAndRefusesProtectedFolders) {
  const fs::path dir = fresh("save");
  fs::create_directories(dir / "examples");
  touch(dir / "mine.json");
  FileBrowser b(FileBrowser::Mode::Save, dir, {".json"});
  b.protect(dir / "examples", "the demos are part of morphotex: save your copy elsewhere");
  const auto fresh_name = b.choose("cow");
  EXPECT_EQ(fresh_name.path, dir / "cow.json");
  EXPECT_TRUE(fresh_name.warning.empty());
  const auto existing = b.choose("mine.json");
  EXPECT_EQ(existing.path, dir / "mine.json");
  EXPECT_NE(existing.warning.find("replaces"), std::string::npos);
  const auto demo = b.choose("examples/elephant.json");
  EXPECT_TRUE(demo.path.empty());
  EXPECT_NE(demo.error.find("demos"), std::string::npos);
  EXPECT_TRUE(b.choose("examples/../cow2.json").error.empty()) << "a path that only passes through";
  EXPECT_NE(b.choose("nowhere/cow.json").error.find("no folder"), std::string::npos);
  fs::remove_all(dir);
}

TEST(FileBrowser, FolderModeTakesANewOrAnExistingFolder) {
  const fs::path dir = fresh("folder");
  fs::create_directories(dir / "old-result");
  FileBrowser b(FileBrowser::Mode::Folder, dir, {});
  EXPECT_EQ(b.choose("new-result").path, dir / "new-result");
  EXPECT_TRUE(b.choose("new-result").warning.empty());
  EXPECT_FALSE(b.choose("old-result").warning.empty());
  EXPECT_FALSE(b.choose("old-result").enter) << "a folder is the choice here";
  fs::remove_all(dir);
}

TEST(FileBrowser, PathInsideFollowsTheFoldersNotTheSpelling) {
  const fs::path dir = fresh("inside");
  fs::create_directories(dir / "examples" / "landmarks");
  using morphotex::app::path_inside;
  EXPECT_TRUE(path_inside(dir / "examples" / "elephant.json", dir / "examples"));
  EXPECT_TRUE(path_inside(dir / "examples" / "landmarks" / "x.txt", dir / "examples/"));
  EXPECT_TRUE(path_inside(dir / "examples", dir / "examples"));
  EXPECT_FALSE(path_inside(dir / "examples" / ".." / "mine.json", dir / "examples"));
  EXPECT_FALSE(path_inside(dir / "examples-copy" / "a.json", dir / "examples")) << "a name that only begins alike";
  EXPECT_FALSE(path_inside(dir, dir / "examples"));
  fs::remove_all(dir);
}

TEST(RecentFiles, KeepsTheNewestFirstWithoutRepeatsAcrossSessionsAndHidesWhatIsGone) {
  const fs::path dir = fresh("recent");
  const fs::path store = dir / "config" / "morphotex" / "recent.txt";
  std::vector<fs::path> files;
  for (int k = 0; k < 12; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "s%d.json", k);
    files.push_back(dir / name);
    touch(files.back());
  }
  {
    RecentFiles recent(store);
    for (const auto& f : files) recent.add(f);
    recent.add(files[3]); // again: moves to the front
  }
  RecentFiles again(store); // the next session
  auto list = again.existing();
  ASSERT_EQ(list.size(), RecentFiles::kLimit);
  EXPECT_EQ(list[0], files[3]);
  EXPECT_EQ(list[1], files[11]);
  EXPECT_EQ(std::count(list.begin(), list.end(), files[3]), 1);
  fs::remove(files[11]);
  list = again.existing();
  EXPECT_EQ(list.size(), RecentFiles::kLimit - 1);
  EXPECT_EQ(list[1], files[10]);
  fs::remove_all(dir);
}

// A FIFO (or /dev/zero) as the list hung the viewer at start.
TEST(RecentFiles, AListThatIsAPipeOrADeviceStartsEmpty) {
  const fs::path dir = fresh("recent_fifo");
  const fs::path fifo = dir / "recent.txt";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  EXPECT_TRUE(RecentFiles(fifo).existing().empty());
  EXPECT_TRUE(RecentFiles("/dev/zero").existing().empty());
}
