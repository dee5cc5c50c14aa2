// glTF 2.0 reader (.gltf with external or data-URI buffers, .glb), our own on nlohmann::json so that
// every index, accessor, buffer view, stride and component type is checked before it is used.
// Not from the paper: it feeds the input mesh of §3 and the colour sources baked in §6.
// Rules: all triangle primitives (modes 4, 5, 6) of every mesh instanced by the scene's node tree
// are merged under their world transforms (winding reversed under mirroring transforms); points and
// lines are skipped with a note; TEXCOORD_0 becomes per-corner UVs (already v down), COLOR_0 (linear)
// becomes sRGB vertex colour, NORMAL the vertex normal (under the inverse transpose of the world
// transform, like the positions under the transform; float, or normalized byte/short with
// KHR_mesh_quantization; kept only if every primitive has it), a material's baseColorTexture its
// texture and baseColorFactor its constant colour. URIs must stay inside the input's folder (no
// absolute paths, no "..", no schemes); data URIs must be base64. An accessor must fit inside its
// buffer view and the view inside its buffer; strides are 4..252 and multiples of 4; sparse
// accessors and Draco compression are rejected as unsupported; EXT_meshopt_compression buffer views
// are decoded with libmeshoptimizer (modes ATTRIBUTES, TRIANGLES, INDICES; filters OCTAHEDRAL,
// QUATERNION, EXPONENTIAL), each to at most 256 times its compressed size plus 64 KiB (the codecs
// compress a zero buffer about 64-fold, so no valid file is refused and no small file allocates
// without bound). The node graph must be a forest (no cycles, one parent).
#include "raw_mesh.h"

#include "quadparam/mesh/image_io.h"

#include <nlohmann/json.hpp>
#ifdef QUADPARAM_HAS_MESHOPT
#include <meshoptimizer.h>
#endif

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <limits>
#include <optional>
#include <set>

namespace quadparam::detail {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr long long max_merged_vertices = 100'000'000;
constexpr int max_node_depth = 512;

std::uint32_t le32(const char* p) {
  std::uint32_t v = 0;
  for (int k = 3; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(p[k]);
  return v;
}

float srgb_from_linear(float x) {
  if (!(x > 0.0f)) return 0.0f;
  if (x >= 1.0f) return 1.0f;
  return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

//! Strict base64 (RFC 4648 alphabet, '=' padding only at the end); false on any other character.
bool decode_base64(std::string_view in, std::string& out) {
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::size_t n = in.size();
  while (n > 0 && in[n - 1] == '=') --n;
  if (in.size() - n > 2) return false;
  if (n % 4 == 1) return false;
  out.clear();
  out.reserve(n / 4 * 3 + 3);
  std::uint32_t acc = 0;
  int bits = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const int v = value(in[i]);
    if (v < 0) return false;
    acc = (acc << 6) | static_cast<std::uint32_t>(v);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<char>((acc >> bits) & 0xFF));
    }
  }
  return true;
}

//! The matrix that maps normals under the linear map m: the inverse transpose, computed as the
//! cofactor matrix (det(m) m^-T) times the sign of det(m), which needs no division and stays
//! finite for singular m. Only directions matter: the result is not normalized.
Eigen::Matrix3d normal_matrix(const Eigen::Matrix3d& m) {
  Eigen::Matrix3d c;
  c.col(0) = m.col(1).cross(m.col(2));
  c.col(1) = m.col(2).cross(m.col(0));
  c.col(2) = m.col(0).cross(m.col(1));
  return m.determinant() < 0 ? Eigen::Matrix3d(-c) : c;
}

//! Percent-decoding of a URI reference; false on a malformed escape or an embedded NUL.
bool decode_uri(std::string_view in, std::string& out) {
  out.clear();
  for (std::size_t i = 0; i < in.size(); ++i) {
    if (in[i] != '%') {
      out.push_back(in[i]);
      continue;
    }
    if (i + 2 >= in.size()) return false;
    auto hex = [](char c) -> int {
      if (c >= '0' && c <= '9') return c - '0';
      if (c >= 'a' && c <= 'f') return c - 'a' + 10;
      if (c >= 'A' && c <= 'F') return c - 'A' + 10;
      return -1;
    };
    const int h = hex(in[i + 1]), l = hex(in[i + 2]);
    if (h < 0 || l < 0) return false;
    const char c = static_cast<char>(h * 16 + l);
    if (c == '\0') return false;
    out.push_back(c);
    i += 2;
  }
  return true;
}

using Mat4 = Eigen::Matrix4d;

struct AccessorView {
  const std::uint8_t* data = nullptr; //!< first element (null: all zeros, no bufferView)
  std::size_t stride = 0;
  int component_type = 0;
  int components = 0;
  long long count = 0;
  bool normalized = false;

