#pragma once
// Drives the real `morphotex` executable (MORPHOTEX_BIN) from a test.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace morphotex::testing {

namespace fs = std::filesystem;
using nlohmann::json;


inline std::string binary() {
  const char* path = std::getenv("MORPHOTEX_BIN");
  return path ? path : "morphotex";
}

struct Outcome {
  int code;
  std::string out, err;
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// Runs `morphotex ARGS`, after `prefix` (a command that runs it: unshare, timeout) when given.
inline Outcome run(const std::string& args, const fs::path& work, const std::string& prefix = "") {
  const fs::path out = work / "stdout.txt", err = work / "stderr.txt";
  const std::string command = prefix + binary() + " " + args + " >" + out.string() + " 2>" + err.string();
  const int status = std::system(command.c_str());
  return {WEXITSTATUS(status), slurp(out), slurp(err)};
}

/// A work folder with the generated default scene in work_/scene.
class CliTest : public ::testing::Test {
protected:
  void SetUp() override {
    work_ = fs::temp_directory_path() /
            ("morphotex_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(work_);
    fs::create_directories(work_);
    const Outcome demo = run("demo " + (work_ / "scene").string(), work_);
    ASSERT_EQ(demo.code, 0) << demo.err;
    scene_ = json::parse(slurp(work_ / "scene" / "scene.json"));
  }
  void TearDown() override { fs::remove_all(work_); }

  fs::path write_scene(const json& doc) {
    const fs::path path = work_ / "scene" / "edited.json";
    std::ofstream(path) << doc.dump();
    return path;
  }

  /// Expects a failure with exit code `code` whose single stderr line contains `expected`, and no output.
  void expect_refused(const fs::path& scene_path, const std::string& expected, const std::string& flags = "",
                      int code = 1) {
    const fs::path out = work_ / "refused";
    const Outcome r = run("solve '" + scene_path.string() + "' --out " + out.string() + " " + flags, work_);
    EXPECT_EQ(r.code, code) << "stderr: " << r.err;
    EXPECT_NE(r.err.find(expected), std::string::npos) << "stderr: " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "stderr: " << r.err;
    EXPECT_FALSE(fs::exists(out));
    for (const auto& entry : fs::directory_iterator(work_))
      EXPECT_EQ(entry.path().filename().string().find("refused.tmp"), std::string::npos) << entry.path();
  }

  fs::path work_;
  json scene_;
};

} // namespace morphotex::testing
