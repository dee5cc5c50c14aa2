// glTF 2.0 writer: the LOD chain as one asset with a MSFT_lod chain, standalone per-LOD
// assets, and a .gltf + .bin variant with external textures (DESIGN.md output table). Follows the
// glTF 2.0 specification (GLB container §4.4, accessors, KHR_materials-free PBR metallic-roughness),
// MSFT_lod (node LODs, ids ordered from the highest to the lowest level of detail,
// MSFT_screencoverage in the node's extras), KHR_mesh_quantization and EXT_meshopt_compression
// (fallback buffer without data at index >= 1, tagged `fallback`, both extensions required), and
// EXT_texture_webp and KHR_texture_basisu (the WebP / KTX2 image as the extension's source;
// required without a fallback image, only used when the texture's own `source` is a PNG / JPEG
// fallback).
//
// The JSON is built with nlohmann::ordered_json rather than tinygltf's serializer: tinygltf 2.7
// drops the extensions of buffers and bufferViews, which EXT_meshopt_compression needs. The tests
// read the files back with tinygltf's loader and the Khronos validator.
#include "quadparam/export/gltf_writer.h"

#include "quadparam/export/version.h"

#include <nlohmann/json.hpp>

#ifdef QUADPARAM_HAS_MESHOPT
#include <meshoptimizer.h>
#endif

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <span>
#include <stdexcept>

namespace quadparam {

namespace {

using Json = nlohmann::ordered_json;

constexpr int kArrayBuffer = 34962;
constexpr int kElementArrayBuffer = 34963;
constexpr int kFloat = 5126;
constexpr int kShort = 5122;
constexpr int kUnsignedShort = 5123;
constexpr int kUnsignedInt = 5125;

// One level's vertex streams in the output frame (Y-up metres), flattened.
struct LevelStreams {
  std::vector<float> positions; // 3 per vertex
  std::vector<float> normals;   // 3 per vertex, unit
  std::vector<float> tangents;  // 4 per vertex, unit xyz, w = +-1
  std::vector<float> uvs;       // 2 per vertex
  std::vector<std::uint32_t> indices;
  std::array<float, 3> min{}, max{};
  std::size_t n_vertices() const { return positions.size() / 3; }
};

Vec3f any_perpendicular(const Vec3f& n) {
  const Vec3f axis = std::abs(n.x()) < 0.9f ? Vec3f::UnitX() : Vec3f::UnitY();
  return n.cross(axis).normalized();
}

LevelStreams convert_level(const LevelMesh& mesh, UpAxis up, double unit_scale) {
  LevelStreams s;
  const std::size_t n = mesh.n_vertices();
  s.positions.resize(3 * n);
  s.normals.resize(3 * n);
  s.tangents.resize(4 * n);
  s.uvs.resize(2 * n);
  s.min.fill(std::numeric_limits<float>::max());
  s.max.fill(std::numeric_limits<float>::lowest());
  const float scale = static_cast<float>(unit_scale);
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3f p = to_y_up(mesh.positions[i], up) * scale;
    Vec3f nrm = to_y_up(mesh.normals[i], up);
    const float nl = nrm.norm();
    nrm = nl > 1e-20f ? Vec3f(nrm / nl) : Vec3f::UnitY();
    Vec3f t = to_y_up(Vec3f(mesh.tangents[i].head<3>()), up);
    const float tl = t.norm();
    t = tl > 1e-12f ? Vec3f(t / tl) : any_perpendicular(nrm);
    for (int c = 0; c < 3; ++c) {
      s.positions[3 * i + c] = p[c];
      s.normals[3 * i + c] = nrm[c];
      s.tangents[4 * i + c] = t[c];
      s.min[c] = std::min(s.min[c], p[c]);
      s.max[c] = std::max(s.max[c], p[c]);
    }
    s.tangents[4 * i + 3] = mesh.tangents[i].w() < 0.0f ? -1.0f : 1.0f;
    s.uvs[2 * i] = mesh.uvs[i].x();
    s.uvs[2 * i + 1] = mesh.uvs[i].y();
  }
  s.indices = mesh.indices;
  return s;
}

// Position quantization shared by every level of one asset (KHR_mesh_quantization): unsigned
// 16-bit integers on a uniform grid; the node transform maps them back to metres.
struct PositionGrid {
  std::array<double, 3> origin{};
  double step = 1.0;
};

PositionGrid make_grid(const std::vector<const LevelStreams*>& levels) {
  std::array<float, 3> lo, hi;
  lo.fill(std::numeric_limits<float>::max());
  hi.fill(std::numeric_limits<float>::lowest());
  for (const LevelStreams* s : levels)
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], s->min[c]);
      hi[c] = std::max(hi[c], s->max[c]);
    }
  PositionGrid g;
  double extent = 0.0;
  for (int c = 0; c < 3; ++c) {
    g.origin[c] = lo[c];
    extent = std::max(extent, static_cast<double>(hi[c]) - lo[c]);
  }
  g.step = extent > 0.0 ? extent / 65535.0 : 1.0;
  return g;
}

