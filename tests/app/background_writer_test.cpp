#include "app/background_writer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using morphotex::app::BackgroundWriter;

namespace {

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

fs::path fresh(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("morphotex_writer_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

} // namespace

TEST(BackgroundWriter, TheLatestTextOfEachPathIsWrittenAndARemovalIsOrderedAfterIt) {
  const fs::path dir = fresh("order");
  const fs::path a = dir / "a.json", b = dir / "b.json";
  {
    BackgroundWriter writer;
    for (int k = 0; k < 200; ++k) writer.write(a.string(), "edit " + std::to_string(k));
    writer.write(b.string(), "kept");
    writer.flush();
    EXPECT_EQ(slurp(a), "edit 199");
    EXPECT_EQ(slurp(b), "kept");
    EXPECT_LE(writer.writes(), 201);
    // A save removes the autosave: no write posted before brings it back.
    writer.write(a.string(), "late");
    writer.remove(a.string());
    writer.flush();
    EXPECT_FALSE(fs::exists(a));
    writer.write(b.string(), "at the end");
  } // the destructor writes what is pending
  EXPECT_EQ(slurp(b), "at the end");
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename(), "b.json") << "a temporary was left: " << entry.path();
  fs::remove_all(dir);
}

TEST(BackgroundWriter, AFailureIsReportedOnceWithThePath) {
  const fs::path dir = fresh("fail");
  BackgroundWriter writer;
  const fs::path missing = dir / "no such folder" / "s.autosave.json";
  writer.write(missing.string(), "x");
  writer.flush();
  const std::string error = writer.take_error();
  EXPECT_NE(error.find("s.autosave.json"), std::string::npos) << error;
  EXPECT_TRUE(writer.take_error().empty()) << "reported once";
  fs::remove_all(dir);
}
