// Wavefront OBJ reader (bounded, our own): v (with optional "r g b" vertex colours), vt (flipped to
// the glTF convention v' = 1 - v), vn (shading normals), f (polygons, negative relative indices,
// v/vt/vn forms), mtllib / usemtl with the .mtl file's Kd and map_Kd (one texture per material:
// each face keeps its own material as its colour source, as photogrammetry tools write them). Not
// from the paper: it feeds the input mesh of §3 and the colour sources baked in §6.
// Rules: index 0 and relative indices before the first element are rejected; out-of-range indices
// are rejected once the whole file is read (forward references are legal); faces with fewer than
// three corners are dropped and counted; texture files are only read from the input's folder.
// Normals never make a file unreadable: a malformed vn line is kept as an invalid normal (replaced
// by the geometric one in validation), and a normal index outside the vn list (or before its start)
// drops every normal of the file with a note. OBJ normals are per corner, our vertices per position:
// load.cpp gives each vertex the angle-weighted mean of its corners' normals.
#include "raw_mesh.h"

#include "quadparam/mesh/image_io.h"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <map>

namespace quadparam::detail {
namespace {

namespace fs = std::filesystem;

struct Material {
  std::string name;
  std::string texture_file; //!< as written in the .mtl (resolved later)
  Vec3f kd{0.8f, 0.8f, 0.8f};
  bool has_kd = false;
};

std::string_view strip_comment(std::string_view line) {
  const std::size_t hash = line.find('#');
  if (hash != std::string_view::npos) line = line.substr(0, hash);
  return line;
}

//! The file name of a map_Kd statement after its options (-s 1 1 1, -o ..., -bm 1, -clamp on, ...).
std::string map_file_name(std::string_view rest) {
  Tokens tk(rest);
  std::string_view tok;
  std::vector<std::string_view> toks;
  while (tk.next(tok)) toks.push_back(tok);
  std::size_t i = 0;
  while (i < toks.size() && toks[i].size() > 1 && toks[i][0] == '-') {
    const std::string_view opt = toks[i++];
    int max_args = 1;
    if (opt == "-o" || opt == "-s" || opt == "-t") max_args = 3;
    else if (opt == "-mm") max_args = 2;
    for (int a = 0; a < max_args && i < toks.size(); ++a) {
      double d;
      if (a > 0 && !parse_double(toks[i], d)) break; // optional trailing numbers
      ++i;
    }
  }
  if (i >= toks.size()) return {};
  // The rest (file names may contain spaces).
  const std::size_t begin = static_cast<std::size_t>(toks[i].data() - rest.data());
  std::string name(rest.substr(begin));
  while (!name.empty() && is_space(name.back())) name.pop_back();
  return name;
}

class ObjReader {
public:
  ObjReader(const FileData& file, const LoadOptions& options)
      : file_(file), options_(options), folder_(fs::path(file.path).parent_path()) {}

  RawMesh read() {
    LineReader lines(file_.bytes);
    std::string_view line;
    while (lines.next(line)) {
      line_ = lines.line_number();
      line = strip_comment(line);
      Tokens tk(line);
      std::string_view tag;
      if (!tk.next(tag)) continue;
      if (tag == "v") read_vertex(tk);
      else if (tag == "vt") read_uv(tk);
      else if (tag == "vn") read_normal(tk);
      else if (tag == "f" || tag == "fo") read_face(tk);
      else if (tag == "usemtl") current_material_ = material_index(std::string(tk.rest()));
      else if (tag == "mtllib") mtllibs_.emplace_back(tk.rest());
      // g, o, s, l, p, curves and unknown statements carry nothing we use.
    }
    finish();
    return std::move(raw_);
  }

private:
  [[noreturn]] void fail(const std::string& problem) const {
    throw InputError(file_.path, "line " + std::to_string(line_) + ": " + problem);
  }

  void read_vertex(Tokens& tk) {
    double v[7];
    int n = 0;
    std::string_view tok;
    while (n < 7 && tk.next(tok)) {
      if (!parse_double(tok, v[n])) fail("bad vertex coordinate '" + excerpt(tok) + "'");
      ++n;
    }
    if (n < 3) fail("vertex with fewer than 3 coordinates");
    if (raw_.positions.size() >= static_cast<std::size_t>(max_elements)) fail("too many vertices");
    raw_.positions.emplace_back(v[0], v[1], v[2]);
    if (n >= 6) {
      // "v x y z r g b" (a 4th homogeneous coordinate before the colour is not a format anyone writes)
      vertex_colors_.emplace_back(static_cast<float>(v[3]), static_cast<float>(v[4]), static_cast<float>(v[5]));
      vertex_has_color_.push_back(1);
      ++colored_;
    } else {
      vertex_colors_.emplace_back(0.f, 0.f, 0.f);
      vertex_has_color_.push_back(0);
    }
  }