template <class T> void append_pod(std::vector<std::uint8_t>& out, const T& value) {
  const auto* p = reinterpret_cast<const std::uint8_t*>(&value);
  out.insert(out.end(), p, p + sizeof(T));
}

void pad_to(std::vector<std::uint8_t>& out, std::size_t alignment, std::uint8_t fill = 0) {
  while (out.size() % alignment != 0) out.push_back(fill);
}

// The glTF extension an image of this MIME type needs, or nullptr for PNG / JPEG.
const char* texture_extension(const std::string& mime_type) {
  if (mime_type == "image/webp") return "EXT_texture_webp";
  if (mime_type == "image/ktx2") return "KHR_texture_basisu";
  return nullptr;
}

std::int16_t snorm16(float v) {
  return static_cast<std::int16_t>(std::lround(std::clamp(v, -1.0f, 1.0f) * 32767.0f));
}
std::uint16_t unorm16(float v) {
  return static_cast<std::uint16_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 65535.0f));
}

Json number_array(std::initializer_list<double> values) {
  Json a = Json::array();
  for (double v : values) a.push_back(v);
  return a;
}

// Builds one glTF document: JSON plus buffer 0 (GLB BIN chunk or asset.bin).
class GltfBuilder {
public:
  enum class Images { embedded, files };

  // streams: every level of `content` converted by convert_level() (shared between the assets).
  GltfBuilder(const AssetContent& content, const std::vector<LevelStreams>& streams, bool compress, Images images,
              bool texture_fallback)
      : content_(content), streams_(streams), compress_(compress), images_(images), fallback_(texture_fallback) {}

  // levels: the level indices this asset holds; lod_chain: finest node lists the others.
  void build(const std::vector<int>& levels, bool lod_chain, const std::string& bin_uri);

  const Json& json() const { return doc_; }
  const std::vector<std::uint8_t>& bin() const { return bin_; }

private:
  int add_view(std::span<const std::uint8_t> bytes, int target, int stride);
  int add_meshopt_view(const std::vector<std::uint8_t>& encoded, std::size_t raw_size, std::size_t count, int stride,
                       const char* mode, int target, bool view_stride);
  int add_vertex_view(const std::vector<std::uint8_t>& bytes, std::size_t count, int stride);
  int add_index_view(const std::vector<std::uint8_t>& bytes, std::size_t count, int index_size,
                     const std::vector<std::uint32_t>& indices);
  int add_accessor(Json accessor);
  Json add_mesh_primitive(const LevelStreams& s, int material, const PositionGrid& grid);
  int add_image(const std::string& name, const EncodedImage& image, const std::string& file_name);
  int add_texture(const std::string& name, const EncodedImage& image, const std::string& file_name,
                  const EncodedImage& fallback, const std::string& fallback_file);

  const AssetContent& content_;
  const std::vector<LevelStreams>& streams_;
  bool compress_;
  Images images_;
  bool fallback_; // WebP textures get their PNG / JPEG image as `source`
  Json doc_;
  std::vector<std::uint8_t> bin_;  // buffer 0
  std::size_t fallback_size_ = 0; // buffer 1 (compressed assets only)
};

