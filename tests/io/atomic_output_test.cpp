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

#include <sys/mount.h>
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

// Saving replaced a private (0600) scene with a world-readable one.
TEST_F(AtomicOutputTest, AFileReplacedKeepsItsPermissions) {
  const fs::path scene = work_ / "private.json";
  { std::ofstream(scene) << "{}"; }
  fs::permissions(scene, fs::perms::owner_read | fs::perms::owner_write);
  io::write_file_atomically(scene.string(), "{\"x\": 1}\n");
  EXPECT_EQ(fs::status(scene).permissions() & fs::perms::all, fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(slurp(scene), "{\"x\": 1}\n");
}

// A marker that is a link is not ours: the folder is refused, its target kept.
TEST_F(AtomicOutputTest, AMarkerThatIsALinkIsNotOurs) {
  const fs::path dir = work_ / "out";
  fs::create_directories(dir);
  { std::ofstream(work_ / "elsewhere") << "morphotex output 2\ntoken 0123456789abcdef\n"; }
  fs::create_symlink(work_ / "elsewhere", dir / io::kResultMarker);
  EXPECT_FALSE(io::why_not_replaceable(dir.string()).empty());
  EXPECT_THROW(io::write_folder_atomically(dir.string(), [](const std::string&) {}), InputError);
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir / io::kResultMarker)));
}

// A scene saved onto a full disk: the ofstream's last buffer was flushed
// unchecked, and a truncated scene replaced the user's.
TEST_F(AtomicOutputTest, ASceneSavedOntoAFullDiskKeepsTheEarlierOne) {
  const fs::path disk = work_ / "disk";
  fs::create_directories(disk);
  if (::mount("tmpfs", disk.c_str(), "tmpfs", 0, "size=64k") != 0) GTEST_SKIP() << "cannot mount a small tmpfs here (not root)";
  struct Unmount {
    fs::path at;
    bool done = false;
    void now() {
      if (!done) ::umount(at.c_str());
      done = true;
    }
    ~Unmount() { now(); }
  } unmount{disk};
  io::Scene scene;
  scene.mesh_entry = "mesh.off";
  scene.image_entry = "photo.png";
  const std::string path = (disk / "scene.json").string();
  io::save_scene(path, scene);
  const std::string earlier = slurp(path);
  for (int k = 0; k < 4000; ++k) {
    io::FeatureSpec f;
    f.vertex = k;
    f.pixel = {k * 0.5, k * 0.25};
    f.name = "a feature with a long name " + std::to_string(k);
    scene.features.push_back(f);
  }
  bool refused = false;
  try {
    io::save_scene(path, scene);
  } catch (const EnvironmentError& e) {
    refused = std::string(e.what()).find("No space left on device") != std::string::npos;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not said as the machine's failure: " << e.what();
  }
  const std::string after = slurp(path);
  const auto left = std::distance(fs::directory_iterator(disk), fs::directory_iterator());
  unmount.now();
  EXPECT_TRUE(refused) << "a full disk is the machine's failure, said as such";
  EXPECT_EQ(after, earlier) << "the earlier scene must stay whole";
  EXPECT_EQ(left, 1) << "no temporary left behind";
}