  void read_uv(Tokens& tk) {
    double v[2] = {0, 0};
    std::string_view tok;
    int n = 0;
    while (n < 2 && tk.next(tok)) {
      if (!parse_double(tok, v[n])) fail("bad texture coordinate '" + excerpt(tok) + "'");
      ++n;
    }
    if (n < 1) fail("texture coordinate without values");
    raw_.uvs.emplace_back(static_cast<float>(v[0]), static_cast<float>(1.0 - v[1]));
  }

  void read_normal(Tokens& tk) {
    double v[3];
    int n = 0;
    bool ok = true;
    std::string_view tok;
    while (n < 3 && tk.next(tok)) ok &= parse_double(tok, v[n++]);
    if (raw_.normals.size() >= static_cast<std::size_t>(max_elements)) fail("too many normals");
    if (!ok || n < 3) {
      raw_.normals.emplace_back(std::numeric_limits<float>::quiet_NaN(), 0.f, 0.f); // invalid: replaced later
      ++malformed_normals_;
      return;
    }
    raw_.normals.emplace_back(static_cast<float>(v[0]), static_cast<float>(v[1]), static_cast<float>(v[2]));
  }

  //! A normal index (1-based or negative) as a 0-based index, or -1 when it points before the first
  //! normal or beyond any count we accept (the file's normals are then dropped, see finish()).
  long long resolve_normal(std::string_view tok, std::string_view corner) {
    long long i;
    if (!parse_int(tok, i) || i == 0) fail("bad normal index in '" + excerpt(corner) + "'");
    const long long count = static_cast<long long>(raw_.normals.size());
    if (i < 0) i = i < -count ? -1 : count + i;
    else i = i > max_elements ? -1 : i - 1;
    if (i < 0) bad_normal_ref_ = true;
    return i;
  }

  //! Resolves a 1-based or negative OBJ index against count elements read so far; returns 0-based
  //! (possibly >= count for a forward reference, checked in finish()).
  long long resolve(std::string_view tok, long long count, const char* what) {
    long long i;
    if (!parse_int(tok, i)) fail(std::string("bad ") + what + " index '" + excerpt(tok) + "'");
    if (i == 0) fail(std::string(what) + " index 0 (OBJ indices start at 1)");
    if (i < 0) {
      if (-i > count) fail(std::string("relative ") + what + " index " + std::to_string(i) + " points before the first " + what);
      return count + i;
    }
    if (i > max_elements) fail(std::string(what) + " index " + std::to_string(i) + " is out of range");
    return i - 1;
  }

  void read_face(Tokens& tk) {
    ++raw_.stored_faces;
    corners_.clear();
    uv_corners_.clear();
    normal_corners_.clear();
    bool all_uv = true, any_normal = false;
    std::string_view tok;
    while (tk.next(tok)) {
      const std::size_t s1 = tok.find('/');
      const std::string_view vtok = tok.substr(0, s1);
      corners_.push_back(resolve(vtok, static_cast<long long>(raw_.positions.size()), "vertex"));
      if (s1 != std::string_view::npos) {
        std::string_view rest = tok.substr(s1 + 1);
        const std::size_t s2 = rest.find('/');
        const std::string_view ttok = rest.substr(0, s2);
        if (!ttok.empty()) uv_corners_.push_back(resolve(ttok, static_cast<long long>(raw_.uvs.size()), "texture coordinate"));
        else all_uv = false;
        if (s2 != std::string_view::npos && !rest.substr(s2 + 1).empty()) {
          normal_corners_.push_back(resolve_normal(rest.substr(s2 + 1), tok));
          any_normal = true;
        } else {
          normal_corners_.push_back(-1);
        }
      } else {
        all_uv = false;
        normal_corners_.push_back(-1);
      }
    }
    if (corners_.size() < 3) {
      ++raw_.dropped_small_faces;
      return;
    }
    for (long long c : corners_) {
      max_vertex_ref_ = std::max(max_vertex_ref_, c);
      raw_.corner_vertex.push_back(static_cast<int>(c));
    }
    const int face = raw_.n_faces();
    if (all_uv && uv_corners_.size() == corners_.size()) {
      if (raw_.corner_uv.empty() && face > 0) raw_.corner_uv.assign(raw_.corner_vertex.size() - corners_.size(), -1);
      for (long long c : uv_corners_) {
        max_uv_ref_ = std::max(max_uv_ref_, c);
        raw_.corner_uv.push_back(static_cast<int>(c));
      }
    } else if (!raw_.corner_uv.empty()) {
      raw_.corner_uv.insert(raw_.corner_uv.end(), corners_.size(), -1);
    }
    if (any_normal && !normals_started_) {
      raw_.corner_normal.assign(raw_.corner_vertex.size() - corners_.size(), -1); // earlier faces: none
      normals_started_ = true;
    }
    if (normals_started_)
      for (long long c : normal_corners_) {
        max_normal_ref_ = std::max(max_normal_ref_, c);
        raw_.corner_normal.push_back(static_cast<int>(c));
      }
    if (current_material_ >= 0 && !any_material_) {
      raw_.face_material.assign(face, -1);
      any_material_ = true;
    }
    if (any_material_) raw_.face_material.push_back(current_material_);
    raw_.face_offsets.push_back(static_cast<int>(raw_.corner_vertex.size()));
  }