int GltfBuilder::add_view(std::span<const std::uint8_t> bytes, int target, int stride) {
  pad_to(bin_, 4);
  Json view;
  view["buffer"] = 0;
  view["byteOffset"] = bin_.size();
  view["byteLength"] = bytes.size();
  if (stride > 0) view["byteStride"] = stride;
  if (target > 0) view["target"] = target;
  bin_.insert(bin_.end(), bytes.begin(), bytes.end());
  doc_["bufferViews"].push_back(std::move(view));
  return static_cast<int>(doc_["bufferViews"].size()) - 1;
}

#ifdef QUADPARAM_HAS_MESHOPT
// One EXT_meshopt_compression bufferView: the encoded data in buffer 0, the uncompressed size
// reserved in the data-less fallback buffer 1.
int GltfBuilder::add_meshopt_view(const std::vector<std::uint8_t>& encoded, std::size_t raw_size, std::size_t count,
                                  int stride, const char* mode, int target, bool view_stride) {
  pad_to(bin_, 4);
  Json ext;
  ext["buffer"] = 0;
  ext["byteOffset"] = bin_.size();
  ext["byteLength"] = encoded.size();
  ext["byteStride"] = stride;
  ext["mode"] = mode;
  ext["count"] = count;
  bin_.insert(bin_.end(), encoded.begin(), encoded.end());
  fallback_size_ = (fallback_size_ + 3) / 4 * 4;
  Json view;
  view["buffer"] = 1;
  view["byteOffset"] = fallback_size_;
  view["byteLength"] = raw_size;
  if (view_stride) view["byteStride"] = stride;
  view["target"] = target;
  view["extensions"]["EXT_meshopt_compression"] = std::move(ext);
  fallback_size_ += raw_size;
  doc_["bufferViews"].push_back(std::move(view));
  return static_cast<int>(doc_["bufferViews"].size()) - 1;
}
#endif

int GltfBuilder::add_vertex_view(const std::vector<std::uint8_t>& bytes, std::size_t count, int stride) {
  if (!compress_) return add_view(bytes, kArrayBuffer, 0);
#ifdef QUADPARAM_HAS_MESHOPT
  std::vector<std::uint8_t> encoded(meshopt_encodeVertexBufferBound(count, static_cast<std::size_t>(stride)));
  encoded.resize(meshopt_encodeVertexBuffer(encoded.data(), encoded.size(), bytes.data(), count,
                                            static_cast<std::size_t>(stride)));
  return add_meshopt_view(encoded, bytes.size(), count, stride, "ATTRIBUTES", kArrayBuffer, true);
#else
  (void)count;
  (void)stride;
  throw std::invalid_argument("glTF: this build has no meshoptimizer (EXT_meshopt_compression)");
#endif
}

int GltfBuilder::add_index_view(const std::vector<std::uint8_t>& bytes, std::size_t count, int index_size,
                                const std::vector<std::uint32_t>& indices) {
  if (!compress_) return add_view(bytes, kElementArrayBuffer, 0);
#ifdef QUADPARAM_HAS_MESHOPT
  std::size_t n_vertices = 0;
  for (std::uint32_t i : indices) n_vertices = std::max<std::size_t>(n_vertices, std::size_t(i) + 1);
  std::vector<std::uint8_t> encoded(meshopt_encodeIndexBufferBound(count, n_vertices));
  encoded.resize(meshopt_encodeIndexBuffer(encoded.data(), encoded.size(), indices.data(), count));
  return add_meshopt_view(encoded, bytes.size(), count, index_size, "TRIANGLES", kElementArrayBuffer, false);
#else
  (void)count;
  (void)index_size;
  (void)indices;
  throw std::invalid_argument("glTF: this build has no meshoptimizer (EXT_meshopt_compression)");
#endif
}

int GltfBuilder::add_accessor(Json accessor) {
  doc_["accessors"].push_back(std::move(accessor));
  return static_cast<int>(doc_["accessors"].size()) - 1;
}

