// What morphotex writes atomically: never through a planted link, never over
// what a user put beside or into an output, and only its own leftovers removed.
#include "core/error.h"
#include "io/atomic_output.h"
#include "io/default_scene.h"
#include "io/read_file.h"
#include "io/result_writer.h"
#include "io/scene.h"

#include <gtest/gtest.h>
#include <stb_image_write.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using namespace morphotex;

namespace {

/// An RGB PNG (no alpha channel) of the picture's colours.
std::string rgb_png(const io::Image& image) {
  std::vector<std::uint8_t> rgb;
  for (std::size_t k = 0; k < image.rgba.size(); k += 4) rgb.insert(rgb.end(), &image.rgba[k], &image.rgba[k] + 3);
  std::string bytes;
  const auto append = [](void* context, void* data, int size) {
    static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<std::size_t>(size));
  };
  stbi_write_png_to_func(append, &bytes, image.width, image.height, 3, rgb.data(), image.width * 3);
  return bytes;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

class AtomicOutputTest : public ::testing::Test {
protected:
  void SetUp() override {
    work_ = fs::temp_directory_path() /
            ("morphotex_atomic_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(work_);
    fs::create_directories(work_);
  }
  void TearDown() override { fs::remove_all(work_); }
  fs::path work_;
};

} // namespace

// The temporary names of the earlier scheme (NAME.tmp-PID-K) could be
// planted as links beforehand; the write followed them out of the folder.
TEST_F(AtomicOutputTest, PlantedLinksUnderTemporaryNamesAreNeverWrittenThrough) {
  const fs::path outside = work_ / "outside.txt";
  std::ofstream(outside) << "precious";
  const fs::path target = work_ / "scene.autosave.json";
  for (int k = 0; k < 2000; ++k)
    fs::create_symlink(outside, target.string() + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(k));
  for (int k = 0; k < 5; ++k) io::write_file_atomically(target.string(), "{}\n");
  EXPECT_EQ(slurp(outside), "precious");
  EXPECT_EQ(slurp(target), "{}\n");
  // A link at the very name a plain write_file is given is refused too.
  fs::create_symlink(outside, work_ / "link.txt");
  EXPECT_THROW(io::write_file((work_ / "link.txt").string(), "x"), EnvironmentError);
  EXPECT_EQ(slurp(outside), "precious");
}

// A file put into the result folder while a new result is made is refused at
// the swap, never deleted (it was checked only before the work began).
TEST_F(AtomicOutputTest, AFileAddedWhileTheResultIsMadeRefusesTheSwap) {
  const fs::path dir = work_ / "out";
  io::write_folder_atomically(dir.string(), [](const std::string& tmp) {
    std::ofstream(fs::path(tmp) / "result.obj") << "first";
  });
  EXPECT_THROW(io::write_folder_atomically(dir.string(),
                                           [&](const std::string& tmp) {
                                             std::ofstream(fs::path(tmp) / "result.obj") << "second";
                                             std::ofstream(dir / "notes.txt") << "mine"; // meanwhile, by the user
                                           }),
               InputError);
  EXPECT_EQ(slurp(dir / "notes.txt"), "mine");
  EXPECT_EQ(slurp(dir / "result.obj"), "first");
  for (const auto& e : fs::directory_iterator(work_))
    EXPECT_EQ(e.path().filename().string().find("out.tmp"), std::string::npos) << e.path();
  // An edit of a file morphotex wrote meanwhile is refused the same way.
  fs::remove(dir / "notes.txt");
  EXPECT_THROW(io::write_folder_atomically(dir.string(),
                                           [&](const std::string& tmp) {
                                             std::ofstream(fs::path(tmp) / "result.obj") << "second";
                                             std::ofstream(dir / "result.obj") << "edited";
                                           }),
               InputError);
  EXPECT_EQ(slurp(dir / "result.obj"), "edited");
}

// A leftover a live run still works in is not removed by another run.
TEST_F(AtomicOutputTest, ALiveRunsTemporaryFolderIsKept) {
  const fs::path dir = work_ / "out";
  fs::path seen;
  io::write_folder_atomically(dir.string(), [&](const std::string& tmp) {
    seen = tmp;
    EXPECT_TRUE(io::remove_interrupted_leftovers(dir.string()).empty()) << "removed the live run's own folder";
    EXPECT_TRUE(fs::exists(seen));
    std::ofstream(fs::path(tmp) / "result.obj") << "x";
  });
  EXPECT_FALSE(fs::exists(seen));
  EXPECT_EQ(slurp(dir / "result.obj"), "x");
}

// The result copies the photo that was solved, not the file as it is when
// the result is written (it may have been replaced meanwhile).
TEST_F(AtomicOutputTest, TheResultCopiesThePhotoThatWasSolved) {
  const fs::path scene_dir = work_ / "scene";
  io::write_default_scene(scene_dir.string());
  // A photo without alpha, so that its own bytes are copied.
  io::Image photo = io::load_image((scene_dir / "photo.png").string());
  const std::string solved = rgb_png(photo);
  { std::ofstream(scene_dir / "photo.png", std::ios::binary) << solved; }
  const io::Scene scene = io::load_scene((scene_dir / "scene.json").string());
  ASSERT_FALSE(scene.image.has_alpha);
  // Replaced while the solve runs.
  photo.rgba[0] ^= 0xff;
  { std::ofstream(scene_dir / "photo.png", std::ios::binary) << rgb_png(photo); }
  core::Snapshot last;
  last.V = scene.mesh.V;
  last.uv = Eigen::MatrixXd::Zero(scene.mesh.V.rows(), 2);
  last.textured.assign(static_cast<std::size_t>(scene.mesh.F.rows()), 1);
  io::write_result((work_ / "out").string(), scene.mesh.F, last, scene.image_path, scene.image, nlohmann::json::object(),
                   nullptr);
  EXPECT_EQ(slurp(work_ / "out" / "photo.png"), solved);
}

TEST(ReadFile, OnlyRegularFilesOfBoundedSizeAreRead) {
  const fs::path fifo = fs::temp_directory_path() / ("morphotex_fifo_" + std::to_string(::getpid()));
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  // Would block for ever on a FIFO with no writer.
  try {
    (void)io::read_file(fifo.string(), "autosave");
    ADD_FAILURE() << "a FIFO was read";
  } catch (const IoError& e) {
    EXPECT_NE(std::string(e.what()).find("is not a regular file"), std::string::npos) << e.what();
  }
  fs::remove(fifo);
  EXPECT_THROW((void)io::read_file("/dev/zero", "recent-files list"), IoError);
  const fs::path big = fs::temp_directory_path() / ("morphotex_big_" + std::to_string(::getpid()));
  { std::ofstream(big) << std::string(2000, 'x'); }
  EXPECT_THROW((void)io::read_file(big.string(), "scene file", 1000), IoError);
  EXPECT_EQ(io::read_file(big.string(), "scene file", 2000).size(), 2000u);
  fs::remove(big);
}

TEST(ParseJson, DepthIsBoundedAndStringsDoNotCount) {
  EXPECT_THROW((void)io::parse_json("deep.json", std::string(100000, '[') + std::string(100000, ']')), InputError);
  const std::string nested = std::string(64, '[') + std::string(64, ']');
  EXPECT_NO_THROW((void)io::parse_json("ok.json", nested));
  // Brackets inside strings (and escaped quotes) are text.
  EXPECT_NO_THROW((void)io::parse_json("names.json", "{\"name\": \"" + std::string(1000, '[') + "\\\"[\"}"));
}
