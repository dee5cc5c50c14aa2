// PLY reader (bounded, our own): ascii, binary_little_endian and binary_big_endian; vertex x/y/z of
// any scalar type, per-vertex colour (red/green/blue[/alpha] as uchar, ushort or float), per-vertex
// normals (nx/ny/nz or normal_x/normal_y/normal_z, any scalar type, values taken as they are: only
// their direction matters), per-vertex texture coordinates (s/t, u/v, texture_u/texture_v) or
// per-face "texcoord" lists with a "comment TextureFile" image, face lists (vertex_indices /
// vertex_index). Other elements are skipped.
// Not from the paper: it feeds the input mesh of §3 and the colour sources baked in §6.
// Rules: every element count is checked against the bytes left in the file before anything is
// reserved; negative and out-of-range indices are rejected; faces with fewer than 3 corners are
// dropped and counted.
#include "raw_mesh.h"

#include "quadparam/mesh/image_io.h"

#include <algorithm>
#include <bit>
#include <cstring>
#include <filesystem>

namespace quadparam::detail {
namespace {

namespace fs = std::filesystem;

enum class PlyType { i8, u8, i16, u16, i32, u32, f32, f64 };

int type_size(PlyType t) {
  switch (t) {
  case PlyType::i8:
  case PlyType::u8: return 1;
  case PlyType::i16:
  case PlyType::u16: return 2;
  case PlyType::i32:
  case PlyType::u32:
  case PlyType::f32: return 4;
  case PlyType::f64: return 8;
  }
  return 1;
}

bool parse_type(std::string_view s, PlyType& t) {
  if (s == "char" || s == "int8") t = PlyType::i8;
  else if (s == "uchar" || s == "uint8") t = PlyType::u8;
  else if (s == "short" || s == "int16") t = PlyType::i16;
  else if (s == "ushort" || s == "uint16") t = PlyType::u16;
  else if (s == "int" || s == "int32") t = PlyType::i32;
  else if (s == "uint" || s == "uint32") t = PlyType::u32;
  else if (s == "float" || s == "float32") t = PlyType::f32;
  else if (s == "double" || s == "float64") t = PlyType::f64;
  else return false;
  return true;
}

bool is_integer(PlyType t) { return t != PlyType::f32 && t != PlyType::f64; }

// The values an integer property of type t can hold in a binary file; an ascii file must stay inside
// them too, so that a list count or index never exceeds what the header's type allows.
bool in_integer_range(PlyType t, double v) {
  switch (t) {
  case PlyType::i8: return v >= -128.0 && v <= 127.0;
  case PlyType::u8: return v >= 0.0 && v <= 255.0;
  case PlyType::i16: return v >= -32768.0 && v <= 32767.0;
  case PlyType::u16: return v >= 0.0 && v <= 65535.0;
  case PlyType::i32: return v >= -2147483648.0 && v <= 2147483647.0;
  case PlyType::u32: return v >= 0.0 && v <= 4294967295.0;
  case PlyType::f32:
  case PlyType::f64: return true;
  }
  return false;
}

struct PlyProperty {
  std::string name;
  bool is_list = false;
  PlyType count_type = PlyType::u8;
  PlyType type = PlyType::f32;
};

struct PlyElement {
  std::string name;
  long long count = 0;
  std::vector<PlyProperty> props;
  //! Bytes per element when no property is a list (binary), else 0.
  long long fixed_size() const {
    long long s = 0;
    for (const PlyProperty& p : props) {
      if (p.is_list) return 0;
      s += type_size(p.type);
    }
    return s;
  }
};

enum class PlyFormat { ascii, binary_le, binary_be };

//! Binary cursor with bounds checks.
class BinaryCursor {
public:
  BinaryCursor(const std::string& path, std::string_view data, bool big_endian)
      : path_(path), data_(data), swap_(big_endian != (std::endian::native == std::endian::big)) {}
  std::size_t remaining() const { return data_.size() - pos_; }
  void need(std::size_t n, const char* what) const {
    if (n > remaining()) throw InputError(path_, std::string("file is truncated (in ") + what + ")");
  }
  //! Reads one value as double (integers exactly up to 2^53).
  double read(PlyType t, const char* what) {
    const int n = type_size(t);
    need(static_cast<std::size_t>(n), what);
    unsigned char b[8];
    std::memcpy(b, data_.data() + pos_, static_cast<std::size_t>(n));
    pos_ += static_cast<std::size_t>(n);
    if (swap_) std::reverse(b, b + n);
    switch (t) {
    case PlyType::i8: { std::int8_t v; std::memcpy(&v, b, 1); return v; }
    case PlyType::u8: return b[0];
    case PlyType::i16: { std::int16_t v; std::memcpy(&v, b, 2); return v; }
    case PlyType::u16: { std::uint16_t v; std::memcpy(&v, b, 2); return v; }
    case PlyType::i32: { std::int32_t v; std::memcpy(&v, b, 4); return v; }
    case PlyType::u32: { std::uint32_t v; std::memcpy(&v, b, 4); return v; }
    case PlyType::f32: { float v; std::memcpy(&v, b, 4); return v; }
    case PlyType::f64: { double v; std::memcpy(&v, b, 8); return v; }
    }
    return 0;
  }
  void skip(std::size_t n, const char* what) {
    need(n, what);
    pos_ += n;
  }
  bool swapped() const { return swap_; }
  const char* here() const { return data_.data() + pos_; }

private:
  const std::string& path_;
  std::string_view data_;
  std::size_t pos_ = 0;
  bool swap_;
};

//! Ascii cursor over whitespace-separated numbers.
class AsciiCursor {
public:
  AsciiCursor(const std::string& path, std::string_view data) : path_(path), data_(data) {}
  std::size_t remaining() const { return data_.size() - pos_; }
  double read(PlyType t, const char* what) {
    while (pos_ < data_.size() && is_space(data_[pos_])) ++pos_;
    if (pos_ >= data_.size()) throw InputError(path_, std::string("file is truncated (in ") + what + ")");
    const std::size_t start = pos_;
    while (pos_ < data_.size() && !is_space(data_[pos_])) ++pos_;
    const std::string_view tok = data_.substr(start, pos_ - start);
    double v;
    if (!parse_double(tok, v)) throw InputError(path_, std::string("bad number '") + excerpt(tok) + "' in " + what);
    if (is_integer(t) && (v != std::floor(v) || !std::isfinite(v)))
      throw InputError(path_, std::string("non-integer value '") + excerpt(tok) + "' for an integer property in " + what);
    if (!in_integer_range(t, v))
      throw InputError(path_, std::string("value '") + excerpt(tok) + "' is out of range for its integer type in " + what);
    return v;
  }

private:
  const std::string& path_;
  std::string_view data_;
  std::size_t pos_ = 0;
};

int find_prop(const PlyElement& e, std::initializer_list<const char*> names) {
  for (const char* n : names)
    for (std::size_t i = 0; i < e.props.size(); ++i)
      if (!e.props[i].is_list && e.props[i].name == n) return static_cast<int>(i);
  return -1;
}

int find_list(const PlyElement& e, std::initializer_list<const char*> names) {
  for (const char* n : names)
    for (std::size_t i = 0; i < e.props.size(); ++i)
      if (e.props[i].is_list && e.props[i].name == n) return static_cast<int>(i);
  return -1;
}

class PlyReader {
public:
  PlyReader(const FileData& file, const LoadOptions& options) : file_(file), options_(options) {}

