// Mesh loading (quadparam/mesh/load.h): file checks, dispatch on the extension to our bounded
// readers (raw_mesh.h), fan triangulation of the stored polygons, then validation and repair
// (validate.h). Not from the paper: it provides the input mesh that §3 starts from.
#include "quadparam/mesh/load.h"

#include "quadparam/mesh/validate.h"
#include "raw_mesh.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <new>

namespace quadparam {
namespace detail {

namespace fs = std::filesystem;

std::string excerpt(std::string_view s) {
  std::string out;
  for (char c : s.substr(0, 60)) out += (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) ? '?' : c;
  if (s.size() > 60) out += "...";
  return out;
}

bool is_contained_relative_path(std::string_view p) {
  if (p.empty()) return false;
  if (p[0] == '/' || p[0] == '\\') return false;
  if (p.size() >= 2 && p[1] == ':') return false;       // drive letter
  if (p.find("://") != std::string_view::npos) return false; // URI scheme
  if (p.find(':') != std::string_view::npos && p.find(':') < p.find('/')) return false; // scheme:...
  std::size_t start = 0;
  while (start <= p.size()) {
    std::size_t end = p.find_first_of("/\\", start);
    if (end == std::string_view::npos) end = p.size();
    if (p.substr(start, end - start) == "..") return false;
    start = end + 1;
  }
  return true;
}

namespace {
thread_local std::vector<std::string>* files_read_sink = nullptr; // set for the duration of load_mesh
} // namespace

void note_file_read(const std::string& path) {
  if (files_read_sink) files_read_sink->push_back(path);
}

FileData read_file(const std::string& path, std::uint64_t max_bytes) {
  note_file_read(path);
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) throw InputError(path, "no such file");
  if (fs::is_directory(st)) throw InputError(path, "is a directory, not a mesh file");
  if (!fs::is_regular_file(st)) throw InputError(path, "not a regular file");
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw InputError(path, "cannot determine the file size");
  if (size == 0) throw InputError(path, "empty file");
  if (size > max_bytes) throw InputError(path, "file is larger than the limit of " + std::to_string(max_bytes) + " bytes");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open for reading");
  FileData data;
  data.path = path;
  data.bytes.resize(static_cast<std::size_t>(size));
  in.read(data.bytes.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size) throw InputError(path, "read error");
  return data;
}

} // namespace detail

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

//! One normal per file vertex from the normals on its face corners (RawMesh::corner_normal): the
//! mean of the corners' unit normals, each weighted by the corner's interior angle in its polygon,
//! so that neither the triangulation nor the number of faces on each side of a hard edge biases it
//! (the unweighted mean where every angle vanishes). A vertex whose corner normals are all zero or
//! non-finite gets a zero normal (validation replaces it by the geometric one). Empty, with a note
//! in raw.repairs, when some vertex used by a face has no normal on any corner: a partial normal
//! field is not kept.
std::vector<Vec3f> vertex_normals_from_corners(detail::RawMesh& raw) {
  if (raw.corner_normal.empty() || raw.normals.empty()) return {};
  const std::size_t nv = raw.positions.size();
  std::vector<Vec3> weighted(nv, Vec3::Zero()), plain(nv, Vec3::Zero());
  std::vector<char> used(nv, 0), has(nv, 0);
  const int nf = raw.n_faces();
  for (int f = 0; f < nf; ++f) {
    const int b = raw.face_offsets[f], e = raw.face_offsets[f + 1];
    for (int k = b; k < e; ++k) {
      const auto v = static_cast<std::size_t>(raw.corner_vertex[k]);
      used[v] = 1;
      const int ni = k < static_cast<int>(raw.corner_normal.size()) ? raw.corner_normal[k] : -1;
      if (ni < 0 || ni >= static_cast<int>(raw.normals.size())) continue;
      has[v] = 1;
      const Vec3 n = raw.normals[static_cast<std::size_t>(ni)].cast<double>();
      const double len = n.norm();
      if (!(len > 0) || !std::isfinite(len)) continue;
      const Vec3& p = raw.positions[v];
      const Vec3 a = raw.positions[static_cast<std::size_t>(raw.corner_vertex[k == b ? e - 1 : k - 1])] - p;
      const Vec3 c = raw.positions[static_cast<std::size_t>(raw.corner_vertex[k + 1 == e ? b : k + 1])] - p;
      double angle = std::atan2(a.cross(c).norm(), a.dot(c));
      if (!std::isfinite(angle)) angle = 0;
      weighted[v] += angle * (n / len);
      plain[v] += n / len;
    }
  }
  long long n_used = 0, n_has = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    n_used += used[v];
    n_has += used[v] && has[v];
  }
  if (n_has < n_used) {
    if (n_has > 0)
      raw.repairs.push_back("vertex normals on only " + std::to_string(n_has) + " of " + std::to_string(n_used) +
                            " vertices: normals ignored");
    return {};
  }
  std::vector<Vec3f> out(nv, Vec3f::Zero());
  for (std::size_t v = 0; v < nv; ++v) {
    const Vec3& n = weighted[v].norm() > 0 ? weighted[v] : plain[v];
    const double len = n.norm();
    if (len > 0 && std::isfinite(len)) out[v] = (n / len).cast<float>();
  }
  return out;
}

