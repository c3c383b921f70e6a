// Hostile and boundary inputs through the real executable: each case of the
// hardening issue, refused with one line and the right exit code, or read
// and solved, and never losing a file.
#include "cli/cli_harness.h"

#include <signal.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <vector>

using namespace morphotex::testing;

namespace {

class Hardening : public CliTest {
protected:
  fs::path out() const { return work_ / "out"; }
  std::string solve_args(const fs::path& scene, const std::string& flags = "") const {
    return "solve '" + scene.string() + "' --out '" + out().string() + "' --iterations 3 --threads 1 " + flags;
  }
  Outcome solve(const fs::path& scene, const std::string& flags = "") { return run(solve_args(scene, flags), work_); }
  fs::path scene_path() const { return work_ / "scene" / "scene.json"; }
  void write(const fs::path& path, const std::string& bytes) { std::ofstream(path, std::ios::binary) << bytes; }
  fs::path with_mesh(const std::string& name, const std::string& text) {
    write(work_ / "scene" / name, text);
    json doc = scene_;
    doc["mesh"] = name;
    doc["features"] = json::array(); // a tiny mesh: features on its vertices
    for (int v = 0; v < 4; ++v) doc["features"].push_back({{"vertex", v}, {"pixel", {10.0 + 50 * (v % 2), 10.0 + 40 * v}}});
    return write_scene(doc);
  }
  fs::path with_photo(const std::string& name, const std::string& bytes) {
    write(work_ / "scene" / name, bytes);
    json doc = scene_;
    doc["image"] = name;
    return write_scene(doc);
  }
};

// A closed tetrahedron, and its vertex lines for variants.
const std::string kTetVertices = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
const std::string kTetFaces = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

std::string le16(unsigned v) { return {static_cast<char>(v & 255), static_cast<char>(v >> 8 & 255)}; }
std::string le32(std::uint32_t v) { return le16(v & 0xffff) + le16(v >> 16); }

/// An uncompressed 24-bit BMP header for w x h pixels (the pixel rows are up to the caller).
std::string bmp_header(int w, int h) {
  const std::uint32_t row = (3 * w + 3) / 4 * 4;
  return "BM" + le32(54 + row * h) + le32(0) + le32(54) + le32(40) + le32(w) + le32(h) + le16(1) + le16(24) + le32(0) +
         le32(row * h) + le32(2835) + le32(2835) + le32(0) + le32(0);
}

std::string bmp(int w, int h) {
  const std::uint32_t row = (3 * w + 3) / 4 * 4;
  return bmp_header(w, h) + std::string(row * h, '\x80');
}

/// A true-colour TGA header (type 2, or 10 for run-length encoded), 24 bits.
std::string tga_header(int w, int h, int type = 2) {
  return std::string{0, 0, static_cast<char>(type), 0, 0, 0, 0, 0, 0, 0, 0, 0} + le16(w) + le16(h) +
         std::string{24, 0};
}

// A scene nested past any real one (params.deform 100,000 arrays deep) once
// overflowed the stack of the JSON library's recursive parser and printer.
TEST_F(Hardening, DeeplyNestedJsonIsRefused) {
  const std::string scene_text = slurp(scene_path());
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  std::string doc = scene_text;
  doc.replace(doc.rfind('}'), 1, ", \"params\": {\"deform\": " + deep + "}}");
  write(work_ / "scene" / "deep.json", doc);
  const Outcome r = solve(work_ / "scene" / "deep.json");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("deep.json: not valid JSON (nested deeper than 64 levels"), std::string::npos) << r.err;
  // A deform mode that is not a string says what it is, not its whole text.
  doc = scene_text;
  doc.replace(doc.rfind('}'), 1, ", \"params\": {\"deform\": [[1]]}}");
  write(work_ / "scene" / "array.json", doc);
  const Outcome a = solve(work_ / "scene" / "array.json");
  EXPECT_EQ(a.code, 1);
  EXPECT_NE(a.err.find("params.deform must be \"arap\", \"asap\", \"laplacian\" or \"sr-arap\", not an array"),
            std::string::npos)
      << a.err;
}