  //! Component k of element i as a double (normalized integers mapped to [0,1] / [-1,1]).
  double get(long long i, int k) const {
    if (!data) return 0.0;
    const std::uint8_t* p = data + static_cast<std::size_t>(i) * stride;
    switch (component_type) {
    case 5120: { std::int8_t v; std::memcpy(&v, p + k, 1); return normalized ? std::max(v / 127.0, -1.0) : v; }
    case 5121: return normalized ? p[k] / 255.0 : p[k];
    case 5122: { std::int16_t v; std::memcpy(&v, p + 2 * k, 2); return normalized ? std::max(v / 32767.0, -1.0) : v; }
    case 5123: { std::uint16_t v; std::memcpy(&v, p + 2 * k, 2); return normalized ? v / 65535.0 : v; }
    case 5125: { std::uint32_t v; std::memcpy(&v, p + 4 * k, 4); return v; }
    case 5126: { float v; std::memcpy(&v, p + 4 * k, 4); return v; }
    }
    return 0.0;
  }
  //! Unsigned integer element i (index accessors).
  std::uint32_t index(long long i) const {
    if (!data) return 0;
    const std::uint8_t* p = data + static_cast<std::size_t>(i) * stride;
    switch (component_type) {
    case 5121: return p[0];
    case 5123: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
    case 5125: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
    }
    return 0;
  }
};

int component_size(int t) {
  switch (t) {
  case 5120:
  case 5121: return 1;
  case 5122:
  case 5123: return 2;
  case 5125:
  case 5126: return 4;
  }
  return 0;
}

class GltfReader {
public:
  GltfReader(const FileData& file, const LoadOptions& options, bool binary)
      : file_(file), options_(options), binary_(binary), folder_(fs::path(file.path).parent_path()) {}

  RawMesh read() {
    parse_container();
    check_asset();
    collect_instances();
    if (instances_.empty()) fail("the scene has no meshes");
    for (const auto& [mesh, matrix] : instances_) add_mesh(mesh, matrix);
    if (skipped_primitives_ > 0)
      raw_.repairs.push_back("skipped " + std::to_string(skipped_primitives_) + " point/line primitives");
    if (raw_.positions.empty()) fail("no triangle primitives");
    finish_attributes();
    load_materials();
    return std::move(raw_);
  }

private:
  [[noreturn]] void fail(const std::string& problem) const { throw InputError(file_.path, problem); }

  // ---- JSON access with checks ----
  const json& array_of(const char* key) const {
    static const json empty = json::array();
    auto it = root_.find(key);
    if (it == root_.end()) return empty;
    if (!it->is_array()) fail(std::string("'") + key + "' is not an array");
    return *it;
  }
  const json& element(const char* key, long long index, const char* what) const {
    const json& arr = array_of(key);
    if (index < 0 || index >= static_cast<long long>(arr.size()))
      fail(std::string(what) + " index " + std::to_string(index) + " is out of range (" + std::to_string(arr.size()) + " " + key + ")");
    const json& e = arr[static_cast<std::size_t>(index)];
    if (!e.is_object()) fail(std::string(what) + " " + std::to_string(index) + " is not an object");
    return e;
  }
  //! Integer member (must be an integral number) or dflt when absent.
  long long integer(const json& obj, const char* key, long long dflt, long long lo, long long hi, const std::string& what) const {
    auto it = obj.find(key);
    if (it == obj.end()) {
      if (dflt == missing) fail(what + " has no '" + key + "'");
      return dflt;
    }
    long long v;
    if (it->is_number_integer()) {
      if (it->is_number_unsigned() && it->get<std::uint64_t>() > static_cast<std::uint64_t>(hi)) goto out_of_range;
      v = it->get<long long>();
    } else if (it->is_number_float()) {
      const double d = it->get<double>();
      if (!std::isfinite(d) || d != std::floor(d) || d < static_cast<double>(lo) || d > static_cast<double>(hi)) goto out_of_range;
      v = static_cast<long long>(d);
    } else {
      fail(what + ": '" + key + "' is not a number");
    }
    if (v < lo || v > hi) goto out_of_range;
    return v;
  out_of_range:
    fail(what + ": '" + key + "' is out of range");
  }
  static constexpr long long missing = std::numeric_limits<long long>::min();

  std::vector<double> numbers(const json& obj, const char* key, std::size_t n, const std::string& what) const {
    const json& a = obj.at(key);
    if (!a.is_array() || a.size() != n) fail(what + ": '" + key + "' must be an array of " + std::to_string(n) + " numbers");
    std::vector<double> out(n);
    for (std::size_t i = 0; i < n; ++i) {
      if (!a[i].is_number()) fail(what + ": '" + key + "' must hold numbers");
      out[i] = a[i].get<double>();
      if (!std::isfinite(out[i])) fail(what + ": '" + key + "' holds a non-finite number");
    }
    return out;
  }

  // ---- container, asset ----
  void parse_container() {
    const std::string& b = file_.bytes;
    std::string_view json_text;
    if (binary_ || (b.size() >= 4 && b.compare(0, 4, "glTF") == 0)) {
      if (b.size() < 20) fail("file is truncated (GLB header)");
      if (b.compare(0, 4, "glTF") != 0) fail("not a GLB file (bad magic)");
      const std::uint32_t version = le32(b.data() + 4), length = le32(b.data() + 8);
      if (version != 2) fail("unsupported GLB version " + std::to_string(version));
      if (length > b.size()) fail("file is truncated (GLB header claims " + std::to_string(length) + " bytes, file has " + std::to_string(b.size()) + ")");
      if (length < 20) fail("GLB length too small");
      std::size_t at = 12;
      bool first = true;
      while (at + 8 <= length) {
        const std::uint32_t clen = le32(b.data() + at), ctype = le32(b.data() + at + 4);
        if (clen > length - at - 8) fail("file is truncated (GLB chunk runs past the end)");
        const std::string_view chunk(b.data() + at + 8, clen);
        if (first) {
          if (ctype != 0x4E4F534Au) fail("GLB does not start with a JSON chunk");
          json_text = chunk;
          first = false;
        } else if (ctype == 0x004E4942u && !has_bin_) {
          bin_ = chunk;
          has_bin_ = true;
        }
        at += 8 + static_cast<std::size_t>(clen);
      }
      if (first) fail("GLB has no JSON chunk");
    } else {
      json_text = b;
    }
    check_nesting(json_text);
    root_ = json::parse(json_text.begin(), json_text.end(), nullptr, /*allow_exceptions=*/false);
    if (root_.is_discarded()) fail("invalid JSON");
    if (!root_.is_object()) fail("glTF root is not a JSON object");
  }

