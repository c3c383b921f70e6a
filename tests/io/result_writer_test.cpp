#include "core/error.h"
#include "io/atomic_output.h"
#include "io/fill_texture.h"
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
  EXPECT_NE(text.find("vn 0 0 1\n"), std::string::npos);  // the triangle faces +z: a smooth normal per vertex
  EXPECT_NE(text.find("usemtl photo\nf 1/1/1 2/2/2 3/3/3"), std::string::npos);
  EXPECT_LT(text.find("s 1\n"), text.find("\nf ")) << "one smoothing group before the faces";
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

#include "core/synthetic_scene.h"
#include "io/gltf_writer.h"

#include <tiny_gltf.h>

TEST(GltfWriter, BinaryGltfHasTheEmbeddedPhotoAndBothMaterials) {
  const auto scene = core::make_bent_tube_scene({.segments = 16, .rings = 12, .width = 160, .height = 120});
  core::Solver solver(scene.problem, core::SolverParams{});
  const core::Snapshot snap = *solver.step();
  io::Image photo{160, 120, scene.rgba, true};
  const fs::path path = fs::temp_directory_path() / "morphotex_test.glb";
  io::write_glb(path.string(), scene.problem.mesh.F, snap, photo);
  tinygltf::Model model;
  tinygltf::TinyGLTF loader;
  std::string err, warn;
  ASSERT_TRUE(loader.LoadBinaryFromFile(&model, &err, &warn, path.string())) << err;
  ASSERT_EQ(model.images.size(), 1u);
  EXPECT_EQ(model.images[0].mimeType, "image/png");
  EXPECT_EQ(model.images[0].width, 160);
  ASSERT_EQ(model.meshes.size(), 1u);
  ASSERT_EQ(model.meshes[0].primitives.size(), 2u);
  const auto& textured = model.meshes[0].primitives[0];
  EXPECT_EQ(model.materials[textured.material].pbrMetallicRoughness.baseColorTexture.index, 0);
  EXPECT_EQ(model.accessors[textured.attributes.at("POSITION")].count,
            static_cast<std::size_t>(scene.problem.mesh.vertex_count()));
  std::size_t faces = 0;
  for (const auto& p : model.meshes[0].primitives) faces += model.accessors[p.indices].count / 3;
  EXPECT_EQ(faces, static_cast<std::size_t>(scene.problem.mesh.face_count()));
  fs::remove(path);
}

#include "io/preview.h"

// The preview of a small photo (297 x 47) was 1218 x 194: panels as small as the photo.
TEST(Preview, ASmallPhotoIsEnlargedToPanelsOf400Pixels) {
  const core::SyntheticScene scene = core::make_bent_tube_scene();
  io::Image photo;
  photo.width = 297;
  photo.height = 47;
  photo.rgba.assign(static_cast<std::size_t>(297) * 47 * 4, 180);
  const Eigen::MatrixXd uv = Eigen::MatrixXd::Zero(scene.problem.mesh.V.rows(), 2);
  const std::vector<std::uint8_t> textured(static_cast<std::size_t>(scene.problem.mesh.F.rows()), 0);
  core::AffineCamera camera;
  camera.M << 100, 0, 0, 0, -100, 0;
  camera.c << 150, 24;
  const io::Image preview = io::render_preview(scene.problem.mesh.V, scene.problem.mesh.V, scene.problem.mesh.F, uv,
                                               textured, photo, camera, Eigen::MatrixXd(0, 2), 0, 0);
  // 400 high would make panels 2,528 wide; four of them are held to about 4,000 pixels.
  EXPECT_GE(preview.height, 150);
  EXPECT_LE(preview.width, 4100);
  const io::Image tall = io::render_preview(scene.problem.mesh.V, scene.problem.mesh.V, scene.problem.mesh.F, uv, textured,
                                            io::Image{120, 90, std::vector<std::uint8_t>(120 * 90 * 4, 180), false},
                                            camera, Eigen::MatrixXd(0, 2), 0, 0);
  EXPECT_EQ(tall.height, 420) << "panels 400 pixels high, a 20-pixel border";
}

// The fill's picture of a very large mesh stays a size that viewers load:
// its cells shrink rather than the picture passing kMaxFillSide.
TEST(FillTexture, AHugeFillTakesSmallerCellsNotABiggerPicture) {
  const Eigen::Index faces = 2'200'000;
  Eigen::MatrixXi F(faces, 3);
  F.col(0).setZero();
  F.col(1).setOnes();
  F.col(2).setConstant(2);
  morphotex::core::SurfaceFill fill;
  fill.colour = Eigen::MatrixXf::Constant(3, 3, 0.5f);
  fill.coloured.assign(3, 1);
  fill.filled.assign(static_cast<std::size_t>(faces), 1);
  const morphotex::io::FillTexture texture = morphotex::io::bake_fill_texture(F, fill);
  EXPECT_LE(texture.image.width, morphotex::io::kMaxFillSide);
  EXPECT_LE(texture.image.height, morphotex::io::kMaxFillSide);
  ASSERT_EQ(texture.uv.size(), static_cast<std::size_t>(faces) * 3);
  for (const Eigen::Vector2d& t : {texture.uv.front(), texture.uv.back()}) {
    EXPECT_GT(t.x(), 0.0);
    EXPECT_LT(t.x(), 1.0);
    EXPECT_GT(t.y(), 0.0);
    EXPECT_LT(t.y(), 1.0);
  }
  EXPECT_NE(texture.uv[0], texture.uv[1]);
  EXPECT_EQ(texture.image.rgba[0], 128) << "the fill's grey, rounded";
}