// Inputs that are not regular files are refused at once, never read until they end.
TEST_F(Hardening, APipeOrADeviceAsAnInputIsRefusedAtOnce) {
  const fs::path fifo = work_ / "scene" / "fifo.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  Outcome r = run(solve_args(fifo), work_, "timeout 20 ");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("fifo.json: is not a regular file"), std::string::npos) << r.err;
  json doc = scene_;
  doc["image"] = "/dev/zero";
  write(work_ / "scene" / "zero.json", doc.dump());
  r = run(solve_args(work_ / "scene" / "zero.json"), work_, "timeout 20 ");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("/dev/zero: is not a regular file"), std::string::npos) << r.err;
  // A folder given as the mask is a folder, not "not found".
  fs::create_directories(work_ / "scene" / "masks");
  doc = scene_;
  doc["mask"] = "masks";
  write(work_ / "scene" / "folder-mask.json", doc.dump());
  r = solve(work_ / "scene" / "folder-mask.json");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("masks: is a folder; the mask must be a file"), std::string::npos) << r.err;
}

// A mask of a million points once ran for minutes (rows x points).
TEST_F(Hardening, AMaskWithTooManyPointsIsRefused) {
  json doc = scene_;
  json polygon = json::array();
  for (int k = 0; k < 300000; ++k) polygon.push_back({10.0 + k % 7, 10.0 + (k % 1000) * 0.1});
  doc["mask"] = {{"polygons", {polygon}}};
  write(work_ / "scene" / "huge-mask.json", doc.dump());
  const Outcome r = solve(work_ / "scene" / "huge-mask.json");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("the mask's polygons have more than 250000 points in all"), std::string::npos) << r.err;
}

// A symbolic link as --out is named as one.
TEST_F(Hardening, ASymlinkAsTheOutputFolderIsNamedAsOne) {
  fs::create_directories(work_ / "empty");
  fs::create_symlink(work_ / "empty", out());
  const Outcome r = solve(scene_path());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("is a symbolic link"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(out())));
}

// Under a tight address-space limit the solve spun for ever in OpenBLAS's
// allocator (or hung in the libraries' exit handlers after "not enough memory").
TEST_F(Hardening, ATightAddressSpaceLimitEndsWithNotEnoughMemory) {
  if (std::getenv("ASAN_OPTIONS"))
    GTEST_SKIP() << "AddressSanitizer reserves terabytes of address space: it cannot run under ulimit -v";
  // Too little for the libraries themselves: said at once.
  const Outcome small = run(solve_args(scene_path()), work_, "ulimit -v 200000; timeout 60 ");
  EXPECT_EQ(small.code, 2) << small.err;
  EXPECT_NE(small.err.find("not enough memory"), std::string::npos) << small.err;
  // Around what the solve needs (where it spun or hung before): solved, or
  // "not enough memory" with exit 2; never a hang (timeout's 124) or another code.
  for (const char* limit : {"300000", "400000", "450000", "500000", "600000"}) {
    const Outcome r = run(solve_args(scene_path()), work_, std::string("ulimit -v ") + limit + "; timeout 60 ");
    EXPECT_TRUE(r.code == 0 || (r.code == 2 && r.err.find("not enough memory") != std::string::npos))
        << "ulimit -v " << limit << ": exit " << r.code << ", " << r.err;
  }
  // With room for it, the same solve runs (one thread, the workspace taken first).
  const Outcome r = run(solve_args(scene_path()), work_, "ulimit -v 700000; timeout 120 ");
  EXPECT_EQ(r.code, 0) << r.err;
}

// A mask whose header claims 10,000 x 10,000 pixels was decoded whole (400 MB
// as RGBA) before its size was compared with the photo's: under a memory
// limit that decode failed with a misleading message.
TEST_F(Hardening, AMaskOfTheWrongSizeIsRefusedFromItsHeader) {
  if (std::getenv("ASAN_OPTIONS"))
    GTEST_SKIP() << "AddressSanitizer reserves terabytes of address space: it cannot run under ulimit -v";
  const fs::path mask = work_ / "scene" / "huge_mask.png";
  // A valid grey PNG of 10,000 x 10,000 black pixels: rows of zeros deflate to about 100 KB.
  const std::string make = "python3 -c \"import struct, zlib, sys\n"
                           "w = h = 10000\n"
                           "raw = zlib.compress(b''.join(b'\\\\x00' * (w + 1) for _ in range(h)), 9)\n"
                           "chunk = lambda t, d: struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d))\n"
                           "open(sys.argv[1], 'wb').write(b'\\\\x89PNG\\\\r\\\\n\\\\x1a\\\\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 0, 0, 0, 0))"
                           " + chunk(b'IDAT', raw) + chunk(b'IEND', b''))\" " + mask.string();
  ASSERT_EQ(std::system(make.c_str()), 0);
  json doc = scene_;
  doc["mask"] = "huge_mask.png";
  const Outcome r = run(solve_args(write_scene(doc)), work_, "ulimit -v 700000; timeout 60 ");
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("huge_mask.png: the mask is 10000 x 10000 pixels, but the photo is 800 x 600"), std::string::npos)
      << r.err;
}

} // namespace