  //! Rejects JSON nested deeper than any glTF needs before the parser builds it.
  void check_nesting(std::string_view text) const {
    int depth = 0;
    bool in_string = false, escaped = false;
    for (char c : text) {
      if (in_string) {
        if (escaped) escaped = false;
        else if (c == '\\') escaped = true;
        else if (c == '"') in_string = false;
        continue;
      }
      if (c == '"') in_string = true;
      else if (c == '[' || c == '{') {
        if (++depth > 64) fail("JSON is nested too deeply");
      } else if (c == ']' || c == '}') {
        --depth;
      }
    }
  }

  void check_asset() {
    auto it = root_.find("asset");
    if (it == root_.end() || !it->is_object()) fail("missing 'asset' object (not a glTF 2.0 file)");
    auto v = it->find("version");
    if (v == it->end() || !v->is_string() || v->get<std::string>().rfind("2.", 0) != 0) fail("not a glTF 2.0 file (asset.version)");
    if (auto req = root_.find("extensionsRequired"); req != root_.end()) {
      if (!req->is_array()) fail("'extensionsRequired' is not an array");
      for (const json& e : *req) {
        if (!e.is_string()) fail("'extensionsRequired' holds a non-string");
        const std::string name = e.get<std::string>();
        if (name == "KHR_mesh_quantization") quantized_ = true;
        else if (name == "KHR_draco_mesh_compression" || name == "KHR_texture_basisu" || name == "EXT_mesh_gpu_instancing"
#ifndef QUADPARAM_HAS_MESHOPT
                 || name == "EXT_meshopt_compression"
#endif
        )
          fail("requires the unsupported extension " + excerpt(name));
      }
    }
    if (auto used = root_.find("extensionsUsed"); used != root_.end() && used->is_array())
      for (const json& e : *used)
        if (e.is_string() && e.get<std::string>() == "KHR_mesh_quantization") quantized_ = true;
  }