Json GltfBuilder::add_mesh_primitive(const LevelStreams& s, int material, const PositionGrid& grid) {
  const std::size_t n = s.n_vertices();
  Json attributes;
  std::vector<std::uint8_t> bytes;
  bytes.reserve(std::max(8 * n, 4 * s.indices.size()));
  if (!compress_) {
    auto float_view = [&](const std::vector<float>& v) {
      return add_view({reinterpret_cast<const std::uint8_t*>(v.data()), v.size() * sizeof(float)}, kArrayBuffer, 0);
    };
    Json pos{{"bufferView", float_view(s.positions)}, {"componentType", kFloat}, {"count", n}, {"type", "VEC3"}};
    pos["min"] = number_array({s.min[0], s.min[1], s.min[2]});
    pos["max"] = number_array({s.max[0], s.max[1], s.max[2]});
    attributes["POSITION"] = add_accessor(std::move(pos));
    attributes["NORMAL"] = add_accessor(
        {{"bufferView", float_view(s.normals)}, {"componentType", kFloat}, {"count", n}, {"type", "VEC3"}});
    attributes["TANGENT"] = add_accessor(
        {{"bufferView", float_view(s.tangents)}, {"componentType", kFloat}, {"count", n}, {"type", "VEC4"}});
    attributes["TEXCOORD_0"] = add_accessor(
        {{"bufferView", float_view(s.uvs)}, {"componentType", kFloat}, {"count", n}, {"type", "VEC2"}});
  } else {
    // POSITION: uint16 x3 padded to 8 bytes.
    bytes.clear();
    std::array<std::uint16_t, 3> qmin{65535, 65535, 65535}, qmax{0, 0, 0};
    for (std::size_t i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) {
        const double q = std::round((s.positions[3 * i + c] - grid.origin[c]) / grid.step);
        const auto v = static_cast<std::uint16_t>(std::clamp(q, 0.0, 65535.0));
        qmin[c] = std::min(qmin[c], v);
        qmax[c] = std::max(qmax[c], v);
        append_pod(bytes, v);
      }
      append_pod(bytes, std::uint16_t(0));
    }
    Json pos{{"bufferView", add_vertex_view(bytes, n, 8)}, {"componentType", kUnsignedShort}, {"count", n},
             {"type", "VEC3"}};
    pos["min"] = number_array({double(qmin[0]), double(qmin[1]), double(qmin[2])});
    pos["max"] = number_array({double(qmax[0]), double(qmax[1]), double(qmax[2])});
    attributes["POSITION"] = add_accessor(std::move(pos));
    // NORMAL: int16 normalized x3 padded to 8 bytes.
    bytes.clear();
    for (std::size_t i = 0; i < n; ++i) {
      for (int c = 0; c < 3; ++c) append_pod(bytes, snorm16(s.normals[3 * i + c]));
      append_pod(bytes, std::int16_t(0));
    }
    attributes["NORMAL"] = add_accessor({{"bufferView", add_vertex_view(bytes, n, 8)}, {"componentType", kShort},
                                         {"normalized", true}, {"count", n}, {"type", "VEC3"}});
    // TANGENT: int16 normalized x4.
    bytes.clear();
    for (std::size_t i = 0; i < 4 * n; ++i) append_pod(bytes, snorm16(s.tangents[i]));
    attributes["TANGENT"] = add_accessor({{"bufferView", add_vertex_view(bytes, n, 8)}, {"componentType", kShort},
                                          {"normalized", true}, {"count", n}, {"type", "VEC4"}});
    // TEXCOORD_0: uint16 normalized x2.
    bytes.clear();
    for (std::size_t i = 0; i < 2 * n; ++i) append_pod(bytes, unorm16(s.uvs[i]));
    attributes["TEXCOORD_0"] = add_accessor({{"bufferView", add_vertex_view(bytes, n, 4)},
                                             {"componentType", kUnsignedShort}, {"normalized", true},
                                             {"count", n}, {"type", "VEC2"}});
  }
  // Indices: uint16 when every index stays below the primitive-restart value 65535.
  const bool short_indices = n < 65535;
  bytes.clear();
  for (std::uint32_t i : s.indices) {
    if (short_indices) append_pod(bytes, static_cast<std::uint16_t>(i));
    else append_pod(bytes, i);
  }
  const int index_view = add_index_view(bytes, s.indices.size(), short_indices ? 2 : 4, s.indices);
  const int index_accessor = add_accessor({{"bufferView", index_view},
                                           {"componentType", short_indices ? kUnsignedShort : kUnsignedInt},
                                           {"count", s.indices.size()}, {"type", "SCALAR"}});
  Json primitive;
  primitive["attributes"] = std::move(attributes);
  primitive["indices"] = index_accessor;
  primitive["material"] = material;
  primitive["mode"] = 4;
  return primitive;
}