  int material_index(const std::string& name) {
    auto it = material_by_name_.find(name);
    if (it != material_by_name_.end()) return it->second;
    const int i = static_cast<int>(material_names_.size());
    material_names_.push_back(name);
    material_by_name_.emplace(name, i);
    return i;
  }

  //! A file named in the .obj or .mtl, looked up in the input's folder only.
  fs::path local_file(const std::string& name, const char* what) {
    std::string n = name;
    std::replace(n.begin(), n.end(), '\\', '/');
    if (is_contained_relative_path(n)) return folder_ / n;
    const std::string base = fs::path(n).filename().string();
    if (base.empty() || base == "." || base == "..") return {};
    raw_.repairs.push_back(std::string(what) + " '" + excerpt(name) + "' points outside the input's folder: looked for '" +
                           base + "' beside the input instead");
    return folder_ / base;
  }

  void read_mtllib(const std::string& name) {
    const fs::path p = local_file(name, "mtllib");
    std::error_code ec;
    if (p.empty() || !fs::is_regular_file(p, ec)) {
      raw_.repairs.push_back("material library '" + excerpt(name) + "' not found: materials ignored");
      return;
    }
    const FileData mtl = read_file(p.string(), 64ull << 20);
    LineReader lines(mtl.bytes);
    std::string_view line;
    Material* current = nullptr;
    while (lines.next(line)) {
      line = strip_comment(line);
      Tokens tk(line);
      std::string_view tag;
      if (!tk.next(tag)) continue;
      if (tag == "newmtl") {
        materials_.push_back({std::string(tk.rest()), {}, {}, false});
        current = &materials_.back();
      } else if (current && tag == "Kd") {
        double c[3] = {0.8, 0.8, 0.8};
        std::string_view tok;
        for (int k = 0; k < 3 && tk.next(tok); ++k)
          if (!parse_double(tok, c[k]) || !std::isfinite(c[k])) c[k] = 0.8;
        current->kd = Vec3f(static_cast<float>(std::clamp(c[0], 0.0, 1.0)), static_cast<float>(std::clamp(c[1], 0.0, 1.0)),
                            static_cast<float>(std::clamp(c[2], 0.0, 1.0)));
        current->has_kd = true;
      } else if (current && tag == "map_Kd") {
        current->texture_file = map_file_name(tk.rest());
      }
    }
  }