// 1. Data loss: a folder that merely holds a report.json is not an earlier result.
TEST_F(Hardening, AnUnrelatedFolderWithAReportJsonIsRefusedAndKept) {
  fs::create_directories(out());
  write(out() / "report.json", "{}");
  write(out() / "thesis.tex", "years of work");
  const Outcome r = solve(scene_path());
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("is not an earlier morphotex output"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out() / "thesis.tex"), "years of work");
  fs::remove_all(out());
  fs::create_directories(out() / "report.json"); // a folder of that name
  write(out() / "notes.txt", "keep");
  EXPECT_EQ(solve(scene_path()).code, 1);
  EXPECT_TRUE(fs::exists(out() / "notes.txt"));
}

TEST_F(Hardening, AFileAddedToAnEarlierResultIsNeverDeleted) {
  ASSERT_EQ(solve(scene_path()).code, 0);
  EXPECT_TRUE(fs::exists(out() / ".morphotex-result"));
  write(out() / "my-notes.txt", "mine");
  const Outcome r = solve(scene_path());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("holds my-notes.txt, which morphotex did not write"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out() / "my-notes.txt"), "mine");
  fs::remove(out() / "my-notes.txt");
  EXPECT_EQ(solve(scene_path()).code, 0); // without it, the earlier result is replaced
}

// Folders of the releases that did not record what they wrote (a bare
// report.json, or a marker of names only) cannot be told from ones a user
// edited since: they are refused and kept.
TEST_F(Hardening, AResultOfAnEarlierReleaseIsRefusedAndKept) {
  fs::create_directories(out());
  write(out() / "report.json", R"({"N": 1, "P": 4, "iterations": []})");
  write(out() / "result.obj", "v 0 0 0\n");
  write(out() / "result.mtl", "newmtl photo\nmap_Kd cow.png\n");
  write(out() / "cow.png", "x");
  Outcome r = solve(scene_path());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("exists and is not an earlier morphotex output"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out() / "cow.png"), "x");
  write(out() / ".morphotex-result", "morphotex output 1\nreport.json\nresult.obj\nresult.mtl\ncow.png\n");
  r = solve(scene_path());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("earlier release of morphotex that did not record what it wrote"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out() / "cow.png"), "x");
}

// The demo command's folder, edited by the user, is theirs now.
TEST_F(Hardening, AnEditedDemoFolderIsNotReplaced) {
  const fs::path demo = work_ / "demo";
  ASSERT_EQ(run("demo " + demo.string(), work_).code, 0);
  write(demo / "scene.json", slurp(demo / "scene.json") + " ");
  const std::string edited = slurp(demo / "scene.json");
  Outcome r = run("solve '" + scene_path().string() + "' --out '" + demo.string() + "' --iterations 3 --threads 1", work_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("holds scene.json, changed since morphotex wrote it"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(demo / "scene.json"), edited);
  // Unedited, it is an earlier output and may be replaced.
  const fs::path fresh = work_ / "fresh";
  ASSERT_EQ(run("demo " + fresh.string(), work_).code, 0);
  r = run("solve '" + scene_path().string() + "' --out '" + fresh.string() + "' --iterations 3 --threads 1", work_);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(fresh / "result.obj"));
}

// 2. A photo named like an output is copied under its own name.
TEST_F(Hardening, APhotoNamedLikeAnOutputDoesNotClobberIt) {
  const std::string png = slurp(work_ / "scene" / "photo.png");
  for (const std::string name : {"result.obj", "result.mtl", "report.json", "preview.png"}) {
    const Outcome r = solve(with_photo(name, png));
    ASSERT_EQ(r.code, 0) << name << ": " << r.err;
    EXPECT_EQ(slurp(out() / "result.obj").rfind("# morphotex result", 0), 0u) << name;
    EXPECT_NE(slurp(out() / "result.mtl").find("map_Kd photo.png"), std::string::npos) << name;
    EXPECT_TRUE(json::accept(slurp(out() / "report.json"))) << name;
    EXPECT_EQ(slurp(out() / "preview.png").substr(1, 3), "PNG") << name;
    EXPECT_EQ(slurp(out() / "photo.png").substr(1, 3), "PNG") << name;
  }
}

