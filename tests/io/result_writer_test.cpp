#include "core/error.h"
#include "io/atomic_output.h"
#include "io/result_writer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using namespace morphotex;

TEST(ResultWriter, ObjTextureCoordinatesAndMaterials) {
  Eigen::MatrixXd V(3, 3);
  V << 0, 0, 0, 1, 0, 0, 0, 1, 0;
  Eigen::MatrixXi F(1, 3);
  F << 0, 1, 2;
  Eigen::MatrixXd uv(3, 2);
  uv << 0, 0, 200, 0, 0, 100;
  std::ostringstream out;
  io::write_obj(out, V, F, uv, {1}, 200, 100, "result.mtl");
  const std::string text = out.str();
  EXPECT_NE(text.find("mtllib result.mtl"), std::string::npos);
  EXPECT_NE(text.find("vt 0 1\n"), std::string::npos);   // top-left pixel corner -> v = 1
  EXPECT_NE(text.find("vt 1 1\n"), std::string::npos);
  EXPECT_NE(text.find("vt 0 0\n"), std::string::npos);   // bottom edge -> v = 0
  EXPECT_NE(text.find("usemtl photo\nf 1/1 2/2 3/3"), std::string::npos);
}

TEST(AtomicOutput, FailedFillLeavesNothing) {
  const fs::path dir = fs::temp_directory_path() / "morphotex_atomic";
  fs::remove_all(dir);
  EXPECT_THROW(io::write_folder_atomically(dir.string(),
                                           [](const std::string& tmp) {
                                             std::ofstream(fs::path(tmp) / "half.txt") << "x";
                                             throw IoError("disk full");
                                           }),
               IoError);
  EXPECT_FALSE(fs::exists(dir));
  for (const auto& e : fs::directory_iterator(fs::temp_directory_path()))
    EXPECT_EQ(e.path().filename().string().rfind("morphotex_atomic.tmp", 0), std::string::npos);
}
