// Test-only mesh file writers (see mesh_files.h).
#include "mesh_files.h"

#include <bit>
#include <cstring>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using quadparam::TriangleMesh;
using quadparam::Vec2f;
using quadparam::Vec3;

namespace qptest {

namespace {
template <class T>
void put(std::string& out, T v, bool big_endian) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (unsigned(static_cast<unsigned char>(in[i])) << 16) | (unsigned(static_cast<unsigned char>(in[i + 1])) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += t[(v >> 6) & 63];
    out += t[v & 63];
  }
  if (i < in.size()) {
    unsigned v = unsigned(static_cast<unsigned char>(in[i])) << 16;
    if (i + 1 < in.size()) v |= unsigned(static_cast<unsigned char>(in[i + 1])) << 8;
    out += t[(v >> 18) & 63];
    out += t[(v >> 12) & 63];
    out += i + 1 < in.size() ? t[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}
} // namespace

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_ply(const fs::path& path, const TriangleMesh& m, PlyEncoding enc, PlyColor color) {
  std::ostringstream h;
  h << "ply\nformat " << (enc == PlyEncoding::ascii ? "ascii" : enc == PlyEncoding::binary_le ? "binary_little_endian" : "binary_big_endian")
    << " 1.0\ncomment written by the quadparam tests\n";
  h << "element vertex " << m.positions.size() << "\nproperty float x\nproperty float y\nproperty float z\n";
  if (color == PlyColor::uchar_rgb || color == PlyColor::uchar_rgba)
    h << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  if (color == PlyColor::uchar_rgba) h << "property uchar alpha\n";
  if (color == PlyColor::float_rgb) h << "property float red\nproperty float green\nproperty float blue\n";
  h << "element face " << m.triangles.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
  std::string body;
  const bool be = enc == PlyEncoding::binary_be;
  auto c8 = [&](std::size_t v, int k) { return static_cast<unsigned char>(std::lround(m.colors[v][k] * 255.0f)); };
  if (enc == PlyEncoding::ascii) {
    std::ostringstream b;
    b.precision(9);
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
      b << float(m.positions[v].x()) << ' ' << float(m.positions[v].y()) << ' ' << float(m.positions[v].z());
      if (color == PlyColor::uchar_rgb || color == PlyColor::uchar_rgba)
        b << ' ' << int(c8(v, 0)) << ' ' << int(c8(v, 1)) << ' ' << int(c8(v, 2));
      if (color == PlyColor::uchar_rgba) b << " 255";
      if (color == PlyColor::float_rgb) b << ' ' << m.colors[v][0] << ' ' << m.colors[v][1] << ' ' << m.colors[v][2];
      b << '\n';
    }
    for (const auto& t : m.triangles) b << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
    body = b.str();
  } else {
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
      for (int k = 0; k < 3; ++k) put(body, static_cast<float>(m.positions[v][k]), be);
      if (color == PlyColor::uchar_rgb || color == PlyColor::uchar_rgba)
        for (int k = 0; k < 3; ++k) body.push_back(static_cast<char>(c8(v, k)));
      if (color == PlyColor::uchar_rgba) body.push_back(static_cast<char>(255));
      if (color == PlyColor::float_rgb)
        for (int k = 0; k < 3; ++k) put(body, m.colors[v][k], be);
    }
    for (const auto& t : m.triangles) {
      body.push_back(3);
      for (int k = 0; k < 3; ++k) put(body, static_cast<std::int32_t>(t[k]), be);
    }
  }
  write_text(path, h.str() + body);
}

void write_off(const fs::path& path, const TriangleMesh& m) {
  std::ostringstream o;
  o.precision(17);
  o << (m.has_colors() ? "COFF" : "OFF") << "\n# test\n" << m.positions.size() << ' ' << m.triangles.size() << " 0\n";
  for (std::size_t v = 0; v < m.positions.size(); ++v) {
    o << m.positions[v].x() << ' ' << m.positions[v].y() << ' ' << m.positions[v].z();
    if (m.has_colors())
      for (int k = 0; k < 3; ++k) o << ' ' << std::lround(m.colors[v][k] * 255.0f);
    if (m.has_colors()) o << " 255";
    o << '\n';
  }
  for (const auto& t : m.triangles) o << "3 " << t[0] << ' ' << t[1] << ' ' << t[2] << '\n';
  write_text(path, o.str());
}

