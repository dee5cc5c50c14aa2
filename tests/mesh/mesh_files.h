#pragma once
// Test-only writers of mesh files in every input format, independent of the library's readers, and
// a small glTF builder (JSON + binary buffer) for hand-made, well-formed or deliberately broken files.
#include "quadparam/mesh/triangle_mesh.h"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace qptest {

enum class PlyEncoding { ascii, binary_le, binary_be };
enum class PlyColor { none, uchar_rgb, uchar_rgba, float_rgb };

void write_text(const std::filesystem::path& path, const std::string& text);
std::string read_text(const std::filesystem::path& path);

//! PLY with float x y z, optional colours, int vertex_indices (uchar counts).
void write_ply(const std::filesystem::path& path, const quadparam::TriangleMesh& mesh, PlyEncoding enc,
               PlyColor color = PlyColor::none);
//! OFF, or COFF with 0..255 integer colours when the mesh has colours.
void write_off(const std::filesystem::path& path, const quadparam::TriangleMesh& mesh);
//! STL (three separate vertices per facet).
void write_stl(const std::filesystem::path& path, const quadparam::TriangleMesh& mesh, bool binary);
//! OBJ with one vt per triangle corner (OBJ convention: v up, so the file holds 1 - v of corner_uvs)
//! and, when texture_files is not empty, an .mtl beside it with one material per entry
//! (triangle_texture picks the material).
void write_obj_textured(const std::filesystem::path& path, const quadparam::TriangleMesh& mesh,
                        const std::vector<std::string>& texture_files);

//! A glTF document under construction: one binary buffer (GLB chunk or .bin / data URI).
struct GltfBuilder {
  nlohmann::json doc;
  std::string bin;

  GltfBuilder();
  //! Appends bytes (4-byte aligned), adds a bufferView over them; returns its index.
  int add_view(const void* data, std::size_t size, int stride = 0);
  //! Adds an accessor; returns its index.
  int add_accessor(int view, int component_type, long long count, const std::string& type, long long offset = 0,
                   bool normalized = false);
  //! Adds a mesh with one triangle primitive from a TriangleMesh (positions, indices, optional per-vertex
  //! TEXCOORD_0 from uvs and COLOR_0 from colors); returns the mesh index.
  int add_mesh(const quadparam::TriangleMesh& mesh, const std::vector<quadparam::Vec2f>& vertex_uvs = {},
               int material = -1);
  //! Adds a node (with optional TRS / matrix members already set in node) and returns its index.
  int add_node(nlohmann::json node);
  //! Scene 0 with these root nodes.
  void set_scene(const std::vector<int>& roots);
  //! Writes .glb (buffer 0 = BIN chunk).
  void write_glb(const std::filesystem::path& path) const;
  //! Writes .gltf with buffer 0 as a file beside it (bin_name) or, when bin_name is empty, a data URI.
  void write_gltf(const std::filesystem::path& path, const std::string& bin_name) const;
};

} // namespace qptest