//! Fan-triangulates the stored polygons into an unwelded TriangleMesh on the file vertices.
TriangleMesh triangulate(detail::RawMesh& raw) {
  TriangleMesh m;
  m.normals = vertex_normals_from_corners(raw);
  raw.normals = {};
  raw.corner_normal = {};
  m.positions = std::move(raw.positions);
  m.colors = std::move(raw.colors);
  const int nf = raw.n_faces();
  std::size_t n_tri = 0;
  for (int f = 0; f < nf; ++f) n_tri += static_cast<std::size_t>(raw.face_offsets[f + 1] - raw.face_offsets[f] - 2);
  m.triangles.reserve(n_tri);
  const bool uvs = !raw.corner_uv.empty();
  const bool materials = !raw.face_material.empty();
  if (uvs) m.corner_uvs.reserve(n_tri);
  if (materials || uvs) m.triangle_texture.reserve(n_tri);
  for (int f = 0; f < nf; ++f) {
    const int b = raw.face_offsets[f], e = raw.face_offsets[f + 1];
    const int material = materials ? raw.face_material[f] : (uvs ? -1 : -1);
    for (int k = b + 1; k + 1 < e; ++k) {
      m.triangles.push_back({raw.corner_vertex[b], raw.corner_vertex[k], raw.corner_vertex[k + 1]});
      if (uvs) {
        std::array<Vec2f, 3> t;
        const int ids[3] = {b, k, k + 1};
        for (int i = 0; i < 3; ++i) {
          const int u = raw.corner_uv[ids[i]];
          t[i] = u >= 0 ? raw.uvs[u] : Vec2f(0, 0);
        }
        m.corner_uvs.push_back(t);
      }
      if (materials || uvs) m.triangle_texture.push_back(material);
    }
  }
  m.textures = std::move(raw.textures);
  m.texture_fallback_color = std::move(raw.fallback_colors);
  if (!materials && m.textures.empty()) m.triangle_texture.clear();
  m.file_vertex_to_vertex.resize(m.positions.size());
  for (std::size_t i = 0; i < m.positions.size(); ++i) m.file_vertex_to_vertex[i] = static_cast<int>(i);
  return m;
}

} // namespace

LoadResult load_mesh(const std::string& path, const LoadOptions& options) {
  const std::string ext = lower_extension(path);
  std::vector<std::string> files_read;
  struct SinkGuard {
    explicit SinkGuard(std::vector<std::string>* s) { detail::files_read_sink = s; }
    ~SinkGuard() { detail::files_read_sink = nullptr; }
  } sink_guard(&files_read);
  try {
    std::string format;
    if (ext == ".obj") format = "obj";
    else if (ext == ".ply") format = "ply";
    else if (ext == ".off") format = "off";
    else if (ext == ".stl") format = "stl";
    else if (ext == ".gltf") format = "gltf";
    else if (ext == ".glb") format = "glb";
    // The file must exist and be a file before the extension matters (clearer messages).
    const detail::FileData file = detail::read_file(path, options.max_file_bytes);
    if (format.empty())
      throw InputError(path, "unsupported file extension '" + ext + "' (obj, ply, off, stl, gltf, glb)");

    detail::RawMesh raw;
    if (format == "obj") raw = detail::read_obj(file, options);
    else if (format == "ply") raw = detail::read_ply(file, options);
    else if (format == "off") raw = detail::read_off(file, options);
    else if (format == "stl") raw = detail::read_stl(file, options);
    else raw = detail::read_gltf(file, options, format == "glb");

    LoadResult r;
    r.report.file = path;
    r.report.format = format;
    r.report.file_vertices = static_cast<long long>(raw.positions.size());
    r.report.file_faces = raw.stored_faces;
    r.report.repairs = std::move(raw.repairs);
    raw.repairs.clear(); // triangulate() may add notes
    std::sort(files_read.begin(), files_read.end());
    files_read.erase(std::unique(files_read.begin(), files_read.end()), files_read.end());
    r.report.files_read = files_read;
    if (raw.n_faces() == 0) {
      if (raw.stored_faces > 0) throw InputError(path, "no faces with 3 or more vertices");
      throw InputError(path, "no faces");
    }
    TriangleMesh tri = triangulate(raw);
    r.report.repairs.insert(r.report.repairs.end(), raw.repairs.begin(), raw.repairs.end());
    r.report.file_triangles = static_cast<long long>(tri.triangles.size());

    ValidateOptions vo;
    vo.weld_tolerance = options.weld_tolerance;
    vo.tiny_component_fraction = options.tiny_component_fraction;
    vo.min_component_triangles = options.min_component_triangles;
    vo.log = options.log;
    ValidateResult v = validate_mesh(std::move(tri), path, vo);
    r.mesh = std::move(v.mesh);
    r.report.repairs.insert(r.report.repairs.end(), v.repairs.begin(), v.repairs.end());
    for (const std::string& line : r.report.repairs) log_message(options.log, LogLevel::info, path + ": " + line);
    return r;
  } catch (const std::bad_alloc&) {
    throw InputError(path, "out of memory while reading (the file is too large for this machine)");
  } catch (const std::length_error&) {
    throw InputError(path, "out of memory while reading (the file is too large for this machine)");
  }
}

} // namespace quadparam