// 3. A full disk: exit 2, and the earlier result stays whole.
TEST_F(Hardening, AFullDiskFailsWithExitTwoAndKeepsTheEarlierResult) {
  const fs::path disk = work_ / "disk";
  fs::create_directories(disk);
  // The size of one result, to make a disk that holds one but not two.
  ASSERT_EQ(run(solve_args(scene_path(), "--no-preview"), work_).code, 0);
  std::uintmax_t bytes = 0;
  for (const auto& e : fs::directory_iterator(out())) bytes += fs::file_size(e.path());
  const std::string size = "size=" + std::to_string((bytes * 3 / 2 + 4095) / 4096 * 4096);
  if (::mount("tmpfs", disk.c_str(), "tmpfs", 0, size.c_str()) != 0)
    GTEST_SKIP() << "cannot mount a small tmpfs here (not root)";
  const std::string args = "solve '" + scene_path().string() + "' --out " + (disk / "result").string() +
                           " --iterations 3 --threads 1 ";
  const Outcome first = run(args + "--no-preview", work_);
  const Outcome second = run(args, work_);
  const std::string obj = slurp(disk / "result" / "result.obj");
  const bool leftovers = std::distance(fs::directory_iterator(disk), fs::directory_iterator()) != 1;
  ::umount(disk.c_str());
  ASSERT_EQ(first.code, 0) << first.err;
  EXPECT_EQ(second.code, 2) << second.err;
  EXPECT_NE(second.err.find("No space left on device"), std::string::npos) << second.err;
  EXPECT_EQ(obj.rfind("# morphotex result", 0), 0u) << "the earlier result must stay whole";
  EXPECT_FALSE(leftovers) << "the failed run's temporary folder must be removed";
}

// 4. Tiny files claiming huge photos, and photos cut short.
TEST_F(Hardening, PhotoHeadersAreCheckedAgainstTheFileSize) {
  expect_refused(with_photo("bomb.tga", tga_header(20000, 20000)), "over the 100-megapixel limit");
  expect_refused(with_photo("bomb2.tga", tga_header(9000, 9000)), "the TGA file is cut short");
  expect_refused(with_photo("bomb.bmp", bmp_header(9000, 9000)), "the BMP file is cut short");
  // The generated scene's photo is 800 x 600.
  const std::string half_bmp = bmp(800, 600);
  expect_refused(with_photo("half.bmp", half_bmp.substr(0, half_bmp.size() / 2)), "the BMP file is cut short");
  const std::string tga = tga_header(800, 600) + std::string(800 * 600 * 3, '\x40');
  expect_refused(with_photo("half.tga", tga.substr(0, tga.size() / 2)), "the TGA file is cut short");
  // Run-length encoded: 600 rows of eight packets of 100 equal pixels.
  std::string rle = tga_header(800, 600, 10);
  for (int k = 0; k < 600 * 8; ++k) rle += std::string{static_cast<char>(0x80 | 99), 0x10, 0x20, 0x30};
  expect_refused(with_photo("half-rle.tga", rle.substr(0, rle.size() / 2)), "the TGA file is cut short");
  // PNG: stb_image reserves a chunk's claimed length before reading it.
  const std::string png = slurp(work_ / "scene" / "photo.png");
  std::string claims_a_gigabyte = png.substr(0, 33) + std::string{0x40, 0, 0, 0} + "IDAT" + std::string(64, 'x');
  expect_refused(with_photo("bomb.png", claims_a_gigabyte), "the PNG file is cut short (its IDAT chunk at byte 33 claims");
  expect_refused(with_photo("half.png", png.substr(0, png.size() / 2)), "the PNG file is cut short");
  expect_refused(with_photo("no-end.png", png.substr(0, png.size() - 12)), "ends without an IEND chunk");
  // Whole files of both formats are read.
  EXPECT_EQ(solve(with_photo("whole.bmp", bmp(800, 600))).code, 0);
  EXPECT_EQ(solve(with_photo("whole.tga", tga)).code, 0);
  EXPECT_EQ(solve(with_photo("whole-rle.tga", rle)).code, 0);
}

