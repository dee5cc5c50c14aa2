// AssetContent helpers shared by the glTF and USD writers: validation, texture names, texture
// files, face-varying UVs of a control mesh from its triangulated level (DESIGN.md "Command-line
// contract", output file table).
#include "quadparam/export/asset.h"

#include <cmath>
#include <fstream>
#include <stdexcept>
#include <string>

namespace quadparam {

namespace {

void require(bool condition, const std::string& message) {
  if (!condition) throw std::invalid_argument("asset content: " + message);
}

bool finite(const auto& v) { return v.allFinite(); }

void write_bytes(const std::filesystem::path& path, const std::vector<std::uint8_t>& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (out) out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!out) throw ProcessingError("cannot write " + path.string());
}

} // namespace

std::string color_texture_name(const std::string& mime_type) {
  if (mime_type == "image/png") return "atlas_color.png";
  if (mime_type == "image/jpeg") return "atlas_color.jpg";
  if (mime_type == "image/webp") return "atlas_color.webp";
  if (mime_type == "image/ktx2") return "atlas_color.ktx2";
  throw std::invalid_argument("asset content: colour texture MIME type '" + mime_type +
                              "' is none of image/png, image/jpeg, image/webp, image/ktx2");
}

std::string normal_texture_name(int lod, const std::string& mime_type) {
  const char* ext = mime_type == "image/png" ? ".png" : mime_type == "image/webp" ? ".webp" : mime_type == "image/ktx2" ? ".ktx2" : nullptr;
  if (ext == nullptr)
    throw std::invalid_argument("asset content: normal map MIME type '" + mime_type +
                                "' is none of image/png, image/webp, image/ktx2");
  return "atlas_normal_LOD" + std::to_string(lod) + ext;
}

void validate_asset_content(const AssetContent& content) {
  require(!content.levels.empty(), "no levels");
  require(!content.name.empty(), "empty model name");
  require(std::isfinite(content.unit_scale) && content.unit_scale > 0.0, "unit_scale must be > 0");
  require(content.origin.allFinite(), "origin must be finite");
  require(std::isfinite(content.roughness) && content.roughness >= 0.0f && content.roughness <= 1.0f,
          "roughness must be in [0, 1]");
  require(!content.color.bytes.empty(), "empty colour texture");
  require(content.color.mime_type == "image/png" || content.color.mime_type == "image/jpeg",
          "colour texture MIME type '" + content.color.mime_type + "' is neither image/png nor image/jpeg");
  require(content.normal_maps.size() == content.levels.size(), "need one normal map per level");
  const auto compact = [](const EncodedImage& image) {
    return image.bytes.empty() || image.mime_type == "image/webp" || image.mime_type == "image/ktx2";
  };
  require(compact(content.gltf_color), "gltf_color must be image/webp or image/ktx2");
  require(content.gltf_normal_maps.empty() || content.gltf_normal_maps.size() == content.levels.size(),
          "gltf_normal_maps must be empty or have one entry per level");
  for (const EncodedImage& image : content.gltf_normal_maps)
    require(compact(image), "gltf_normal_maps must be image/webp or image/ktx2");
  for (std::size_t k = 0; k < content.levels.size(); ++k) {
    const std::string lk = "level " + std::to_string(k) + ": ";
    require(content.normal_maps[k].mime_type == "image/png" && !content.normal_maps[k].bytes.empty(),
            lk + "normal map must be non-empty PNG");
    const LevelMesh& m = content.levels[k];
    const std::size_t n = m.n_vertices();
    require(m.level >= 0, lk + "negative LevelMesh::level");
    require(n > 0 && !m.indices.empty(), lk + "empty mesh");
    require(n <= 0xffffffffu, lk + "too many vertices");
    require(m.normals.size() == n && m.tangents.size() == n && m.uvs.size() == n,
            lk + "normals, tangents and uvs must have one entry per position");
    require(m.indices.size() % 3 == 0, lk + "index count is not a multiple of 3");
    // Element loops test first and build the message only on failure.
    bool ok = true;
    for (std::uint32_t i : m.indices) ok = ok && i < n;
    require(ok, lk + "index out of range");
    for (std::size_t i = 0; i < n; ++i)
      ok = ok && finite(m.positions[i]) && finite(m.normals[i]) && finite(m.tangents[i]) && finite(m.uvs[i]);
    require(ok, lk + "non-finite vertex attribute");
    require(m.vertex_source.empty() || m.vertex_source.size() == n, lk + "vertex_source size");
    require(m.triangle_face.empty() || m.triangle_face.size() == m.n_triangles(), lk + "triangle_face size");
    for (int s : m.vertex_source) ok = ok && s >= 0;
    require(ok, lk + "negative vertex_source");
  }
  const PolyMesh& b = content.base;
  if (b.n_faces() > 0) {
    require(b.face_offsets.back() == static_cast<int>(b.face_vertices.size()), "base face_offsets");
    bool ok = true;
    for (int v : b.face_vertices) ok = ok && v >= 0 && v < b.n_vertices();
    require(ok, "base face vertex out of range");
    for (const auto& p : b.positions) ok = ok && finite(p);
    require(ok, "base: non-finite position");
    for (const auto& e : b.sharp_edges)
      require(e[0] >= 0 && e[0] < b.n_vertices() && e[1] >= 0 && e[1] < b.n_vertices(), "base sharp edge out of range");
    for (int v : b.sharp_vertices) require(v >= 0 && v < b.n_vertices(), "base sharp vertex out of range");
    require(content.base_uvs.empty() || content.base_uvs.size() == b.face_vertices.size(),
            "base_uvs must have one UV per face corner");
  }
}

std::vector<Vec2f> face_varying_uvs(const PolyMesh& control, const LevelMesh& level) {
  if (level.triangle_face.size() != level.n_triangles() || level.vertex_source.size() != level.n_vertices())
    throw std::invalid_argument("face_varying_uvs: level has no triangle_face / vertex_source");
  std::vector<Vec2f> uvs(control.face_vertices.size(), Vec2f::Zero());
  for (std::size_t t = 0; t < level.n_triangles(); ++t) {
    const int f = level.triangle_face[t];
    if (f < 0 || f >= control.n_faces())
      throw std::invalid_argument("face_varying_uvs: triangle_face out of range");
    const int begin = control.face_offsets[f], end = control.face_offsets[f + 1];
    for (int c = 0; c < 3; ++c) {
      const std::uint32_t vi = level.indices[3 * t + c];
      const int source = level.vertex_source[vi];
      for (int j = begin; j < end; ++j)
        if (control.face_vertices[j] == source) uvs[j] = level.uvs[vi];
    }
  }
  return uvs;
}

std::vector<std::string> write_texture_files(const AssetContent& content, const std::filesystem::path& directory) {
  std::filesystem::create_directories(directory);
  std::vector<std::string> files;
  const std::string color = color_texture_name(content.color.mime_type);
  write_bytes(directory / color, content.color.bytes);
  files.push_back(color);
  for (std::size_t k = 0; k < content.normal_maps.size(); ++k) {
    const std::string name = normal_texture_name(lod_index(content, static_cast<int>(k)));
    write_bytes(directory / name, content.normal_maps[k].bytes);
    files.push_back(name);
  }
  return files;
}

} // namespace quadparam