void write_stl(const fs::path& path, const TriangleMesh& m, bool binary) {
  if (binary) {
    std::string out(80, ' ');
    out.replace(0, 14, "binary by test");
    put(out, static_cast<std::uint32_t>(m.triangles.size()), false);
    for (const auto& t : m.triangles) {
      const Vec3 n = (m.positions[t[1]] - m.positions[t[0]]).cross(m.positions[t[2]] - m.positions[t[0]]).normalized();
      for (int k = 0; k < 3; ++k) put(out, static_cast<float>(n[k]), false);
      for (int v : t)
        for (int k = 0; k < 3; ++k) put(out, static_cast<float>(m.positions[v][k]), false);
      out.append(2, '\0');
    }
    write_text(path, out);
    return;
  }
  std::ostringstream o;
  o.precision(9);
  o << "solid test\n";
  for (const auto& t : m.triangles) {
    o << "  facet normal 0 0 0\n    outer loop\n";
    for (int v : t) o << "      vertex " << float(m.positions[v].x()) << ' ' << float(m.positions[v].y()) << ' ' << float(m.positions[v].z()) << '\n';
    o << "    endloop\n  endfacet\n";
  }
  o << "endsolid test\n";
  write_text(path, o.str());
}

void write_obj_textured(const fs::path& path, const TriangleMesh& m, const std::vector<std::string>& textures) {
  std::ostringstream o;
  o.precision(17);
  const std::string mtl_name = path.stem().string() + ".mtl";
  if (!textures.empty()) o << "mtllib " << mtl_name << "\n";
  for (std::size_t v = 0; v < m.positions.size(); ++v)
    o << "v " << m.positions[v].x() << ' ' << m.positions[v].y() << ' ' << m.positions[v].z() << '\n';
  for (const auto& c : m.corner_uvs)
    for (const Vec2f& uv : c) o << "vt " << uv.x() << ' ' << 1.0 - double(uv.y()) << '\n';
  int current = -2;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const int mat = m.triangle_texture.empty() ? 0 : m.triangle_texture[t];
    if (!textures.empty() && mat != current) {
      o << "usemtl mat" << mat << '\n';
      current = mat;
    }
    o << "f";
    for (int k = 0; k < 3; ++k) o << ' ' << m.triangles[t][k] + 1 << '/' << 3 * t + k + 1;
    o << '\n';
  }
  write_text(path, o.str());
  if (!textures.empty()) {
    std::ostringstream mtl;
    for (std::size_t i = 0; i < textures.size(); ++i)
      mtl << "newmtl mat" << i << "\nKd 0.5 0.25 1\nmap_Kd " << textures[i] << "\n\n";
    write_text(path.parent_path() / mtl_name, mtl.str());
  }
}

GltfBuilder::GltfBuilder() {
  doc = {{"asset", {{"version", "2.0"}, {"generator", "quadparam tests"}}},
         {"buffers", nlohmann::json::array({nlohmann::json{{"byteLength", 0}}})},
         {"bufferViews", nlohmann::json::array()},
         {"accessors", nlohmann::json::array()},
         {"meshes", nlohmann::json::array()},
         {"nodes", nlohmann::json::array()}};
}

int GltfBuilder::add_view(const void* data, std::size_t size, int stride) {
  while (bin.size() % 4) bin.push_back('\0');
  const std::size_t offset = bin.size();
  bin.append(static_cast<const char*>(data), size);
  nlohmann::json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}};
  if (stride) v["byteStride"] = stride;
  doc["bufferViews"].push_back(v);
  doc["buffers"][0]["byteLength"] = bin.size();
  return static_cast<int>(doc["bufferViews"].size()) - 1;
}

int GltfBuilder::add_accessor(int view, int component_type, long long count, const std::string& type, long long offset,
                              bool normalized) {
  nlohmann::json a = {{"bufferView", view}, {"componentType", component_type}, {"count", count}, {"type", type}};
  if (offset) a["byteOffset"] = offset;
  if (normalized) a["normalized"] = true;
  doc["accessors"].push_back(a);
  return static_cast<int>(doc["accessors"].size()) - 1;
}