// 5. OFF: every number checked, comments read, counts exact.
TEST_F(Hardening, OffFilesAreReadStrictly) {
  const Outcome ok =
      solve(with_mesh("comments.off", "# made by a tool\nOFF\n# counts\n4 4 6\n\n" + kTetVertices + "# faces\n" +
                                          kTetFaces));
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_EQ(solve(with_mesh("inline.off", "OFF 4 4 0\n" + kTetVertices + kTetFaces)).code, 0);
  EXPECT_EQ(solve(with_mesh("coloured.off", "COFF\n4 4 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n"
                                            "0 0 1 9 9 9 255\n" + kTetFaces))
                .code,
            0);
  expect_refused(with_mesh("huge.off", "OFF\n4 4 0\n1e308 0 0\n1 0 0\n0 1 0\n0 0 1\n" + kTetFaces),
                 "huge.off: line 3: vertex 0: '1e308' is too large");
  expect_refused(with_mesh("comma.off", "OFF\n4 4 0\n0,5 0 0\n1 0 0\n0 1 0\n0 0 1\n" + kTetFaces),
                 "comma.off: line 3: vertex 0: '0,5' is not a number");
  expect_refused(with_mesh("short.off", "OFF\n4 4 0\n0 0 0\n1 0 0\n"), "short.off: the file ends after 2 of the header's 4 vertices");
  expect_refused(with_mesh("bomb.off", "OFF\n2000000000 2000000000 0\n0 0 0\n"),
                 "bomb.off: the file ends after 1 of the header's 2000000000 vertices");
  expect_refused(with_mesh("extra.off", "OFF\n4 3 0\n" + kTetVertices + kTetFaces), "line 10: more data after the header's");
  expect_refused(with_mesh("range.off", "OFF\n4 4 0\n" + kTetVertices + "3 0 2 7\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"),
                 "range.off: line 7: face 0 refers to vertex 7, out of range (4 vertices)");
}

// 6. OBJ: an unparseable vertex is refused, never dropped; names are not numbers.
TEST_F(Hardening, ObjFilesAreReadStrictly) {
  std::string tet = "mtllib info.mtl\no banana\ng infantry\n";
  for (const char* v : {"v 0 0 0", "v 1 0 0", "v 0 1 0", "v 0 0 1"}) tet += std::string(v) + "\n";
  tet += "usemtl nan_material\nf 1 3 2\nf 1/1 2/1 4/1\nf 1//1 4//1 3//1\nf -3 -2 -1\n";
  const Outcome ok = solve(with_mesh("names.obj", tet));
  EXPECT_EQ(ok.code, 0) << ok.err;
  expect_refused(with_mesh("abc.obj", "v abc 0.1 0.2\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 5 5 5\nf 1 3 2\n"),
                 "abc.obj: line 1: vertex 0: 'abc' is not a number");
  expect_refused(with_mesh("big.obj", "v 0 0 0\nv 1e+308 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\n"),
                 "big.obj: line 2: vertex 1: '1e+308' is too large");
}

// 7. Parameters whose effect is not finite are refused, never written as NaN.
TEST_F(Hardening, ParametersThatOverflowTheWeightsAreRefused) {
  expect_refused(scene_path(), "epsilon must be a finite number of at least 1e-12, got 1e-300", "--epsilon 1e-300");
  expect_refused(scene_path(), "got 1e-30", "--epsilon 1e-30");
  json doc = scene_;
  doc["camera"] = {{"M", {{1e300, 0, 0}, {0, 1e300, 0}}}, {"c", {0, 0}}};
  expect_refused(write_scene(doc), "camera: an entry beyond 1e12");
}

// 8. JSON integers that do not fit are refused, not wrapped.
TEST_F(Hardening, IntegersOutOfRangeAreRefused) {
  json doc = scene_;
  doc["features"][0]["vertex"] = 4294967297ull;
  expect_refused(write_scene(doc), "feature 0 vertex 4294967297 is out of range");
  doc["features"][0]["vertex"] = 9223372036854775813ull;
  expect_refused(write_scene(doc), "feature 0 vertex 9223372036854775813 is out of range");
  doc = scene_;
  doc["params"] = {{"iterations", 4294967297ull}};
  expect_refused(write_scene(doc), "params.iterations 4294967297 is out of range");
  doc = scene_;
  doc["features"][0]["vertex"] = scene_["features"][0]["vertex"].get<double>(); // 12.0, as some tools write it
  EXPECT_EQ(solve(write_scene(doc)).code, 0);
}

