// OFF reader (bounded, our own): [ST][C][N]OFF headers, optional counts on the keyword line,
// '#' comments, per-vertex normals (skipped), colours (C: 3 or 4 values, 0..1 floats or 0..255
// integers) and texture coordinates (ST), polygon faces with optional trailing face colours.
// Not from the paper: it feeds the input mesh of §3.
// Rules: the vertex and face counts are checked against the bytes left (every vertex needs at
// least 6 bytes, every face 8) before anything is reserved; negative and out-of-range indices are
// rejected; faces with fewer than 3 corners are dropped and counted. Binary OFF is not supported.
#include "raw_mesh.h"

#include <algorithm>

namespace quadparam::detail {
namespace {

//! Token scanner over the whole text that knows about lines and '#' comments.
class OffScanner {
public:
  OffScanner(const std::string& path, std::string_view text) : path_(path), text_(text) {}

  //! Next token on any line; false at the end of the text.
  bool next(std::string_view& tok) {
    skip_space(true);
    return token(tok);
  }
  //! Next token on the current line only.
  bool next_on_line(std::string_view& tok) {
    skip_space(false);
    if (pos_ < text_.size() && (text_[pos_] == '\n' || text_[pos_] == '\r')) return false;
    return token(tok);
  }
  void skip_line() {
    while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
  }
  //! All remaining tokens of the current line.
  std::vector<std::string_view> rest_of_line() {
    std::vector<std::string_view> out;
    std::string_view tok;
    while (next_on_line(tok)) out.push_back(tok);
    return out;
  }
  std::size_t remaining() const { return text_.size() - pos_; }
  long long line() const { return line_; }

private:
  void skip_space(bool cross_lines) {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '#') {
        while (pos_ < text_.size() && text_[pos_] != '\n' && text_[pos_] != '\r') ++pos_;
      } else if (c == '\n' || c == '\r') {
        if (!cross_lines) return;
        if (c == '\n') ++line_;
        ++pos_;
      } else if (is_space(c)) {
        ++pos_;
      } else {
        return;
      }
    }
  }
  bool token(std::string_view& tok) {
    if (pos_ >= text_.size()) return false;
    const std::size_t start = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_]) && text_[pos_] != '#') ++pos_;
    tok = text_.substr(start, pos_ - start);
    return !tok.empty();
  }

  const std::string& path_;
  std::string_view text_;
  std::size_t pos_ = 0;
  long long line_ = 1;
};

} // namespace