int GltfBuilder::add_mesh(const TriangleMesh& m, const std::vector<Vec2f>& uvs, int material) {
  std::vector<float> pos;
  for (const Vec3& p : m.positions)
    for (int k = 0; k < 3; ++k) pos.push_back(static_cast<float>(p[k]));
  std::vector<std::uint32_t> idx;
  for (const auto& t : m.triangles)
    for (int v : t) idx.push_back(static_cast<std::uint32_t>(v));
  const int pv = add_view(pos.data(), pos.size() * 4);
  int pa = add_accessor(pv, 5126, static_cast<long long>(m.positions.size()), "VEC3");
  const auto box = quadparam::bounding_box(m.positions);
  doc["accessors"][pa]["min"] = {float(box[0].x()), float(box[0].y()), float(box[0].z())};
  doc["accessors"][pa]["max"] = {float(box[1].x()), float(box[1].y()), float(box[1].z())};
  const int iv = add_view(idx.data(), idx.size() * 4);
  const int ia = add_accessor(iv, 5125, static_cast<long long>(idx.size()), "SCALAR");
  nlohmann::json prim = {{"attributes", {{"POSITION", pa}}}, {"indices", ia}, {"mode", 4}};
  if (!uvs.empty()) {
    std::vector<float> uv;
    for (const Vec2f& t : uvs) {
      uv.push_back(t.x());
      uv.push_back(t.y());
    }
    const int uvv = add_view(uv.data(), uv.size() * 4);
    prim["attributes"]["TEXCOORD_0"] = add_accessor(uvv, 5126, static_cast<long long>(uvs.size()), "VEC2");
  }
  if (m.has_colors()) {
    // COLOR_0 is linear: store the linear values of the sRGB colours.
    std::vector<float> c;
    for (const auto& col : m.colors)
      for (int k = 0; k < 3; ++k) {
        const float s = col[k];
        c.push_back(s <= 0.04045f ? s / 12.92f : std::pow((s + 0.055f) / 1.055f, 2.4f));
      }
    const int cv = add_view(c.data(), c.size() * 4);
    prim["attributes"]["COLOR_0"] = add_accessor(cv, 5126, static_cast<long long>(m.colors.size()), "VEC3");
  }
  if (material >= 0) prim["material"] = material;
  doc["meshes"].push_back({{"primitives", nlohmann::json::array({prim})}});
  return static_cast<int>(doc["meshes"].size()) - 1;
}

int GltfBuilder::add_node(nlohmann::json node) {
  doc["nodes"].push_back(std::move(node));
  return static_cast<int>(doc["nodes"].size()) - 1;
}

void GltfBuilder::set_scene(const std::vector<int>& roots) {
  doc["scene"] = 0;
  doc["scenes"] = nlohmann::json::array({nlohmann::json{{"nodes", roots}}});
}

void GltfBuilder::write_glb(const fs::path& path) const {
  std::string js = doc.dump();
  while (js.size() % 4) js.push_back(' ');
  std::string b = bin;
  while (b.size() % 4) b.push_back('\0');
  std::string out = "glTF";
  put(out, std::uint32_t(2), false);
  put(out, static_cast<std::uint32_t>(12 + 8 + js.size() + 8 + b.size()), false);
  put(out, static_cast<std::uint32_t>(js.size()), false);
  put(out, std::uint32_t(0x4E4F534A), false);
  out += js;
  put(out, static_cast<std::uint32_t>(b.size()), false);
  put(out, std::uint32_t(0x004E4942), false);
  out += b;
  write_text(path, out);
}

void GltfBuilder::write_gltf(const fs::path& path, const std::string& bin_name) const {
  nlohmann::json d = doc;
  if (bin_name.empty()) {
    d["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(bin);
  } else {
    d["buffers"][0]["uri"] = bin_name;
    write_text(path.parent_path() / bin_name, bin);
  }
  write_text(path, d.dump(1));
}

} // namespace qptest