// 9. Sizes that would exhaust memory are refused before anything is reserved.
TEST_F(Hardening, SizesBeyondMemoryAreRefusedQuickly) {
  json doc = scene_;
  const json feature = doc["features"][0];
  doc["features"] = json::array();
  for (int j = 0; j < 100000; ++j) doc["features"].push_back(feature);
  expect_refused(write_scene(doc), "100000 features: at most 10000 are supported");
  expect_refused(with_mesh("bomb.ply", "ply\nformat ascii 1.0\nelement vertex 2000000000\nproperty float x\n"
                                       "property float y\nproperty float z\nend_header\n0 0 0\n"),
                 "the header declares 2000000000 vertex elements");
  expect_refused(with_mesh("bomb-binary.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 2000000000\n"
                                              "property float x\nproperty float y\nproperty float z\nend_header\n"),
                 "the header declares 2000000000 vertex elements");
  // Found by fuzzing: a list length that OpenMesh's readers would reserve.
  const std::string header = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                             "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n";
  expect_refused(with_mesh("list.ply", header + kTetVertices + "44444444444444 0 1 2\n"),
                 "list.ply: line 14: face 0: a bad list length");
  std::string binary = "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
                       "property float y\nproperty float z\nelement face 1\nproperty list int int vertex_indices\n"
                       "end_header\n" + std::string(12, '\0') + le32(2000000000) + std::string(12, '\0');
  expect_refused(with_mesh("list-binary.ply", binary), "list-binary.ply: face 0: a bad list length");
}

// 10. Valid input is read, and an unwritable --out is refused before the work.
TEST_F(Hardening, RoundedBarycentricCoordinatesAreRead) {
  json doc = scene_;
  doc["features"][1] = {{"face", 7}, {"bary", {0.333333, 0.333333, 0.333333}}, {"pixel", {100.0, 120.0}}};
  doc["features"][2] = {{"face", 9}, {"bary", {0.500001, 0.5, -0.0000001}}, {"pixel", {130.0, 90.0}}};
  const Outcome r = solve(write_scene(doc));
  EXPECT_EQ(r.code, 0) << r.err;
  doc["features"][1]["bary"] = {0.3, 0.3, 0.3};
  expect_refused(write_scene(doc), "feature 1: barycentric coordinates sum to 0.9");
}

TEST_F(Hardening, ASceneWhoseNameIsNotUtf8IsSolved) {
  const fs::path odd = work_ / "scene" / "sc\xe8ne.json";
  fs::copy_file(scene_path(), odd);
  const Outcome r = solve(odd);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(json::accept(slurp(out() / "report.json")));
}

TEST_F(Hardening, AnUnwritableOutIsRefusedBeforeTheSolve) {
  write(out(), "a file");
  Outcome r = solve(scene_path());
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("exists and is not a folder"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("iteration"), std::string::npos) << "refused only after solving: " << r.out;
  EXPECT_EQ(slurp(out()), "a file");
  r = run("solve " + scene_path().string() + " --out /sys/morphotex-result", work_);
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("cannot write beside it"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("iteration"), std::string::npos) << r.out;
}

// 11. What interrupted runs leave is cleaned up by the next run; only that.
TEST_F(Hardening, LeftoversOfInterruptedRunsAreRemoved) {
  ASSERT_EQ(solve(scene_path()).code, 0);
  // A run killed while writing: its temporary folder, whose marker records its name's token.
  const fs::path stale = out().string() + ".tmp-0123456789abcdef";
  fs::create_directories(stale);
  write(stale / ".morphotex-result", "morphotex output 2\ntoken 0123456789abcdef\n");
  write(stale / "result.obj", "half");
  const fs::path foreign = out().string() + ".tmp-1234-1"; // not ours: no marker
  fs::create_directories(foreign);
  // A user's dated copy of the result, with notes: its marker is the copied
  // result's, whose token is not this name's.
  const fs::path dated = out().string() + ".tmp-2026-12-18";
  fs::copy(out(), dated);
  write(dated / "notes.txt", "the good run");
  ASSERT_EQ(solve(scene_path()).code, 0);
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(foreign));
  EXPECT_EQ(slurp(dated / "notes.txt"), "the good run");
  EXPECT_TRUE(fs::exists(dated / "result.obj"));
  // A run killed between the two renames of a replace (no atomic exchange):
  // the earlier result, moved aside under its own token, is put back.
  const std::string marker = slurp(out() / ".morphotex-result");
  const std::string token = marker.substr(marker.find("token ") + 6, 16);
  const fs::path aside = out().string() + ".tmp-" + token + ".old";
  fs::rename(out(), aside);
  ASSERT_EQ(run("solve " + scene_path().string() + " --out " + out().string() + " --alpha 2", work_).code, 1);
  ASSERT_EQ(solve(scene_path()).code, 0);
  EXPECT_FALSE(fs::exists(aside));
  EXPECT_TRUE(fs::exists(out() / "result.obj"));
}