RawMesh read_off(const FileData& file, const LoadOptions& /*options*/) {
  OffScanner sc(file.path, file.bytes);
  auto fail = [&](const std::string& problem) -> void {
    throw InputError(file.path, "line " + std::to_string(sc.line()) + ": " + problem);
  };
  std::string_view kw;
  if (!sc.next(kw)) throw InputError(file.path, "empty OFF file");
  std::string key(kw);
  const bool ends_off = key.size() >= 3 && key.compare(key.size() - 3, 3, "OFF") == 0;
  if (!ends_off) throw InputError(file.path, "not an OFF file (header '" + excerpt(kw) + "')");
  std::string prefix = key.substr(0, key.size() - 3);
  bool has_st = false, has_c = false, has_n = false;
  if (prefix.rfind("ST", 0) == 0) {
    has_st = true;
    prefix.erase(0, 2);
  }
  if (!prefix.empty() && prefix[0] == 'C') {
    has_c = true;
    prefix.erase(0, 1);
  }
  if (!prefix.empty() && prefix[0] == 'N') {
    has_n = true;
    prefix.erase(0, 1);
  }
  if (!prefix.empty()) throw InputError(file.path, "unsupported OFF variant '" + excerpt(kw) + "'");

  long long counts[3] = {0, 0, 0};
  for (int k = 0; k < 3; ++k) {
    std::string_view tok;
    if (k == 2) {
      // The edge count is optional and must be on the counts line.
      if (!sc.next_on_line(tok)) break;
    } else if (!sc.next(tok)) {
      fail("missing vertex/face counts");
    }
    if (k == 0 && tok == "BINARY") throw InputError(file.path, "binary OFF is not supported");
    if (!parse_int(tok, counts[k]) || counts[k] < 0) fail("bad count '" + excerpt(tok) + "'");
  }
  sc.skip_line();
  const long long nv = counts[0], nf = counts[1];
  if (nv == 0) throw InputError(file.path, "no vertices");
  const long long rem = static_cast<long long>(sc.remaining());
  if (nv > max_elements || nf > max_elements || 6 * nv + 8 * nf > rem + 2)
    throw InputError(file.path, "header claims " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                                    " faces, more than the file holds");

  RawMesh raw;
  raw.positions.resize(static_cast<std::size_t>(nv));
  const bool line_based = has_c || has_n || has_st;
  if (has_c) raw.colors.resize(static_cast<std::size_t>(nv));
  if (has_st) raw.uvs.resize(static_cast<std::size_t>(nv));
  float max_color = 0;
  for (long long i = 0; i < nv; ++i) {
    double xyz[3];
    for (int k = 0; k < 3; ++k) {
      std::string_view tok;
      if (!sc.next(tok)) throw InputError(file.path, "file is truncated (in the vertex list)");
      if (!parse_double(tok, xyz[k])) fail("bad vertex coordinate '" + excerpt(tok) + "'");
    }
    raw.positions[static_cast<std::size_t>(i)] = Vec3(xyz[0], xyz[1], xyz[2]);
    if (!line_based) continue;
    std::vector<std::string_view> rest = sc.rest_of_line();
    std::vector<double> v;
    for (std::string_view t : rest) {
      double d;
      if (!parse_double(t, d)) fail("bad vertex value '" + excerpt(t) + "'");
      v.push_back(d);
    }
    std::size_t at = has_n ? 3 : 0;
    const std::size_t st_count = has_st ? 2 : 0;
    if (v.size() < at + st_count) fail("vertex line has too few values");
    const std::size_t n_color = v.size() - at - st_count;
    if (has_c) {
      if (n_color >= 3) {
        Vec3f c(static_cast<float>(v[at]), static_cast<float>(v[at + 1]), static_cast<float>(v[at + 2]));
        for (int k = 0; k < 3; ++k)
          if (!std::isfinite(c[k])) c[k] = 0;
        max_color = std::max(max_color, c.maxCoeff());
        raw.colors[static_cast<std::size_t>(i)] = c;
      }
      at += n_color;
    }
    if (has_st) raw.uvs[static_cast<std::size_t>(i)] = Vec2f(static_cast<float>(v[at]), static_cast<float>(1.0 - v[at + 1]));
  }
  if (has_c) {
    if (max_color > 1.0f)
      for (Vec3f& c : raw.colors) c /= 255.0f;
    for (Vec3f& c : raw.colors) c = c.cwiseMax(0.0f).cwiseMin(1.0f);
  }

  raw.face_offsets.reserve(static_cast<std::size_t>(nf) + 1);
  std::vector<int> corners;
  for (long long f = 0; f < nf; ++f) {
    std::string_view tok;
    if (!sc.next(tok)) throw InputError(file.path, "file is truncated (in the face list)");
    long long n;
    if (!parse_int(tok, n) || n < 0) fail("bad face vertex count '" + excerpt(tok) + "'");
    if (n > static_cast<long long>(sc.remaining())) throw InputError(file.path, "file is truncated (in the face list)");
    ++raw.stored_faces;
    corners.clear();
    for (long long k = 0; k < n; ++k) {
      if (!sc.next(tok)) throw InputError(file.path, "file is truncated (in the face list)");
      long long idx;
      if (!parse_int(tok, idx)) fail("bad vertex index '" + excerpt(tok) + "'");
      if (idx < 0 || idx >= nv) fail("vertex index " + std::to_string(idx) + " is out of range (" + std::to_string(nv) + " vertices)");
      corners.push_back(static_cast<int>(idx));
    }
    sc.skip_line(); // face colour
    if (corners.size() < 3) {
      ++raw.dropped_small_faces;
      continue;
    }
    raw.corner_vertex.insert(raw.corner_vertex.end(), corners.begin(), corners.end());
    raw.face_offsets.push_back(static_cast<int>(raw.corner_vertex.size()));
  }
  if (has_st) raw.corner_uv = raw.corner_vertex;
  if (raw.dropped_small_faces > 0)
    raw.repairs.push_back("dropped " + std::to_string(raw.dropped_small_faces) + " faces with fewer than 3 vertices");
  return raw;
}

} // namespace quadparam::detail
