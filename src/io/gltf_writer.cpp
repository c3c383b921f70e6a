#include "io/gltf_writer.h"

#include <limits>

#include "core/error.h"
#include "core/operators.h"
#include "io/atomic_output.h"

#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_INCLUDE_STB_IMAGE
#define TINYGLTF_NO_INCLUDE_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <stb_image.h>
#include <stb_image_write.h>
#include <tiny_gltf.h>

#include <cstring>
#include <filesystem>

namespace morphotex::io {

namespace {

template <typename T>
int add_view(tinygltf::Model& model, const std::vector<T>& data, int target) {
  auto& buffer = model.buffers[0].data;
  while (buffer.size() % 4) buffer.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buffer.size();
  view.byteLength = data.size() * sizeof(T);
  view.target = target;
  const auto* bytes = reinterpret_cast<const unsigned char*>(data.data());
  buffer.insert(buffer.end(), bytes, bytes + view.byteLength);
  model.bufferViews.push_back(view);
  return static_cast<int>(model.bufferViews.size()) - 1;
}

int add_accessor(tinygltf::Model& model, int view, int component, int type, std::size_t count,
                 std::vector<double> min = {}, std::vector<double> max = {}) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.componentType = component;
  a.type = type;
  a.count = count;
  a.minValues = std::move(min);
  a.maxValues = std::move(max);
  model.accessors.push_back(a);
  return static_cast<int>(model.accessors.size()) - 1;
}

} // namespace

void write_glb(const std::string& path, const Eigen::MatrixXi& F, const core::Snapshot& result, const Image& photo) {
  write_glb(path, F, result, std::vector<const Image*>{&photo});
}