  RawMesh read() {
    parse_header();
    const std::string_view body = std::string_view(file_.bytes).substr(body_start_);
    if (format_ == PlyFormat::ascii) {
      AsciiCursor cur(file_.path, body);
      read_body(cur);
    } else {
      BinaryCursor cur(file_.path, body, format_ == PlyFormat::binary_be);
      read_body(cur);
    }
    finish();
    return std::move(raw_);
  }

private:
  [[noreturn]] void fail(const std::string& problem) const { throw InputError(file_.path, problem); }

  void parse_header() {
    const std::string_view text(file_.bytes);
    if (text.substr(0, 3) != "ply" || (text.size() > 3 && text[3] != '\n' && text[3] != '\r'))
      fail("not a PLY file (missing 'ply' magic)");
    LineReader lines(text);
    std::string_view line;
    lines.next(line);
    bool have_format = false, have_end = false;
    while (lines.next(line)) {
      if (lines.line_number() > 100000) break;
      Tokens tk(line);
      std::string_view kw;
      if (!tk.next(kw)) continue;
      if (kw == "format") {
        std::string_view f;
        tk.next(f);
        if (f == "ascii") format_ = PlyFormat::ascii;
        else if (f == "binary_little_endian") format_ = PlyFormat::binary_le;
        else if (f == "binary_big_endian") format_ = PlyFormat::binary_be;
        else fail("unknown PLY format '" + excerpt(f) + "'");
        have_format = true;
      } else if (kw == "element") {
        std::string_view name, count;
        if (!tk.next(name) || !tk.next(count)) fail("malformed element line in the header");
        long long n;
        if (!parse_int(count, n) || n < 0) fail("bad element count '" + excerpt(count) + "'");
        if (n > max_elements) fail("element '" + excerpt(name) + "' claims " + std::to_string(n) + " entries (too many)");
        elements_.push_back({std::string(name), n, {}});
      } else if (kw == "property") {
        if (elements_.empty()) fail("property before any element in the header");
        std::string_view t1, t2, t3, name;
        if (!tk.next(t1)) fail("malformed property line in the header");
        PlyProperty p;
        if (t1 == "list") {
          if (!tk.next(t2) || !tk.next(t3) || !tk.next(name)) fail("malformed list property in the header");
          if (!parse_type(t2, p.count_type) || !parse_type(t3, p.type)) fail("unknown property type in '" + excerpt(line) + "'");
          if (!is_integer(p.count_type)) fail("list count type must be an integer type");
          p.is_list = true;
        } else {
          if (!tk.next(name)) fail("malformed property line in the header");
          if (!parse_type(t1, p.type)) fail("unknown property type '" + excerpt(t1) + "'");
        }
        p.name = std::string(name);
        elements_.back().props.push_back(p);
      } else if (kw == "comment" || kw == "obj_info") {
        std::string_view w;
        if (tk.next(w) && (w == "TextureFile" || w == "texturefile")) texture_files_.emplace_back(tk.rest());
      } else if (kw == "end_header") {
        have_end = true;
        break;
      } else {
        fail("unknown header line '" + excerpt(line) + "'");
      }
    }
    if (!have_end) fail("PLY header has no end_header");
    if (!have_format) fail("PLY header has no format line");
    body_start_ = lines.position();
  }