// A container's first process always has the same id: what a killed run left
// must not stop every later run with that id.
TEST_F(Hardening, ARunWithTheSameProcessIdAsAKilledOneSucceeds) {
  if (::system("unshare -pf --mount-proc true 2>/dev/null") != 0)
    GTEST_SKIP() << "needs unshare(1) with PID namespaces (root): cannot make a run whose process id is 1";

  // What the earlier scheme of names would have left for process 1, and what a killed run leaves now.
  for (int k = 0; k < 4; ++k) {
    fs::create_directories(out().string() + ".tmp-1-" + std::to_string(k));
    write(fs::path(out().string() + ".tmp-1-" + std::to_string(k)) / ".morphotex-result", "morphotex output 1\n");
  }
  for (int run_number = 0; run_number < 2; ++run_number) {
    const Outcome r = run(solve_args(scene_path(), ""), work_, "unshare -pf --mount-proc ");
    EXPECT_EQ(r.code, 0) << r.err;
  }
  EXPECT_TRUE(fs::exists(out() / "result.obj"));
}

TEST_F(Hardening, AReadOnlyEarlierResultIsReplacedWithoutLeftovers) {
  ASSERT_EQ(solve(scene_path()).code, 0);
  fs::permissions(out(), fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                             fs::perms::others_read);
  const Outcome r = solve(scene_path(), "--alpha 0.4");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_DOUBLE_EQ(json::parse(slurp(out() / "report.json"))["params"]["alpha"].get<double>(), 0.4);
  for (const auto& e : fs::directory_iterator(work_))
    EXPECT_EQ(e.path().filename().string().find("out.tmp"), std::string::npos) << e.path();
}

// 12. Messages name the culprit, exit codes tell input from machine.
TEST_F(Hardening, MessagesNameTheCulprit) {
  Outcome r = run("solve " + scene_path().string() + " --out ''", work_);
  EXPECT_EQ(r.code, 1);
  EXPECT_NE(r.err.find("the output folder's name is empty"), std::string::npos) << r.err;
  fs::create_symlink("loop.json", work_ / "scene" / "loop.json");
  expect_refused(work_ / "scene" / "loop.json", "loop.json");
  write(work_ / "scene" / "big.json", R"({"mesh": "mesh.off", "image": "photo.png", "features": [{"vertex": 1, "pixel": [1e400, 2]}]})");
  expect_refused(work_ / "scene" / "big.json", "big.json: not valid JSON");
  json doc = scene_;
  doc["mesh"] = "";
  expect_refused(write_scene(doc), "edited.json: \"mesh\" is empty");
  doc = scene_;
  doc["params"] = {{"alpha", 3}};
  expect_refused(write_scene(doc), "edited.json (params and flags): alpha must be in [0, 1]");
  r = run("solve " + scene_path().string() + " --out " + out().string() + " --threads 0", work_);
  EXPECT_NE(r.code, 0);
  EXPECT_LT(r.err.size(), 120u) << r.err;
  expect_refused(with_mesh("cut.off", "OFF\n4 4 0\n" + kTetVertices + "3 0 2 1\n"),
                 "the file ends after 1 of the header's 4 faces");
  std::string stl(84 + 50 * 3, '\0');
  stl[80] = 12; // declares 12 triangles, holds 3
  expect_refused(with_mesh("cut.stl", stl), "cut.stl: the binary STL file declares 12 triangles");
}