  // ---- scene graph ----
  Mat4 local_matrix(const json& node, long long index) const {
    const std::string what = "node " + std::to_string(index);
    Mat4 m = Mat4::Identity();
    if (node.contains("matrix")) {
      const std::vector<double> v = numbers(node, "matrix", 16, what);
      for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r) m(r, c) = v[static_cast<std::size_t>(4 * c + r)];
      return m;
    }
    if (node.contains("scale")) {
      const std::vector<double> s = numbers(node, "scale", 3, what);
      m = Eigen::Vector4d(s[0], s[1], s[2], 1.0).asDiagonal();
    }
    if (node.contains("rotation")) {
      const std::vector<double> q = numbers(node, "rotation", 4, what);
      Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
      if (quat.norm() < 1e-12) fail(what + ": zero rotation quaternion");
      quat.normalize();
      Mat4 r = Mat4::Identity();
      r.topLeftCorner<3, 3>() = quat.toRotationMatrix();
      m = r * m;
    }
    if (node.contains("translation")) {
      const std::vector<double> t = numbers(node, "translation", 3, what);
      Mat4 tr = Mat4::Identity();
      tr.topRightCorner<3, 1>() = Eigen::Vector3d(t[0], t[1], t[2]);
      m = tr * m;
    }
    return m;
  }

  void collect_instances() {
    const json& nodes = array_of("nodes");
    const json& scenes = array_of("scenes");
    std::vector<long long> roots;
    if (!scenes.empty()) {
      const long long s = integer(root_, "scene", 0, 0, static_cast<long long>(scenes.size()) - 1, "glTF");
      const json& scene = element("scenes", s, "scene");
      if (auto it = scene.find("nodes"); it != scene.end()) {
        if (!it->is_array()) fail("scene " + std::to_string(s) + ": 'nodes' is not an array");
        for (const json& n : *it) {
          if (!n.is_number_integer()) fail("scene " + std::to_string(s) + ": node reference is not an integer");
          roots.push_back(n.get<long long>());
        }
      }
    } else if (!nodes.empty()) {
      std::vector<char> is_child(nodes.size(), 0);
      for (std::size_t i = 0; i < nodes.size(); ++i)
        if (nodes[i].is_object())
          if (auto it = nodes[i].find("children"); it != nodes[i].end() && it->is_array())
            for (const json& c : *it)
              if (c.is_number_integer() && c.get<long long>() >= 0 && c.get<long long>() < static_cast<long long>(nodes.size()))
                is_child[static_cast<std::size_t>(c.get<long long>())] = 1;
      for (std::size_t i = 0; i < nodes.size(); ++i)
        if (!is_child[i]) roots.push_back(static_cast<long long>(i));
    } else {
      const json& meshes = array_of("meshes");
      for (std::size_t m = 0; m < meshes.size(); ++m) instances_.emplace_back(static_cast<long long>(m), Mat4::Identity());
      return;
    }
    std::vector<char> visited(nodes.size(), 0);
    // Depth-first, iterative, in document order.
    struct Item {
      long long node;
      Mat4 parent;
      int depth;
    };
    std::vector<Item> stack;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, Mat4::Identity(), 0});
    while (!stack.empty()) {
      const Item item = stack.back();
      stack.pop_back();
      const json& node = element("nodes", item.node, "node");
      if (visited[static_cast<std::size_t>(item.node)])
        fail("node " + std::to_string(item.node) + " is reached twice (the node graph must be a forest)");
      visited[static_cast<std::size_t>(item.node)] = 1;
      if (item.depth > max_node_depth) fail("node hierarchy is deeper than " + std::to_string(max_node_depth));
      const Mat4 world = item.parent * local_matrix(node, item.node);
      if (node.contains("mesh")) {
        const long long m = integer(node, "mesh", 0, 0, static_cast<long long>(array_of("meshes").size()) - 1,
                                    "node " + std::to_string(item.node));
        instances_.emplace_back(m, world);
      }
      if (auto ch = node.find("children"); ch != node.end()) {
        if (!ch->is_array()) fail("node " + std::to_string(item.node) + ": 'children' is not an array");
        for (auto c = ch->rbegin(); c != ch->rend(); ++c) {
          if (!c->is_number_integer()) fail("node " + std::to_string(item.node) + ": child is not an integer");
          stack.push_back({c->get<long long>(), world, item.depth + 1});
        }
      }
    }
  }

  // ---- buffers ----
  //! Bytes of a URI (data: base64 or a file in the input's folder); nullopt for a missing file when
  //! missing_ok (images), else rejects.
  std::optional<std::string> uri_bytes(const std::string& uri, const std::string& what, bool missing_ok) {
    if (uri.rfind("data:", 0) == 0) {
      const std::size_t comma = uri.find(',');
      if (comma == std::string::npos) fail(what + ": malformed data URI");
      const std::string_view header(uri.data() + 5, comma - 5);
      if (header.size() < 7 || header.substr(header.size() - 7) != ";base64") fail(what + ": data URI is not base64");
      std::string out;
      if (!decode_base64(std::string_view(uri).substr(comma + 1), out)) fail(what + ": data URI holds invalid base64");
      return out;
    }
    std::string path;
    if (!decode_uri(uri, path)) fail(what + ": malformed URI '" + excerpt(uri) + "'");
    if (!is_contained_relative_path(path))
      fail(what + ": URI '" + excerpt(uri) + "' leaves the input's folder (absolute paths, '..' and schemes are refused)");
    const fs::path p = folder_ / path;
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) {
      if (missing_ok) return std::nullopt;
      fail(what + ": missing file '" + excerpt(path) + "'");
    }
    return read_file(p.string(), options_.max_file_bytes).bytes;
  }

  //! Data of buffer b, loaded once and checked against its byteLength.
  std::string_view buffer(long long b) {
    const json& buf = element("buffers", b, "buffer");
    const std::string what = "buffer " + std::to_string(b);
    const long long length = integer(buf, "byteLength", missing, 1, std::numeric_limits<std::int64_t>::max(), what);
    if (buffers_.size() < array_of("buffers").size()) buffers_.resize(array_of("buffers").size());
    auto& slot = buffers_[static_cast<std::size_t>(b)];
    if (!slot) {
      auto uri = buf.find("uri");
      if (uri == buf.end()) {
        if (!(has_bin_ && b == 0)) fail(what + " has no data (no uri and no GLB binary chunk)");
        slot = std::string(bin_);
      } else {
        if (!uri->is_string()) fail(what + ": 'uri' is not a string");
        slot = uri_bytes(uri->get<std::string>(), what, false);
      }
      if (static_cast<long long>(slot->size()) < length)
        fail(what + " holds " + std::to_string(slot->size()) + " bytes, less than its byteLength " + std::to_string(length));
    }
    return std::string_view(*slot).substr(0, static_cast<std::size_t>(length));
  }

  struct ViewData {
    std::string_view bytes;
    long long stride = 0; //!< 0: tightly packed
  };

  ViewData buffer_view(long long v) {
    const json& bv = element("bufferViews", v, "bufferView");
    const std::string what = "bufferView " + std::to_string(v);
    const long long b = integer(bv, "buffer", missing, 0, std::numeric_limits<int>::max(), what);
    const long long offset = integer(bv, "byteOffset", 0, 0, std::numeric_limits<std::int64_t>::max() / 4, what);
    const long long length = integer(bv, "byteLength", missing, 1, std::numeric_limits<std::int64_t>::max() / 4, what);
    const long long stride = integer(bv, "byteStride", 0, 0, 1 << 20, what);
    if (stride != 0 && (stride < 4 || stride > 252 || stride % 4 != 0))
      fail(what + ": byteStride " + std::to_string(stride) + " is invalid (4..252, a multiple of 4)");
#ifdef QUADPARAM_HAS_MESHOPT
    if (auto ext = bv.find("extensions"); ext != bv.end() && ext->is_object())
      if (auto mo = ext->find("EXT_meshopt_compression"); mo != ext->end())
        return {meshopt_view(v, *mo, length, what), stride};
#endif
    return {buffer_range(b, offset, length, what), stride};
  }

  //! Bytes [offset, offset + length) of buffer b, which must hold them.
  std::string_view buffer_range(long long b, long long offset, long long length, const std::string& what) {
    const std::string_view data = buffer(b);
    if (offset + length > static_cast<long long>(data.size()))
      fail(what + " (offset " + std::to_string(offset) + ", length " + std::to_string(length) + ") overruns buffer " +
           std::to_string(b) + " (" + std::to_string(data.size()) + " bytes)");
    return data.substr(static_cast<std::size_t>(offset), static_cast<std::size_t>(length));
  }