  //! Rejects a count that cannot fit in the bytes left (before reserving anything).
  template <class Cursor>
  void check_count(const PlyElement& e, const Cursor& cur) const {
    const long long rem = static_cast<long long>(cur.remaining());
    long long min_bytes_each;
    if (format_ == PlyFormat::ascii) {
      min_bytes_each = 2 * static_cast<long long>(std::max<std::size_t>(1, e.props.size()));
      if (e.count > 0 && e.count * min_bytes_each > rem + 1) goto too_many;
      return;
    }
    min_bytes_each = 0;
    for (const PlyProperty& p : e.props) min_bytes_each += p.is_list ? type_size(p.count_type) : type_size(p.type);
    if (e.count > 0 && min_bytes_each > 0 && e.count > rem / min_bytes_each) goto too_many;
    return;
  too_many:
    fail("element '" + excerpt(e.name) + "' claims " + std::to_string(e.count) + " entries, more than the file holds");
  }

  template <class Cursor>
  void read_body(Cursor& cur) {
    for (const PlyElement& e : elements_) {
      check_count(e, cur);
      if (e.name == "vertex") read_vertices(e, cur);
      else if (e.name == "face") read_faces(e, cur);
      else skip_element(e, cur);
    }
  }

  template <class Cursor>
  void skip_element(const PlyElement& e, Cursor& cur) {
    if (e.props.empty()) return; // nothing stored
    if constexpr (std::is_same_v<Cursor, BinaryCursor>) {
      if (const long long s = e.fixed_size(); s > 0) {
        cur.skip(static_cast<std::size_t>(s) * static_cast<std::size_t>(e.count), "an unused element");
        return;
      }
    }
    for (long long i = 0; i < e.count; ++i)
      for (const PlyProperty& p : e.props) {
        if (!p.is_list) {
          cur.read(p.type, "an unused element");
          continue;
        }
        const double n = cur.read(p.count_type, "an unused element");
        if (n < 0) fail("negative list count in element '" + excerpt(e.name) + "'");
        for (long long k = 0; k < static_cast<long long>(n); ++k) cur.read(p.type, "an unused element");
      }
  }

