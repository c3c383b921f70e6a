#include "io/gltf_writer.h"

#include <limits>

#include "core/error.h"
#include "core/operators.h"
#include "io/atomic_output.h"
#include "io/texture_atlas.h"

#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_INCLUDE_STB_IMAGE
#define TINYGLTF_NO_INCLUDE_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include <stb_image.h>
#include <stb_image_write.h>
#include <tiny_gltf.h>

#include <algorithm>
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

namespace {

/// The model's one mesh in a glTF of its own, written atomically.
void finish_and_write(const std::string& path, tinygltf::Model& model, tinygltf::Mesh mesh) {
  model.meshes.push_back(std::move(mesh));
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

tinygltf::Model start_model() {
  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = "morphotex";
  model.buffers.resize(1);
  tinygltf::Sampler sampler;
  sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR_MIPMAP_LINEAR;
  sampler.wrapS = sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  model.samplers.push_back(sampler);
  return model;
}

/// A picture embedded as PNG bytes, as texture `model.textures.size()`.
int add_texture(tinygltf::Model& model, const Image& picture, const std::string& path) {
  std::vector<unsigned char> png;
  stbi_write_png_to_func(
      [](void* context, void* data, int size) {
        auto* out = static_cast<std::vector<unsigned char>*>(context);
        out->insert(out->end(), static_cast<unsigned char*>(data), static_cast<unsigned char*>(data) + size);
      },
      &png, picture.width, picture.height, 4, picture.rgba.data(), picture.width * 4);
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
  return static_cast<int>(model.textures.size()) - 1;
}

/// A matte material: showing `texture`, or grey where it is -1.
void add_material(tinygltf::Model& model, const std::string& name, int texture) {
  tinygltf::Material material;
  material.name = name;
  if (texture >= 0) material.pbrMetallicRoughness.baseColorTexture.index = texture;
  else material.pbrMetallicRoughness.baseColorFactor = {0.55, 0.55, 0.58, 1.0};
  material.pbrMetallicRoughness.metallicFactor = 0.0;
  material.pbrMetallicRoughness.roughnessFactor = 0.9;
  material.doubleSided = false;
  model.materials.push_back(material);
}

tinygltf::Primitive triangles(tinygltf::Model& model, const std::vector<unsigned>& indices, int material) {
  tinygltf::Primitive primitive;
  primitive.indices = add_accessor(model, add_view(model, indices, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                                   TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, indices.size());
  primitive.material = material;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  return primitive;
}

} // namespace

void write_glb(const std::string& path, const Eigen::MatrixXi& F, const core::Snapshot& result,
               const std::vector<const Image*>& photos, const FillTexture* fill) {
  if (photos.size() > 1 || (fill && !fill->empty())) {
    std::vector<AtlasPhoto> sources;
    for (std::size_t k = 0; k < photos.size(); ++k) sources.push_back({photos[k], &result.uv_of(static_cast<int>(k))});
    write_glb(path, F, result.V, bake_atlas(F, result.faces_by_photo(), sources, fill), static_cast<int>(photos.size()));
    return;
  }
  const Image& photo = *photos.at(0);
  const Eigen::MatrixXd& V = result.V;
  const Eigen::MatrixXd N = core::vertex_normals(V, F);
  tinygltf::Model model = start_model();
  std::vector<float> positions, normals, uvs;
  for (Eigen::Index v = 0; v < V.rows(); ++v) {
    for (int k = 0; k < 3; ++k) {
      positions.push_back(static_cast<float>(V(v, k)));
      normals.push_back(static_cast<float>(N(v, k)));
    }
    uvs.push_back(static_cast<float>(result.uv(v, 0) / photo.width));
    uvs.push_back(static_cast<float>(result.uv(v, 1) / photo.height));
  }
  const Eigen::RowVector3d lo = V.colwise().minCoeff(), hi = V.colwise().maxCoeff();
  const int pos = add_accessor(model, add_view(model, positions, TINYGLTF_TARGET_ARRAY_BUFFER),
                               TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, V.rows(),
                               {lo(0), lo(1), lo(2)}, {hi(0), hi(1), hi(2)});
  const int nor = add_accessor(model, add_view(model, normals, TINYGLTF_TARGET_ARRAY_BUFFER),
                               TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, V.rows());
  const int tex = add_accessor(model, add_view(model, uvs, TINYGLTF_TARGET_ARRAY_BUFFER),
                               TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, V.rows());
  add_material(model, "photo", add_texture(model, photo, path));
  add_material(model, "untextured", -1);
  // The textured faces, then the untextured.
  tinygltf::Mesh mesh;
  mesh.name = "morphotex result";
  for (int material = 0; material < 2; ++material) {
    std::vector<unsigned> indices;
    for (Eigen::Index f = 0; f < F.rows(); ++f)
      if ((result.textured[static_cast<std::size_t>(f)] ? 0 : 1) == material)
        for (int k = 0; k < 3; ++k) indices.push_back(static_cast<unsigned>(F(f, k)));
    if (indices.empty()) continue;
    tinygltf::Primitive primitive = triangles(model, indices, material);
    primitive.attributes = {{"POSITION", pos}, {"NORMAL", nor}, {"TEXCOORD_0", tex}};
    mesh.primitives.push_back(primitive);
  }
  finish_and_write(path, model, std::move(mesh));
}

void write_glb(const std::string& path, const Eigen::MatrixXi& F, const Eigen::MatrixXd& V, const TextureAtlas& atlas,
               int photo_count) {
  const Eigen::MatrixXd N = core::vertex_normals(V, F);
  tinygltf::Model model = start_model();
  // A glTF vertex per mesh vertex and atlas coordinate: the OBJ's v/vt pairs.
  std::vector<float> positions, normals, uvs;
  std::vector<int> vertex_of_uv(atlas.uv.size(), -1), vertex_of_bare(static_cast<std::size_t>(V.rows()), -1);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  const auto vertex = [&](int v, int t) {
    int& slot = t >= 0 ? vertex_of_uv[static_cast<std::size_t>(t)] : vertex_of_bare[static_cast<std::size_t>(v)];
    if (slot >= 0) return static_cast<unsigned>(slot);
    slot = static_cast<int>(positions.size() / 3);
    for (int c = 0; c < 3; ++c) {
      positions.push_back(static_cast<float>(V(v, c)));
      normals.push_back(static_cast<float>(N(v, c)));
      lo(c) = std::min<double>(lo(c), positions.back());
      hi(c) = std::max<double>(hi(c), positions.back());
    }
    const Eigen::Vector2d uv = t >= 0 ? atlas.uv[static_cast<std::size_t>(t)] : Eigen::Vector2d::Zero();
    uvs.push_back(static_cast<float>(uv.x()));
    uvs.push_back(static_cast<float>(uv.y()));
    return static_cast<unsigned>(slot);
  };
  // A primitive per source: photo 0, 1, ..., the fill (where a face is filled), the faces of none.
  const bool filled = std::find(atlas.source.begin(), atlas.source.end(), kFillSource) != atlas.source.end();
  const int grey = photo_count + (filled ? 1 : 0), materials = grey + 1;
  const auto material_of = [&](int source) { return source >= 0 ? source : source == kFillSource ? photo_count : grey; };
  std::vector<std::vector<unsigned>> indices(static_cast<std::size_t>(materials));
  for (Eigen::Index f = 0; f < F.rows(); ++f) {
    auto& list = indices[static_cast<std::size_t>(material_of(atlas.source[static_cast<std::size_t>(f)]))];
    for (int k = 0; k < 3; ++k) list.push_back(vertex(F(f, k), atlas.corner(f, k)));
  }
  const std::size_t count = positions.size() / 3;
  const int pos = add_accessor(model, add_view(model, positions, TINYGLTF_TARGET_ARRAY_BUFFER),
                               TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, count, {lo(0), lo(1), lo(2)},
                               {hi(0), hi(1), hi(2)});
  const int nor = add_accessor(model, add_view(model, normals, TINYGLTF_TARGET_ARRAY_BUFFER),
                               TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, count);
  const int tex = add_accessor(model, add_view(model, uvs, TINYGLTF_TARGET_ARRAY_BUFFER),
                               TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, count);
  // One picture, and a material per source on it (the grey one without).
  const int texture = atlas.image.width > 0 ? add_texture(model, atlas.image, path) : -1;
  for (int k = 0; k < photo_count; ++k) add_material(model, material_name(k, photo_count), texture);
  if (filled) add_material(model, material_name(kFillSource, photo_count), texture);
  add_material(model, material_name(kNoSource, photo_count), -1);
  tinygltf::Mesh mesh;
  mesh.name = "morphotex result";
  for (int material = 0; material < materials; ++material) {
    if (indices[static_cast<std::size_t>(material)].empty()) continue;
    tinygltf::Primitive primitive = triangles(model, indices[static_cast<std::size_t>(material)], material);
    primitive.attributes = {{"POSITION", pos}, {"NORMAL", nor}};
    if (material != grey) primitive.attributes["TEXCOORD_0"] = tex;
    mesh.primitives.push_back(primitive);
  }
  finish_and_write(path, model, std::move(mesh));
}

} // namespace morphotex::io