int GltfBuilder::add_image(const std::string& name, const EncodedImage& image, const std::string& file_name) {
  Json img;
  img["name"] = name;
  if (images_ == Images::files) {
    img["uri"] = file_name;
  } else {
    // Image views carry no target and no stride; they are never meshopt-compressed.
    pad_to(bin_, 4);
    Json view{{"buffer", 0}, {"byteOffset", bin_.size()}, {"byteLength", image.bytes.size()}};
    bin_.insert(bin_.end(), image.bytes.begin(), image.bytes.end());
    doc_["bufferViews"].push_back(std::move(view));
    img["bufferView"] = static_cast<int>(doc_["bufferViews"].size()) - 1;
    img["mimeType"] = image.mime_type;
  }
  doc_["images"].push_back(std::move(img));
  return static_cast<int>(doc_["images"].size()) - 1;
}

// A texture (sampler 0) of `image`; a WebP or KTX2 image is the source of the texture's
// EXT_texture_webp / KHR_texture_basisu, with `fallback` as the core `source` when fallbacks are on.
int GltfBuilder::add_texture(const std::string& name, const EncodedImage& image, const std::string& file_name,
                             const EncodedImage& fallback, const std::string& fallback_file) {
  Json texture{{"sampler", 0}};
  const char* extension = texture_extension(image.mime_type);
  if (extension == nullptr) {
    texture["source"] = add_image(name, image, file_name);
    texture["name"] = name;
  } else {
    const int source = add_image(name, image, file_name);
    if (fallback_) texture["source"] = add_image(name + "_fallback", fallback, fallback_file);
    texture["name"] = name;
    texture["extensions"][extension] = {{"source", source}};
  }
  doc_["textures"].push_back(std::move(texture));
  return static_cast<int>(doc_["textures"].size()) - 1;
}