void write_glb(const std::string& path, const Eigen::MatrixXi& F, const core::Snapshot& result,
               const std::vector<const Image*>& photos, const FillTexture* fill) {
  const Eigen::MatrixXd& V = result.V;
  const Eigen::MatrixXd N = core::vertex_normals(V, F);
  const int n_photos = static_cast<int>(photos.size());
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "morphotex";
  model.buffers.resize(1);

  std::vector<float> positions, normals;
  for (Eigen::Index v = 0; v < V.rows(); ++v)
    for (int k = 0; k < 3; ++k) {
      positions.push_back(static_cast<float>(V(v, k)));
      normals.push_back(static_cast<float>(N(v, k)));
    }
  const Eigen::RowVector3d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
  const int pos = add_accessor(model, add_view(model, positions, TINYGLTF_TARGET_ARRAY_BUFFER),
                               TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, V.rows(),
                               {lo(0), lo(1), lo(2)}, {hi(0), hi(1), hi(2)});
  const int nor = add_accessor(model, add_view(model, normals, TINYGLTF_TARGET_ARRAY_BUFFER),
                               TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, V.rows());
  // One set of texture coordinates per photo: a vertex on a seam has one in each.
  std::vector<int> tex;
  for (int p = 0; p < n_photos; ++p) {
    const Eigen::MatrixXd& uv = p == 0 ? result.uv : result.more_photos[static_cast<std::size_t>(p - 1)].uv;
    std::vector<float> uvs;
    for (Eigen::Index v = 0; v < V.rows(); ++v) {
      uvs.push_back(static_cast<float>(uv(v, 0) / photos[p]->width));
      uvs.push_back(static_cast<float>(uv(v, 1) / photos[p]->height));
    }
    tex.push_back(add_accessor(model, add_view(model, uvs, TINYGLTF_TARGET_ARRAY_BUFFER),
                               TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, V.rows()));
  }

  tinygltf::Sampler sampler;
  sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
  sampler.wrapS = sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  model.samplers.push_back(sampler);
  // A picture embedded as PNG bytes, and a material that shows it.
  const auto add_textured_material = [&](const Image& photo, const std::string& name) {
    std::vector<unsigned char> png;
    stbi_write_png_to_func(
        [](void* context, void* data, int size) {
          auto* out = static_cast<std::vector<unsigned char>*>(context);
          out->insert(out->end(), static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + size);
        },
        &png, photo.width, photo.height, 4, photo.rgba.data(), photo.width * 4);
    if (png.empty()) throw IoError(path + ": cannot encode the photo");
    tinygltf::Image image;
    image.mimeType = "image/png";
    image.bufferView = add_view(model, png, 0);
    model.bufferViews.back().target = 0;
    model.images.push_back(image);
    tinygltf::Texture texture;
    texture.source = static_cast<int>(model.images.size()) - 1;
    texture.sampler = 0;
    model.textures.push_back(texture);
    tinygltf::Material material;
    material.name = name;
    material.pbrMetallicRoughness.baseColorTexture.index = static_cast<int>(model.textures.size()) - 1;
    material.pbrMetallicRoughness.metallicFactor = 0.0;
    material.pbrMetallicRoughness.roughnessFactor = 0.9;
    material.doubleSided = false;
    model.materials.push_back(material);
  };
  for (int p = 0; p < n_photos; ++p) add_textured_material(*photos[p], n_photos == 1 ? "photo" : "photo" + std::to_string(p));
  if (fill) add_textured_material(fill->image, "fill");
  tinygltf::Material grey;
  grey.name = "untextured";
  grey.pbrMetallicRoughness.baseColorFactor = {0.55, 0.55, 0.58, 1.0};
  grey.pbrMetallicRoughness.metallicFactor = 0.0;
  grey.pbrMetallicRoughness.roughnessFactor = 0.9;
  model.materials.push_back(grey);

  const int fill_material = fill ? n_photos : -1;
  const int grey_material = fill ? n_photos + 1 : n_photos;
  // A primitive per photo with the faces it textures, then the filled faces, then the untextured.
  const auto material_of = [&](Eigen::Index f) {
    if (fill && fill->slot[static_cast<std::size_t>(f)] >= 0) return fill_material;
    if (n_photos == 1) return result.textured[f] ? 0 : grey_material;
    const int p = result.face_photo.empty() ? -1 : result.face_photo[static_cast<std::size_t>(f)];
    return p < 0 ? grey_material : p;
  };
  tinygltf::Mesh mesh;
  mesh.name = "morphotex result";
  for (int material = 0; material <= grey_material; ++material) {
    if (material == fill_material) {
      // Its own corners: each filled face has its triangle in the fill's picture.
      std::vector<float> corner_positions, corner_normals, corner_uvs;
      std::vector<unsigned> indices;
      for (Eigen::Index f = 0; f < F.rows(); ++f) {
        const int slot = fill->slot[static_cast<std::size_t>(f)];
        if (slot < 0) continue;
        for (int k = 0; k < 3; ++k) {
          for (int c = 0; c < 3; ++c) {
            corner_positions.push_back(static_cast<float>(V(F(f, k), c)));
            corner_normals.push_back(static_cast<float>(N(F(f, k), c)));
          }
          const Eigen::Vector2d& t = fill->uv[static_cast<std::size_t>(slot) * 3 + k];
          corner_uvs.push_back(static_cast<float>(t.x()));
          corner_uvs.push_back(static_cast<float>(t.y()));
          indices.push_back(static_cast<unsigned>(indices.size()));
        }
      }
      const std::size_t corners = indices.size();
      Eigen::Vector3d c_lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), c_hi = -c_lo;
      for (std::size_t i = 0; i < corners; ++i)
        for (int c = 0; c < 3; ++c) {
          c_lo(c) = std::min<double>(c_lo(c), corner_positions[i * 3 + c]);
          c_hi(c) = std::max<double>(c_hi(c), corner_positions[i * 3 + c]);
        }
      tinygltf::Primitive primitive;
      primitive.attributes = {
          {"POSITION", add_accessor(model, add_view(model, corner_positions, TINYGLTF_TARGET_ARRAY_BUFFER),
                                    TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, corners,
                                    {c_lo(0), c_lo(1), c_lo(2)}, {c_hi(0), c_hi(1), c_hi(2)})},
          {"NORMAL", add_accessor(model, add_view(model, corner_normals, TINYGLTF_TARGET_ARRAY_BUFFER),
                                  TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, corners)},
          {"TEXCOORD_0", add_accessor(model, add_view(model, corner_uvs, TINYGLTF_TARGET_ARRAY_BUFFER),
                                      TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, corners)}};
      primitive.indices = add_accessor(model, add_view(model, indices, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                                       TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, corners);
      primitive.material = material;
      primitive.mode = TINYGLTF_MODE_TRIANGLES;
      if (corners > 0) mesh.primitives.push_back(primitive);
      continue;
    }
    std::vector<unsigned> indices;
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      if (material_of(f) == material)
        for (int k = 0; k < 3; ++k) indices.push_back(static_cast<unsigned>(F(f, k)));
    if (indices.empty()) continue;
    tinygltf::Primitive primitive;
    primitive.attributes = {{"POSITION", pos}, {"NORMAL", nor}, {"TEXCOORD_0", tex[material < n_photos ? material : 0]}};
    primitive.indices = add_accessor(model, add_view(model, indices, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                                     TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, indices.size());
    primitive.material = material;
    primitive.mode = TINYGLTF_MODE_TRIANGLES;
    mesh.primitives.push_back(primitive);
  }
  model.meshes.push_back(mesh);
  tinygltf::Node node;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.nodes = {0};
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  write_atomically(path, [&](const std::string& temporary) {
    tinygltf::TinyGLTF writer;
    if (!writer.WriteGltfSceneToFile(&model, temporary, true, true, false, true))
      throw EnvironmentError(path + ": cannot write the glTF file");
  });
}

} // namespace morphotex::io