  template <class Cursor>
  void read_vertices(const PlyElement& e, Cursor& cur) {
    if (have_vertices_) fail("more than one vertex element");
    have_vertices_ = true;
    const int ix = find_prop(e, {"x"}), iy = find_prop(e, {"y"}), iz = find_prop(e, {"z"});
    if (ix < 0 || iy < 0 || iz < 0) fail("vertex element has no x, y, z properties");
    const int ir = find_prop(e, {"red", "r", "diffuse_red"}), ig = find_prop(e, {"green", "g", "diffuse_green"}),
              ib = find_prop(e, {"blue", "b", "diffuse_blue"});
    const bool colored = ir >= 0 && ig >= 0 && ib >= 0;
    const int iu = find_prop(e, {"s", "u", "texture_u", "texture_s"}), iv = find_prop(e, {"t", "v", "texture_v", "texture_t"});
    const bool textured = iu >= 0 && iv >= 0;
    const int inx = find_prop(e, {"nx", "normal_x"}), iny = find_prop(e, {"ny", "normal_y"}),
              inz = find_prop(e, {"nz", "normal_z"});
    const bool has_normals = inx >= 0 && iny >= 0 && inz >= 0;
    raw_.positions.resize(static_cast<std::size_t>(e.count));
    if (colored) raw_.colors.resize(static_cast<std::size_t>(e.count));
    if (has_normals) raw_.normals.resize(static_cast<std::size_t>(e.count));
    if (textured) raw_.uvs.resize(static_cast<std::size_t>(e.count));
    std::vector<double> vals(e.props.size());
    float color_scale = 1.0f;
    if (colored) {
      const PlyType ct = e.props[static_cast<std::size_t>(ir)].type;
      color_scale = ct == PlyType::u8 || ct == PlyType::i8 ? 1.0f / 255.0f : ct == PlyType::u16 || ct == PlyType::i16 ? 1.0f / 65535.0f : 1.0f;
    }
    float max_float_color = 0;
    for (long long i = 0; i < e.count; ++i) {
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        const PlyProperty& p = e.props[k];
        if (!p.is_list) {
          vals[k] = cur.read(p.type, "the vertex element");
          continue;
        }
        const double n = cur.read(p.count_type, "the vertex element");
        if (n < 0) fail("negative list count in the vertex element");
        for (long long q = 0; q < static_cast<long long>(n); ++q) cur.read(p.type, "the vertex element");
      }
      raw_.positions[static_cast<std::size_t>(i)] = Vec3(vals[ix], vals[iy], vals[iz]);
      if (colored) {
        Vec3f c(static_cast<float>(vals[ir]), static_cast<float>(vals[ig]), static_cast<float>(vals[ib]));
        c *= color_scale;
        max_float_color = std::max(max_float_color, c.maxCoeff());
        raw_.colors[static_cast<std::size_t>(i)] = c;
      }
      if (has_normals)
        raw_.normals[static_cast<std::size_t>(i)] =
            Vec3f(static_cast<float>(vals[inx]), static_cast<float>(vals[iny]), static_cast<float>(vals[inz]));
      if (textured) raw_.uvs[static_cast<std::size_t>(i)] = Vec2f(static_cast<float>(vals[iu]), static_cast<float>(1.0 - vals[iv]));
    }
    if (colored) {
      if (color_scale == 1.0f && max_float_color > 1.0f)
        for (Vec3f& c : raw_.colors) c /= 255.0f; // float colours written as 0..255
      for (Vec3f& c : raw_.colors) {
        for (int k = 0; k < 3; ++k)
          if (!std::isfinite(c[k])) c[k] = 0;
        c = c.cwiseMax(0.0f).cwiseMin(1.0f);
      }
    }
    vertex_uvs_ = textured;
  }