void GltfBuilder::build(const std::vector<int>& levels, bool lod_chain, const std::string& bin_uri) {
  doc_ = Json::object();
  bin_.clear();
  fallback_size_ = 0;
  doc_["asset"] = {{"version", "2.0"}, {"generator", std::string("quadparam ") + export_version()}};
  Json used = Json::array();
  if (compress_) {
    used.push_back("EXT_meshopt_compression");
    used.push_back("KHR_mesh_quantization");
  }
  if (lod_chain && levels.size() > 1) used.push_back("MSFT_lod");
  // texture extensions in a fixed order
  std::vector<std::string> texture_extensions;
  auto note = [&](const EncodedImage& image) {
    const char* e = texture_extension(image.mime_type);
    if (e != nullptr && std::find(texture_extensions.begin(), texture_extensions.end(), e) == texture_extensions.end())
      texture_extensions.emplace_back(e);
  };
  note(gltf_color_image(content_));
  for (int k : levels) note(gltf_normal_image(content_, static_cast<std::size_t>(k)));
  std::sort(texture_extensions.begin(), texture_extensions.end());
  for (const std::string& e : texture_extensions) used.push_back(e);
  if (!used.empty()) doc_["extensionsUsed"] = used;
  Json required = Json::array();
  if (compress_) {
    required.push_back("EXT_meshopt_compression");
    required.push_back("KHR_mesh_quantization");
  }
  if (!fallback_)
    for (const std::string& e : texture_extensions) required.push_back(e);
  if (!required.empty()) doc_["extensionsRequired"] = std::move(required);
  doc_["scene"] = 0;

  // Nodes: finest first, then the coarser levels in MSFT_lod order (finest -> coarsest).
  std::vector<int> order(levels.rbegin(), levels.rend());
  Json nodes = Json::array();
  doc_["scenes"] = Json::array({Json{{"nodes", Json::array({0})}}});
  doc_["nodes"] = Json::array();
  doc_["meshes"] = Json::array();
  doc_["materials"] = Json::array();
  doc_["textures"] = Json::array();
  doc_["images"] = Json::array();
  doc_["samplers"] = Json::array({Json{{"magFilter", 9729}, {"minFilter", 9987}, {"wrapS", 33071}, {"wrapT", 33071}}});
  doc_["accessors"] = Json::array();
  doc_["bufferViews"] = Json::array();
  doc_["buffers"] = Json::array();

  std::vector<const LevelStreams*> stream_ptrs;
  std::size_t reserve = 0;
  for (int k : levels) {
    stream_ptrs.push_back(&streams_[k]);
    reserve += streams_[k].n_vertices() * 48 + streams_[k].indices.size() * 4 + 64 +
               gltf_normal_image(content_, static_cast<std::size_t>(k)).bytes.size() +
               (fallback_ ? content_.normal_maps[k].bytes.size() : 0);
  }
  bin_.reserve(reserve + gltf_color_image(content_).bytes.size() + (fallback_ ? content_.color.bytes.size() : 0) + 64);
  const PositionGrid grid = compress_ ? make_grid(stream_ptrs) : PositionGrid{};

  // Textures: 0 = colour atlas (shared), then one normal map per level of this asset.
  const EncodedImage& color = gltf_color_image(content_);
  add_texture("atlas_color", color, color_texture_name(color.mime_type), content_.color,
              color_texture_name(content_.color.mime_type));
  // Meshes and materials in level order (mesh i = levels[i]), named by their LOD index.
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const int k = levels[i];
    const int lod = lod_index(content_, k);
    const std::string normal_name = "atlas_normal_LOD" + std::to_string(lod);
    const EncodedImage& normal = gltf_normal_image(content_, static_cast<std::size_t>(k));
    const int normal_texture = add_texture(normal_name, normal, normal_texture_name(lod, normal.mime_type),
                                           content_.normal_maps[k], normal_texture_name(lod));
    Json material;
    material["name"] = lod_name(content_, k);
    material["pbrMetallicRoughness"] = {{"baseColorTexture", {{"index", 0}}},
                                        {"metallicFactor", 0.0},
                                        {"roughnessFactor", static_cast<double>(content_.roughness)}};
    material["normalTexture"] = {{"index", normal_texture}};
    doc_["materials"].push_back(std::move(material));
    Json mesh;
    mesh["name"] = lod_name(content_, k);
    mesh["primitives"] = Json::array({add_mesh_primitive(streams_[k], static_cast<int>(i), grid)});
    const LevelMesh& lm = content_.levels[k];
    mesh["extras"] = {{"lod", lod},
                      {"hierarchy_level", lm.level},
                      {"geometry", lm.geometry},
                      {"simplified", lm.simplified},
                      {"triangles", lm.n_triangles()}};
    doc_["meshes"].push_back(std::move(mesh));
  }
  // AssetContent::origin in the output frame (Y-up metres); with compression plus the quantization
  // grid's origin
  const Vec3 origin = to_y_up(content_.origin, content_.up_axis) * content_.unit_scale;
  for (std::size_t j = 0; j < order.size(); ++j) {
    const int k = order[j];
    const auto mesh_index = static_cast<int>(std::find(levels.begin(), levels.end(), k) - levels.begin());
    Json node;
    node["name"] = lod_name(content_, k);
    node["mesh"] = mesh_index;
    if (compress_) {
      node["translation"] = number_array({origin.x() + grid.origin[0], origin.y() + grid.origin[1], origin.z() + grid.origin[2]});
      node["scale"] = number_array({grid.step, grid.step, grid.step});
    } else if (origin != Vec3::Zero()) {
      node["translation"] = number_array({origin.x(), origin.y(), origin.z()});
    }
    if (j == 0 && lod_chain && order.size() > 1) {
      Json ids = Json::array();
      for (std::size_t m = 1; m < order.size(); ++m) ids.push_back(m);
      node["extensions"]["MSFT_lod"] = {{"ids", ids}};
      // Switching hints that follow the triangle counts: LOD m is shown while the model covers at
      // least (triangles of LOD m+1) / (triangles of LOD 0) of the screen's area, so that the
      // triangles per covered pixel stay about constant; the coarsest is never culled.
      Json coverage = Json::array();
      const double finest = std::max<double>(1.0, static_cast<double>(content_.levels[order[0]].n_triangles()));
      for (std::size_t m = 0; m < order.size(); ++m)
        coverage.push_back(m + 1 < order.size()
                               ? std::min(0.5, static_cast<double>(content_.levels[order[m + 1]].n_triangles()) / finest)
                               : 0.0);
      node["extras"]["MSFT_screencoverage"] = coverage;
    }
    doc_["nodes"].push_back(std::move(node));
  }
  pad_to(bin_, 4);
  Json buffer0{{"byteLength", bin_.size()}};
  if (!bin_uri.empty()) buffer0["uri"] = bin_uri;
  doc_["buffers"].push_back(std::move(buffer0));
  if (compress_) {
    Json fallback{{"byteLength", (fallback_size_ + 3) / 4 * 4}};
    fallback["extensions"]["EXT_meshopt_compression"] = {{"fallback", true}};
    doc_["buffers"].push_back(std::move(fallback));
  }
}