TEST_F(Hardening, APhotoWithNoSubjectIsWarnedAbout) {
  // The generated photo with its alpha set to 0 everywhere, as a 32-bit TGA.
  std::string tga = std::string{0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0} + le16(800) + le16(600) + std::string{32, 8};
  for (int k = 0; k < 800 * 600; ++k) tga += std::string{0x40, 0x50, 0x60, 0};
  const Outcome r = solve(with_photo("clear.tga", tga));
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("warning: the photo's alpha channel is transparent everywhere"), std::string::npos) << r.out;
  // A mask that covers no pixel is named as the mask, not as the photo's alpha.
  json doc = scene_;
  doc["mask"] = {{"polygons", {{{-50.0, -50.0}, {-10.0, -50.0}, {-10.0, -10.0}}}}};
  const Outcome m = solve(write_scene(doc));
  EXPECT_EQ(m.code, 0) << m.err;
  EXPECT_NE(m.out.find("warning: the scene's mask covers no pixel of the photo"), std::string::npos) << m.out;
  EXPECT_EQ(m.out.find("alpha channel"), std::string::npos) << m.out;
}

// --silhouette on a photo with neither alpha nor mask was silently ignored.
TEST_F(Hardening, AnOutlineWeightWithoutASubjectIsWarnedAbout) {
  std::string tga = std::string{0, 0, 2, 0, 0, 0, 0, 0, 0, 0, 0, 0} + le16(800) + le16(600) + std::string{24, 0};
  for (int k = 0; k < 800 * 600; ++k) tga += std::string{0x40, 0x50, 0x60};
  const fs::path scene = with_photo("opaque.tga", tga);
  Outcome r = solve(scene, "--silhouette 5");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("warning: --silhouette: the photo has no subject"), std::string::npos) << r.out;
  EXPECT_NE(slurp(out() / "report.json").find("--silhouette: the photo has no subject"), std::string::npos);
  r = solve(scene);
  EXPECT_EQ(r.out.find("--silhouette"), std::string::npos) << "no warning when the flag is not given: " << r.out;
}

// report.json holds every setting of the run, so that it can be run again.
TEST_F(Hardening, TheReportHoldsEverySettingOfTheRun) {
  const Outcome r = solve(scene_path(), "--linear-solver ldlt");
  ASSERT_EQ(r.code, 0) << r.err;
  const json params = json::parse(slurp(out() / "report.json"))["params"];
  EXPECT_EQ(params["linear_solver"], "ldlt");
  for (const char* key : {"silhouette_reach", "arap_iterations", "tikhonov", "geodesic_tolerance", "bending",
                          "grazing_angle", "silhouette_margin", "silhouette_max_pairs", "global_camera"})
    EXPECT_TRUE(params.contains(key)) << key;
  json doc = scene_;
  doc["camera"] = {{"M", {{100.0, 0.0, 0.0}, {0.0, -100.0, 0.0}}}, {"c", {400.0, 300.0}}};
  ASSERT_EQ(solve(write_scene(doc)).code, 0);
  const json known = json::parse(slurp(out() / "report.json"))["params"]["known_camera"];
  EXPECT_DOUBLE_EQ(known["M"][1][1].get<double>(), -100.0);
  EXPECT_DOUBLE_EQ(known["c"][0].get<double>(), 400.0);
}

// Read as other tools write them: a pixel a rounding error outside the photo.
TEST_F(Hardening, APixelARoundingErrorOutsideThePhotoIsOnItsBorder) {
  json doc = scene_;
  doc["features"][3]["pixel"] = {800.000001, doc["features"][3]["pixel"][1]};
  EXPECT_EQ(solve(write_scene(doc)).code, 0);
  doc["features"][3]["pixel"] = {801.0, doc["features"][3]["pixel"][1]};
  expect_refused(write_scene(doc), "feature 3: pixel (801");
}

// The report says how closely the texture passes through each feature.
TEST_F(Hardening, TheReportHasTheTexturesErrorAtTheFeatures) {
  ASSERT_EQ(solve(scene_path(), "--no-deform --epsilon 1e-5").code, 0);
  const json tight = json::parse(slurp(out() / "report.json"));
  ASSERT_EQ(solve(scene_path(), "--no-deform --epsilon 0.01").code, 0);
  const json loose = json::parse(slurp(out() / "report.json"));
  // The features' pixels carry 0.5 px of noise: only a camera dominated by
  // its own feature (epsilon -> 0) passes through it.
  EXPECT_LT(tight["texture_reprojection_error"]["max"].get<double>(), 0.3);
  EXPECT_GT(loose["texture_reprojection_error"]["mean"].get<double>(), 1.0);
  ASSERT_EQ(tight["feature_errors"].size(), scene_["features"].size());
  EXPECT_TRUE(tight["feature_errors"][0].contains("texture_error"));
}