#ifdef QUADPARAM_HAS_MESHOPT
  //! The decoded bytes of an EXT_meshopt_compression buffer view (decoded once; its own buffer,
  //! often a fallback without data, is not read).
  std::string_view meshopt_view(long long v, const json& ext, long long length, const std::string& view_what) {
    if (auto it = decoded_.find(v); it != decoded_.end()) return it->second;
    const std::string what = view_what + " (EXT_meshopt_compression)";
    if (!ext.is_object()) fail(what + " is not an object");
    const long long b = integer(ext, "buffer", missing, 0, std::numeric_limits<int>::max(), what);
    const long long offset = integer(ext, "byteOffset", 0, 0, std::numeric_limits<std::int64_t>::max() / 4, what);
    const long long size = integer(ext, "byteLength", missing, 1, std::numeric_limits<std::int64_t>::max() / 4, what);
    const long long stride = integer(ext, "byteStride", missing, 1, 256, what);
    const long long count = integer(ext, "count", missing, 1, max_elements, what);
    auto mode_it = ext.find("mode");
    if (mode_it == ext.end() || !mode_it->is_string()) fail(what + " has no 'mode'");
    const std::string mode = mode_it->get<std::string>();
    std::string filter = "NONE";
    if (auto f = ext.find("filter"); f != ext.end()) {
      if (!f->is_string()) fail(what + ": 'filter' is not a string");
      filter = f->get<std::string>();
    }
    if (mode == "ATTRIBUTES") {
      if (stride % 4 != 0) fail(what + ": byteStride " + std::to_string(stride) + " is not a multiple of 4");
    } else if (mode == "TRIANGLES" || mode == "INDICES") {
      if (stride != 2 && stride != 4) fail(what + ": index byteStride must be 2 or 4");
      if (mode == "TRIANGLES" && count % 3 != 0) fail(what + ": TRIANGLES count is not a multiple of 3");
      if (filter != "NONE") fail(what + ": index data cannot have a filter");
    } else {
      fail(what + ": unknown mode '" + excerpt(mode) + "'");
    }
    if (count * stride != length)
      fail(what + ": count x byteStride (" + std::to_string(count * stride) + ") differs from the bufferView's byteLength (" +
           std::to_string(length) + ")");
    const std::string_view compressed = buffer_range(b, offset, size, what);
    if (length > 256 * size + 65536)
      fail(what + ": " + std::to_string(length) + " bytes from " + std::to_string(size) + " compressed ones is more than the codecs give");
    std::string out(static_cast<std::size_t>(length), '\0');
    const auto* src = reinterpret_cast<const unsigned char*>(compressed.data());
    int rc = -1;
    if (mode == "ATTRIBUTES") rc = meshopt_decodeVertexBuffer(out.data(), count, stride, src, size);
    else if (mode == "TRIANGLES") rc = meshopt_decodeIndexBuffer(out.data(), count, stride, src, size);
    else rc = meshopt_decodeIndexSequence(out.data(), count, stride, src, size);
    if (rc != 0) fail(what + ": the compressed data do not decode (meshopt error " + std::to_string(rc) + ")");
    if (filter == "OCTAHEDRAL") {
      if (stride != 4 && stride != 8) fail(what + ": OCTAHEDRAL needs byteStride 4 or 8");
      meshopt_decodeFilterOct(out.data(), count, stride);
    } else if (filter == "QUATERNION") {
      if (stride != 8) fail(what + ": QUATERNION needs byteStride 8");
      meshopt_decodeFilterQuat(out.data(), count, stride);
    } else if (filter == "EXPONENTIAL") {
      meshopt_decodeFilterExp(out.data(), count, stride);
    } else if (filter != "NONE") {
      fail(what + ": unknown filter '" + excerpt(filter) + "'");
    }
    return decoded_.emplace(v, std::move(out)).first->second;
  }