// GLB header and JSON chunk (+ BIN chunk header); the BIN data and its padding follow.
std::vector<std::uint8_t> glb_head(const std::string& json, const std::vector<std::uint8_t>& bin) {
  std::vector<std::uint8_t> out;
  const std::size_t json_len = (json.size() + 3) / 4 * 4;
  const std::size_t bin_len = (bin.size() + 3) / 4 * 4;
  const std::size_t total = 12 + 8 + json_len + (bin.empty() ? 0 : 8 + bin_len);
  if (total > 0xffffffffu) throw ProcessingError("glTF: GLB larger than 4 GiB");
  append_pod(out, std::uint32_t(0x46546C67)); // "glTF"
  append_pod(out, std::uint32_t(2));
  append_pod(out, static_cast<std::uint32_t>(total));
  append_pod(out, static_cast<std::uint32_t>(json_len));
  append_pod(out, std::uint32_t(0x4E4F534A)); // "JSON"
  out.insert(out.end(), json.begin(), json.end());
  pad_to(out, 4, ' ');
  if (!bin.empty()) {
    append_pod(out, static_cast<std::uint32_t>(bin_len));
    append_pod(out, std::uint32_t(0x004E4942)); // "BIN\0"
  }
  return out;
}

std::size_t bin_padding(const std::vector<std::uint8_t>& bin) { return (4 - bin.size() % 4) % 4; }

std::vector<std::uint8_t> glb_container(const std::string& json, const std::vector<std::uint8_t>& bin) {
  std::vector<std::uint8_t> out = glb_head(json, bin);
  out.reserve(out.size() + bin.size() + 4);
  out.insert(out.end(), bin.begin(), bin.end());
  out.insert(out.end(), bin_padding(bin), 0);
  return out;
}

void write_glb_file(const std::filesystem::path& path, const std::string& json, const std::vector<std::uint8_t>& bin) {
  const std::vector<std::uint8_t> head = glb_head(json, bin);
  const char zeros[4] = {0, 0, 0, 0};
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (out) out.write(reinterpret_cast<const char*>(head.data()), static_cast<std::streamsize>(head.size()));
  if (out) out.write(reinterpret_cast<const char*>(bin.data()), static_cast<std::streamsize>(bin.size()));
  if (out) out.write(zeros, static_cast<std::streamsize>(bin_padding(bin)));
  if (!out) throw ProcessingError("cannot write " + path.string());
}

std::vector<LevelStreams> convert_levels(const AssetContent& content, const std::vector<int>& levels) {
  std::vector<LevelStreams> streams(content.levels.size());
  for (int k : levels) streams[k] = convert_level(content.levels[k], content.up_axis, content.unit_scale);
  return streams;
}

void write_file(const std::filesystem::path& path, const void* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (out) out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) throw ProcessingError("cannot write " + path.string());
}

std::vector<int> all_levels(const AssetContent& content) {
  std::vector<int> levels(content.levels.size());
  for (std::size_t k = 0; k < levels.size(); ++k) levels[k] = static_cast<int>(k);
  return levels;
}

} // namespace