  template <class Cursor>
  void read_faces(const PlyElement& e, Cursor& cur) {
    if (have_faces_) fail("more than one face element");
    have_faces_ = true;
    int il = find_list(e, {"vertex_indices", "vertex_index"});
    if (il < 0)
      for (std::size_t k = 0; k < e.props.size() && il < 0; ++k)
        if (e.props[k].is_list && e.props[k].name != "texcoord") il = static_cast<int>(k);
    if (il < 0) fail("face element has no vertex_indices list");
    const int it = find_list(e, {"texcoord"});
    raw_.face_offsets.reserve(static_cast<std::size_t>(e.count) + 1);
    if constexpr (std::is_same_v<Cursor, BinaryCursor>) {
      // the common layout of scanners and exporters: one uchar-counted list of 32-bit indices in the
      // machine's byte order, read in place
      const PlyProperty& p = e.props[static_cast<std::size_t>(il)];
      if (e.props.size() == 1 && !cur.swapped() && p.count_type == PlyType::u8 &&
          (p.type == PlyType::i32 || p.type == PlyType::u32)) {
        read_index_lists(e.count, p.type == PlyType::i32, cur);
        return;
      }
    }
    std::vector<long long> corners;
    std::vector<Vec2f> tex;
    for (long long f = 0; f < e.count; ++f) {
      ++raw_.stored_faces;
      corners.clear();
      tex.clear();
      for (std::size_t k = 0; k < e.props.size(); ++k) {
        const PlyProperty& p = e.props[k];
        if (!p.is_list) {
          cur.read(p.type, "the face element");
          continue;
        }
        const double nd = cur.read(p.count_type, "the face element");
        if (nd < 0) fail("face " + std::to_string(f) + " has a negative vertex count");
        const long long n = static_cast<long long>(nd);
        for (long long q = 0; q < n; ++q) {
          const double v = cur.read(p.type, "the face element");
          if (static_cast<int>(k) == il) {
            if (!is_integer(p.type) && v != std::floor(v)) fail("face " + std::to_string(f) + " has a non-integer vertex index");
            if (v < 0) fail("face " + std::to_string(f) + " has a negative vertex index");
            if (v > static_cast<double>(max_elements)) fail("face " + std::to_string(f) + " has an out-of-range vertex index");
            corners.push_back(static_cast<long long>(v));
          } else if (static_cast<int>(k) == it) {
            if (q % 2 == 0) tex.emplace_back(static_cast<float>(v), 0.f);
            else tex.back().y() = static_cast<float>(1.0 - v);
          }
        }
      }
      if (corners.size() < 3) {
        ++raw_.dropped_small_faces;
        continue;
      }
      for (long long c : corners) {
        max_ref_ = std::max(max_ref_, c);
        raw_.corner_vertex.push_back(static_cast<int>(c));
      }
      if (it >= 0) {
        if (raw_.corner_uv.size() + corners.size() != raw_.corner_vertex.size()) raw_.corner_uv.resize(raw_.corner_vertex.size() - corners.size(), -1);
        if (tex.size() == corners.size()) {
          for (const Vec2f& t : tex) {
            raw_.corner_uv.push_back(static_cast<int>(face_uvs_.size()));
            face_uvs_.push_back(t);
          }
        } else {
          raw_.corner_uv.insert(raw_.corner_uv.end(), corners.size(), -1);
        }
      }
      raw_.face_offsets.push_back(static_cast<int>(raw_.corner_vertex.size()));
    }
    face_texcoords_ = it >= 0;
  }