  void finish() {
    const long long nv = static_cast<long long>(raw_.positions.size());
    if (nv == 0) throw InputError(file_.path, "no vertices");
    if (max_vertex_ref_ >= nv)
      throw InputError(file_.path, "face vertex index " + std::to_string(max_vertex_ref_ + 1) + " is out of range (" +
                                       std::to_string(nv) + " vertices)");
    if (max_uv_ref_ >= static_cast<long long>(raw_.uvs.size()))
      throw InputError(file_.path, "texture coordinate index " + std::to_string(max_uv_ref_ + 1) + " is out of range (" +
                                       std::to_string(raw_.uvs.size()) + " texture coordinates)");
    if (raw_.dropped_small_faces > 0)
      raw_.repairs.push_back("dropped " + std::to_string(raw_.dropped_small_faces) + " faces with fewer than 3 vertices");
    // Vertex colours: all or nothing; 0..255 values are rescaled.
    if (colored_ == nv) {
      float mx = 0;
      for (const Vec3f& c : vertex_colors_) mx = std::max(mx, c.maxCoeff());
      raw_.colors = std::move(vertex_colors_);
      if (mx > 1.0f)
        for (Vec3f& c : raw_.colors) c /= 255.0f;
      for (Vec3f& c : raw_.colors) c = c.cwiseMax(0.0f).cwiseMin(1.0f);
    } else if (colored_ > 0) {
      raw_.repairs.push_back("vertex colours on only " + std::to_string(colored_) + " of " + std::to_string(nv) +
                             " vertices: colours ignored");
    }
    if (!raw_.corner_uv.empty() && raw_.corner_uv.size() < raw_.corner_vertex.size())
      raw_.corner_uv.resize(raw_.corner_vertex.size(), -1);
    // Normals: optional, so a broken reference drops them instead of rejecting the file.
    if (!raw_.corner_normal.empty() && (bad_normal_ref_ || max_normal_ref_ >= static_cast<long long>(raw_.normals.size()))) {
      raw_.repairs.push_back("normal index out of range (" + std::to_string(raw_.normals.size()) + " normals): normals ignored");
      raw_.corner_normal.clear();
    }
    if (raw_.corner_normal.empty()) raw_.normals.clear();
    else if (malformed_normals_ > 0)
      raw_.repairs.push_back(std::to_string(malformed_normals_) + " malformed vn lines: those normals count as invalid");
    // Materials: the library files, then one texture per used material.
    if (!raw_.face_material.empty()) {
      for (const std::string& lib : mtllibs_) read_mtllib(lib);
      std::map<std::string, int> texture_cache;
      raw_.textures.resize(material_names_.size());
      raw_.fallback_colors.assign(material_names_.size(), Vec3f(0.8f, 0.8f, 0.8f));
      for (std::size_t m = 0; m < material_names_.size(); ++m) {
        const Material* mat = nullptr;
        for (const Material& cand : materials_)
          if (cand.name == material_names_[m]) mat = &cand;
        if (!mat) continue;
        raw_.fallback_colors[m] = mat->kd;
        if (mat->texture_file.empty()) continue;
        const fs::path tp = local_file(mat->texture_file, "map_Kd");
        std::error_code ec;
        if (tp.empty() || !fs::is_regular_file(tp, ec)) {
          raw_.repairs.push_back("texture '" + excerpt(mat->texture_file) + "' not found: material '" + excerpt(mat->name) +
                                 "' uses its constant colour");
          continue;
        }
        if (!options_.load_textures) {
          raw_.textures[m].source = tp.string();
          continue;
        }
        auto cached = texture_cache.find(tp.string());
        if (cached != texture_cache.end()) {
          raw_.textures[m] = raw_.textures[cached->second];
          continue;
        }
        try {
          note_file_read(tp.string());
          raw_.textures[m] = read_image(tp.string());
          texture_cache.emplace(tp.string(), static_cast<int>(m));
        } catch (const InputError& e) {
          raw_.repairs.push_back("texture unreadable (" + std::string(e.what()) + "): material '" + excerpt(mat->name) +
                                 "' uses its constant colour");
        }
      }
    }
  }

  const FileData& file_;
  const LoadOptions& options_;
  fs::path folder_;
  RawMesh raw_;
  long long line_ = 0;
  std::vector<Vec3f> vertex_colors_;
  std::vector<char> vertex_has_color_;
  long long colored_ = 0;
  std::vector<long long> corners_, uv_corners_, normal_corners_;
  long long max_vertex_ref_ = -1, max_uv_ref_ = -1, max_normal_ref_ = -1;
  long long malformed_normals_ = 0;
  bool bad_normal_ref_ = false, normals_started_ = false;
  int current_material_ = -1;
  bool any_material_ = false;
  std::vector<std::string> material_names_;
  std::map<std::string, int> material_by_name_;
  std::vector<std::string> mtllibs_;
  std::vector<Material> materials_;
};

} // namespace

RawMesh read_obj(const FileData& file, const LoadOptions& options) { return ObjReader(file, options).read(); }

} // namespace quadparam::detail