#endif

  //! A checked view of accessor a. allowed: accepted component types; components: required count.
  AccessorView accessor(long long a, std::initializer_list<int> allowed_types, std::initializer_list<int> allowed_components,
                        const std::string& use) {
    const json& acc = element("accessors", a, "accessor");
    const std::string what = "accessor " + std::to_string(a) + " (" + use + ")";
    AccessorView view;
    view.component_type = static_cast<int>(integer(acc, "componentType", missing, 0, 1 << 20, what));
    if (component_size(view.component_type) == 0) fail(what + ": unknown componentType " + std::to_string(view.component_type));
    if (std::find(allowed_types.begin(), allowed_types.end(), view.component_type) == allowed_types.end())
      fail(what + ": componentType " + std::to_string(view.component_type) + " is not allowed here");
    auto type = acc.find("type");
    if (type == acc.end() || !type->is_string()) fail(what + " has no 'type'");
    static const std::map<std::string, int> types{{"SCALAR", 1}, {"VEC2", 2}, {"VEC3", 3}, {"VEC4", 4}, {"MAT2", 4}, {"MAT3", 9}, {"MAT4", 16}};
    auto t = types.find(type->get<std::string>());
    if (t == types.end()) fail(what + ": unknown type '" + excerpt(type->get<std::string>()) + "'");
    view.components = t->second;
    if (std::find(allowed_components.begin(), allowed_components.end(), view.components) == allowed_components.end())
      fail(what + ": type " + t->first + " is not allowed here");
    view.count = integer(acc, "count", missing, 1, max_elements, what);
    if (auto n = acc.find("normalized"); n != acc.end()) {
      if (!n->is_boolean()) fail(what + ": 'normalized' is not a boolean");
      view.normalized = n->get<bool>();
    }
    if (acc.contains("sparse")) fail(what + ": sparse accessors are not supported");
    const int csize = component_size(view.component_type);
    const long long elem = static_cast<long long>(csize) * view.components;
    if (!acc.contains("bufferView")) return view; // all zeros
    const long long offset = integer(acc, "byteOffset", 0, 0, std::numeric_limits<std::int64_t>::max() / 4, what);
    if (offset % csize != 0) fail(what + ": byteOffset is not a multiple of the component size");
    const long long v = integer(acc, "bufferView", missing, 0, std::numeric_limits<int>::max(), what);
    const ViewData data = buffer_view(v);
    const long long stride = data.stride ? data.stride : elem;
    if (stride < elem) fail(what + ": byteStride " + std::to_string(stride) + " is smaller than an element (" + std::to_string(elem) + " bytes)");
    const long long needed = offset + stride * (view.count - 1) + elem;
    if (needed > static_cast<long long>(data.bytes.size()))
      fail(what + " needs " + std::to_string(needed) + " bytes, bufferView " + std::to_string(v) + " has " +
           std::to_string(data.bytes.size()));
    view.data = reinterpret_cast<const std::uint8_t*>(data.bytes.data()) + offset;
    view.stride = static_cast<std::size_t>(stride);
    return view;
  }

  // ---- geometry ----
  void add_mesh(long long mesh_index, const Mat4& world) {
    const json& mesh = element("meshes", mesh_index, "mesh");
    auto prims = mesh.find("primitives");
    if (prims == mesh.end() || !prims->is_array()) fail("mesh " + std::to_string(mesh_index) + " has no 'primitives' array");
    const bool mirrored = world.topLeftCorner<3, 3>().determinant() < 0;
    for (std::size_t p = 0; p < prims->size(); ++p) {
      const json& prim = (*prims)[p];
      const std::string what = "mesh " + std::to_string(mesh_index) + " primitive " + std::to_string(p);
      if (!prim.is_object()) fail(what + " is not an object");
      const long long mode = integer(prim, "mode", 4, 0, 6, what);
      if (mode < 4) {
        ++skipped_primitives_;
        continue;
      }
      auto attrs = prim.find("attributes");
      if (attrs == prim.end() || !attrs->is_object()) fail(what + " has no 'attributes'");
      auto attr_index = [&](const char* name) -> long long {
        auto it = attrs->find(name);
        if (it == attrs->end()) return -1;
        if (!it->is_number_integer() || it->get<long long>() < 0) fail(what + ": attribute " + name + " is not an accessor index");
        return it->get<long long>();
      };
      const long long ipos = attr_index("POSITION");
      if (ipos < 0) fail(what + " has no POSITION attribute");
      const AccessorView pos = quantized_ ? accessor(ipos, {5120, 5121, 5122, 5123, 5126}, {3}, "POSITION")
                                          : accessor(ipos, {5126}, {3}, "POSITION");
      const long long base = static_cast<long long>(raw_.positions.size());
      if (base + pos.count > max_merged_vertices) fail("too many vertices after merging all mesh instances");
      raw_.positions.reserve(static_cast<std::size_t>(base + pos.count));
      for (long long i = 0; i < pos.count; ++i) {
        const Eigen::Vector4d q(pos.get(i, 0), pos.get(i, 1), pos.get(i, 2), 1.0);
        const Eigen::Vector4d w = world * q;
        raw_.positions.emplace_back(w.x(), w.y(), w.z());
      }
      // Optional attributes, one per vertex of this primitive.
      const long long iuv = attr_index("TEXCOORD_0");
      if (iuv >= 0) {
        const AccessorView uv = accessor(iuv, {5126, 5121, 5123, 5120, 5122}, {2}, "TEXCOORD_0");
        if (uv.count != pos.count) fail(what + ": TEXCOORD_0 count differs from POSITION count");
        if (uv.component_type != 5126 && !uv.normalized && !quantized_) fail(what + ": TEXCOORD_0 integers must be normalized");
        prim_uvs_.resize(static_cast<std::size_t>(base), Vec2f(0, 0));
        for (long long i = 0; i < uv.count; ++i) prim_uvs_.emplace_back(static_cast<float>(uv.get(i, 0)), static_cast<float>(uv.get(i, 1)));
        any_uv_ = true;
      }
      has_uv_.resize(static_cast<std::size_t>(base + pos.count), iuv >= 0 ? 1 : 0);
      const long long icol = attr_index("COLOR_0");
      if (icol >= 0) {
        const AccessorView col = accessor(icol, {5126, 5121, 5123}, {3, 4}, "COLOR_0");
        if (col.count != pos.count) fail(what + ": COLOR_0 count differs from POSITION count");
        if (col.component_type != 5126 && !col.normalized) fail(what + ": COLOR_0 integers must be normalized");
        prim_colors_.resize(static_cast<std::size_t>(base), Vec3f(1, 1, 1));
        for (long long i = 0; i < col.count; ++i) {
          Vec3f c;
          for (int k = 0; k < 3; ++k) {
            const double v = col.get(i, k);
            c[k] = srgb_from_linear(std::isfinite(v) ? static_cast<float>(v) : 0.0f);
          }
          prim_colors_.push_back(c);
        }
        any_color_ = true;
      }
      has_color_.resize(static_cast<std::size_t>(base + pos.count), icol >= 0 ? 1 : 0);
      const long long inrm = attr_index("NORMAL");
      if (inrm >= 0) {
        const AccessorView nrm = quantized_ ? accessor(inrm, {5126, 5120, 5122}, {3}, "NORMAL") : accessor(inrm, {5126}, {3}, "NORMAL");
        if (nrm.count != pos.count) fail(what + ": NORMAL count differs from POSITION count");
        if (nrm.component_type != 5126 && !nrm.normalized) fail(what + ": NORMAL integers must be normalized");
        const Eigen::Matrix3d nm = normal_matrix(world.topLeftCorner<3, 3>());
        prim_normals_.resize(static_cast<std::size_t>(base), Vec3f::Zero());
        for (long long i = 0; i < nrm.count; ++i)
          prim_normals_.push_back((nm * Eigen::Vector3d(nrm.get(i, 0), nrm.get(i, 1), nrm.get(i, 2))).cast<float>());
        any_normal_ = true;
      }
      has_normal_.resize(static_cast<std::size_t>(base + pos.count), inrm >= 0 ? 1 : 0);
      if (any_uv_) prim_uvs_.resize(static_cast<std::size_t>(base + pos.count), Vec2f(0, 0));
      if (any_color_) prim_colors_.resize(static_cast<std::size_t>(base + pos.count), Vec3f(1, 1, 1));
      if (any_normal_) prim_normals_.resize(static_cast<std::size_t>(base + pos.count), Vec3f::Zero());

      // Material.
      long long material = -1;
      if (prim.contains("material"))
        material = integer(prim, "material", -1, 0, static_cast<long long>(array_of("materials").size()) - 1, what);
      if (material >= 0) used_materials_.insert(material);

      // Triangles.
      std::vector<std::uint32_t> idx;
      long long n_idx;
      AccessorView indices;
      const bool indexed = prim.contains("indices");
      if (indexed) {
        const long long ii = integer(prim, "indices", missing, 0, std::numeric_limits<int>::max(), what);
        indices = accessor(ii, {5121, 5123, 5125}, {1}, "indices");
        n_idx = indices.count;
      } else {
        n_idx = pos.count;
      }
      auto vertex_at = [&](long long k) -> long long {
        const long long v = indexed ? static_cast<long long>(indices.index(k)) : k;
        if (v >= pos.count)
          fail(what + ": index " + std::to_string(v) + " is out of range (" + std::to_string(pos.count) + " vertices)");
        return base + v;
      };
      auto add_triangle = [&](long long a, long long b, long long c) {
        ++raw_.stored_faces;
        if (mirrored) std::swap(b, c);
        raw_.corner_vertex.push_back(static_cast<int>(a));
        raw_.corner_vertex.push_back(static_cast<int>(b));
        raw_.corner_vertex.push_back(static_cast<int>(c));
        raw_.face_offsets.push_back(static_cast<int>(raw_.corner_vertex.size()));
        face_material_.push_back(static_cast<int>(material));
      };
      if (raw_.corner_vertex.size() + 3 * static_cast<std::size_t>(n_idx) > static_cast<std::size_t>(max_elements))
        fail("too many triangles after merging all mesh instances");
      if (mode == 4) {
        for (long long k = 0; k + 2 < n_idx; k += 3) add_triangle(vertex_at(k), vertex_at(k + 1), vertex_at(k + 2));
      } else if (mode == 5) {
        for (long long k = 0; k + 2 < n_idx; ++k) {
          if (k % 2 == 0) add_triangle(vertex_at(k), vertex_at(k + 1), vertex_at(k + 2));
          else add_triangle(vertex_at(k + 1), vertex_at(k), vertex_at(k + 2));
        }
      } else {
        for (long long k = 1; k + 1 < n_idx; ++k) add_triangle(vertex_at(0), vertex_at(k), vertex_at(k + 1));
      }
    }
  }

  // Per corner: its vertex where that vertex carries the attribute (has[v]), else -1.
  std::vector<int> corner_index(const std::vector<char>& has) const {
    std::vector<int> out(raw_.corner_vertex.size());
    for (std::size_t c = 0; c < out.size(); ++c) {
      const int v = raw_.corner_vertex[c];
      out[c] = has[static_cast<std::size_t>(v)] ? v : -1;
    }
    return out;
  }

  void finish_attributes() {
    const std::size_t nv = raw_.positions.size();
    if (any_color_) {
      prim_colors_.resize(nv, Vec3f(1, 1, 1));
      raw_.colors = std::move(prim_colors_);
    }
    if (any_uv_) {
      prim_uvs_.resize(nv, Vec2f(0, 0));
      has_uv_.resize(nv, 0);
      raw_.uvs = std::move(prim_uvs_);
      raw_.corner_uv = corner_index(has_uv_);
    }
    if (any_normal_) {
      // Corners of primitives without NORMAL have none: triangulate() then drops every normal.
      prim_normals_.resize(nv, Vec3f::Zero());
      has_normal_.resize(nv, 0);
      raw_.normals = std::move(prim_normals_);
      raw_.corner_normal = corner_index(has_normal_);
    }
    bool any_material = false;
    for (int m : face_material_) any_material |= m >= 0;
    if (any_material) raw_.face_material = std::move(face_material_);
  }

  // ---- materials and images ----
  void load_materials() {
    if (raw_.face_material.empty()) return;
    const json& materials = array_of("materials");
    raw_.textures.resize(materials.size());
    raw_.fallback_colors.assign(materials.size(), Vec3f(1, 1, 1));
    std::map<long long, int> image_material; // image index -> material that holds the decoded image
    for (long long m : used_materials_) {
      const json& mat = element("materials", m, "material");
      const std::string what = "material " + std::to_string(m);
      auto pbr = mat.find("pbrMetallicRoughness");
      if (pbr == mat.end()) continue;
      if (!pbr->is_object()) fail(what + ": pbrMetallicRoughness is not an object");
      if (pbr->contains("baseColorFactor")) {
        const std::vector<double> f = numbers(*pbr, "baseColorFactor", 4, what);
        raw_.fallback_colors[static_cast<std::size_t>(m)] =
            Vec3f(srgb_from_linear(static_cast<float>(f[0])), srgb_from_linear(static_cast<float>(f[1])), srgb_from_linear(static_cast<float>(f[2])));
      }
      auto tex = pbr->find("baseColorTexture");
      if (tex == pbr->end()) continue;
      if (!tex->is_object()) fail(what + ": baseColorTexture is not an object");
      const long long ti = integer(*tex, "index", missing, 0, static_cast<long long>(array_of("textures").size()) - 1, what + " baseColorTexture");
      if (integer(*tex, "texCoord", 0, 0, 1 << 20, what) != 0) {
        raw_.repairs.push_back(what + ": baseColorTexture uses a texCoord other than 0: texture ignored");
        continue;
      }
      const json& texture = element("textures", ti, "texture");
      if (!texture.contains("source")) {
        raw_.repairs.push_back("texture " + std::to_string(ti) + " has no PNG/JPEG source: ignored");
        continue;
      }
      const long long ii = integer(texture, "source", missing, 0, static_cast<long long>(array_of("images").size()) - 1,
                                   "texture " + std::to_string(ti));
      if (auto done = image_material.find(ii); done != image_material.end()) {
        raw_.textures[static_cast<std::size_t>(m)] = raw_.textures[static_cast<std::size_t>(done->second)];
        continue;
      }
      raw_.textures[static_cast<std::size_t>(m)] = load_image(ii);
      image_material.emplace(ii, static_cast<int>(m));
    }
  }

  Image load_image(long long ii) {
    const json& image = element("images", ii, "image");
    const std::string what = "image " + std::to_string(ii);
    const std::string label = file_.path + ": " + what;
    std::optional<std::string> bytes;
    std::string source = label;
    if (auto uri = image.find("uri"); uri != image.end()) {
      if (!uri->is_string()) fail(what + ": 'uri' is not a string");
      const std::string u = uri->get<std::string>();
      bytes = uri_bytes(u, what, true); // checks containment and base64 first
      if (!bytes) {
        raw_.repairs.push_back(what + ": file '" + excerpt(u) + "' not found: texture ignored");
        return {};
      }
      if (u.rfind("data:", 0) != 0) {
        std::string decoded;
        decode_uri(u, decoded);
        source = (folder_ / decoded).string();
      }
    } else if (image.contains("bufferView")) {
      const long long v = integer(image, "bufferView", missing, 0, std::numeric_limits<int>::max(), what);
      bytes = std::string(buffer_view(v).bytes);
    } else {
      fail(what + " has neither 'uri' nor 'bufferView'");
    }
    if (!options_.load_textures) {
      Image none;
      none.source = source;
      return none;
    }
    try {
      Image img = decode_image(std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(bytes->data()), bytes->size()), source);
      return img;
    } catch (const InputError& e) {
      raw_.repairs.push_back(std::string("texture unreadable (") + e.what() + "): ignored");
      return {};
    }
  }

  const FileData& file_;
  const LoadOptions& options_;
  bool binary_;
  fs::path folder_;
  json root_;
  std::string_view bin_;
  bool has_bin_ = false;
  bool quantized_ = false;
  std::vector<std::optional<std::string>> buffers_;
  std::map<long long, std::string> decoded_; // EXT_meshopt_compression views, decoded
  std::vector<std::pair<long long, Mat4>> instances_;
  RawMesh raw_;
  std::vector<Vec2f> prim_uvs_;
  std::vector<Vec3f> prim_colors_;
  std::vector<Vec3f> prim_normals_;
  std::vector<char> has_uv_, has_color_, has_normal_;
  bool any_uv_ = false, any_color_ = false, any_normal_ = false;
  std::vector<int> face_material_;
  std::set<long long> used_materials_;
  long long skipped_primitives_ = 0;
};

} // namespace

RawMesh read_gltf(const FileData& file, const LoadOptions& options, bool binary) {
  return GltfReader(file, options, binary).read();
}

} // namespace quadparam::detail