  //! read_faces() for a face element of one uchar-counted list of int / uint indices, stored in the
  //! machine's byte order: the same checks, messages and result as the general loop.
  void read_index_lists(long long count, bool is_signed, BinaryCursor& cur) {
    // check_count() bounded count by the bytes left; every face takes at least one byte
    raw_.corner_vertex.reserve(static_cast<std::size_t>(std::min<long long>(3 * count, static_cast<long long>(cur.remaining() / 4))));
    for (long long f = 0; f < count; ++f) {
      ++raw_.stored_faces;
      cur.need(1, "the face element");
      const unsigned n = static_cast<unsigned char>(*cur.here());
      cur.skip(1, "the face element");
      cur.need(4 * static_cast<std::size_t>(n), "the face element");
      const char* data = cur.here();
      if (n < 3) {
        // the general loop's checks on the indices of a dropped face
        for (unsigned q = 0; q < n; ++q) check_index(data + 4 * q, is_signed, f);
        cur.skip(4 * static_cast<std::size_t>(n), "the face element");
        ++raw_.dropped_small_faces;
        continue;
      }
      for (unsigned q = 0; q < n; ++q) {
        const long long c = check_index(data + 4 * q, is_signed, f);
        max_ref_ = std::max(max_ref_, c);
        raw_.corner_vertex.push_back(static_cast<int>(c));
      }
      cur.skip(4 * static_cast<std::size_t>(n), "the face element");
      raw_.face_offsets.push_back(static_cast<int>(raw_.corner_vertex.size()));
    }
  }
  long long check_index(const char* p, bool is_signed, long long f) const {
    long long v;
    if (is_signed) {
      std::int32_t x;
      std::memcpy(&x, p, 4);
      v = x;
    } else {
      std::uint32_t x;
      std::memcpy(&x, p, 4);
      v = x;
    }
    if (v < 0) fail("face " + std::to_string(f) + " has a negative vertex index");
    if (v > max_elements) fail("face " + std::to_string(f) + " has an out-of-range vertex index");
    return v;
  }

  void finish() {
    if (!have_vertices_ || raw_.positions.empty()) fail("no vertices");
    if (max_ref_ >= static_cast<long long>(raw_.positions.size()))
      fail("face vertex index " + std::to_string(max_ref_) + " is out of range (" + std::to_string(raw_.positions.size()) +
           " vertices)");
    if (raw_.dropped_small_faces > 0)
      raw_.repairs.push_back("dropped " + std::to_string(raw_.dropped_small_faces) + " faces with fewer than 3 vertices");
    if (!raw_.normals.empty()) raw_.corner_normal = raw_.corner_vertex; // one normal per vertex
    if (face_texcoords_) {
      raw_.uvs = std::move(face_uvs_);
    } else if (vertex_uvs_) {
      raw_.corner_uv = raw_.corner_vertex; // uv pool aligned with vertices
    } else {
      raw_.uvs.clear();
    }
    if (!raw_.corner_uv.empty() && !texture_files_.empty()) {
      // One material: the first TextureFile, read from the input's folder only.
      raw_.face_material.assign(static_cast<std::size_t>(raw_.n_faces()), 0);
      raw_.textures.resize(1);
      raw_.fallback_colors.assign(1, Vec3f(0.8f, 0.8f, 0.8f));
      std::string name = texture_files_.front();
      std::replace(name.begin(), name.end(), '\\', '/');
      const fs::path folder = fs::path(file_.path).parent_path();
      fs::path tp = is_contained_relative_path(name) ? folder / name : folder / fs::path(name).filename();
      std::error_code ec;
      if (!fs::is_regular_file(tp, ec)) {
        raw_.repairs.push_back("texture '" + excerpt(name) + "' not found: ignored");
      } else if (!options_.load_textures) {
        raw_.textures[0].source = tp.string();
      } else {
        try {
          note_file_read(tp.string());
          raw_.textures[0] = read_image(tp.string());
        } catch (const InputError& e) {
          raw_.repairs.push_back("texture unreadable (" + std::string(e.what()) + "): ignored");
        }
      }
    }
  }

  const FileData& file_;
  const LoadOptions& options_;
  PlyFormat format_ = PlyFormat::ascii;
  std::vector<PlyElement> elements_;
  std::vector<std::string> texture_files_;
  std::size_t body_start_ = 0;
  RawMesh raw_;
  bool have_vertices_ = false, have_faces_ = false, vertex_uvs_ = false, face_texcoords_ = false;
  std::vector<Vec2f> face_uvs_;
  long long max_ref_ = -1;
};

} // namespace

RawMesh read_ply(const FileData& file, const LoadOptions& options) { return PlyReader(file, options).read(); }

} // namespace quadparam::detail