bool gltf_compression_available() {
#ifdef QUADPARAM_HAS_MESHOPT
  return true;
#else
  return false;
#endif
}

std::vector<std::uint8_t> make_glb(const AssetContent& content, const GlbSelection& selection) {
  validate_asset_content(content);
  if (selection.compress && !gltf_compression_available())
    throw std::invalid_argument("glTF: this build has no meshoptimizer (EXT_meshopt_compression)");
  if (selection.level >= static_cast<int>(content.levels.size()) || selection.level < -1)
    throw std::invalid_argument("glTF: level " + std::to_string(selection.level) + " out of range");
  const std::vector<int> levels = selection.level < 0 ? all_levels(content) : std::vector<int>{selection.level};
  const std::vector<LevelStreams> streams = convert_levels(content, levels);
  GltfBuilder builder(content, streams, selection.compress, GltfBuilder::Images::embedded, selection.texture_fallback);
  builder.build(levels, selection.level < 0, "");
  return glb_container(builder.json().dump(), builder.bin());
}

AssetFiles write_gltf_assets(const AssetContent& content, const std::filesystem::path& directory,
                             const GltfOptions& options) {
  validate_asset_content(content);
  if (options.compress && !gltf_compression_available())
    throw std::invalid_argument("glTF: this build has no meshoptimizer (EXT_meshopt_compression)");
  std::filesystem::create_directories(directory);
  AssetFiles result;
  auto written = [&](const std::string& name, std::size_t bytes) {
    result.files.push_back(name);
    log_message(options.log, LogLevel::info, "glTF: wrote " + name + " (" + std::to_string(bytes) + " bytes)");
  };
  const std::vector<LevelStreams> streams = convert_levels(content, all_levels(content));
  if (options.write_glb) {
    GltfBuilder builder(content, streams, options.compress, GltfBuilder::Images::embedded, options.texture_fallback);
    builder.build(all_levels(content), true, "");
    const std::string json = builder.json().dump();
    write_glb_file(directory / "asset.glb", json, builder.bin());
    written("asset.glb", std::filesystem::file_size(directory / "asset.glb"));
  }
  if (options.write_lod_files) {
    std::filesystem::create_directories(directory / "lod");
    for (std::size_t k = 0; k < content.levels.size(); ++k) {
      GltfBuilder builder(content, streams, options.compress, GltfBuilder::Images::embedded, options.texture_fallback);
      builder.build({static_cast<int>(k)}, false, "");
      const std::string name = "lod/LOD" + std::to_string(lod_index(content, static_cast<int>(k))) + ".glb";
      write_glb_file(directory / name, builder.json().dump(), builder.bin());
      written(name, std::filesystem::file_size(directory / name));
    }
  }
  if (options.write_gltf) {
    GltfBuilder builder(content, streams, options.compress, GltfBuilder::Images::files, options.texture_fallback);
    builder.build(all_levels(content), true, "asset.bin");
    const std::string text = builder.json().dump(1, '\t') + "\n";
    write_file(directory / "asset.bin", builder.bin().data(), builder.bin().size());
    written("asset.bin", builder.bin().size());
    write_file(directory / "asset.gltf", text.data(), text.size());
    written("asset.gltf", text.size());
    if (options.write_texture_files)
      for (const std::string& name : write_texture_files(content, directory))
        written(name, std::filesystem::file_size(directory / name));
    // the glTF-only images (WebP) beside asset.gltf
    if (!content.gltf_color.bytes.empty()) {
      const std::string name = color_texture_name(content.gltf_color.mime_type);
      write_file(directory / name, content.gltf_color.bytes.data(), content.gltf_color.bytes.size());
      written(name, content.gltf_color.bytes.size());
    }
    for (std::size_t k = 0; k < content.gltf_normal_maps.size(); ++k) {
      const EncodedImage& image = content.gltf_normal_maps[k];
      if (image.bytes.empty()) continue;
      const std::string name = normal_texture_name(lod_index(content, static_cast<int>(k)), image.mime_type);
      write_file(directory / name, image.bytes.data(), image.bytes.size());
      written(name, image.bytes.size());
    }
  }
  return result;
}

} // namespace quadparam
