#pragma once
// Private to the mesh phase: the mesh as a reader found it in the file (before triangulation,
// welding and repair), the readers, and small parsing helpers shared by the text readers.
// Every reader is bounded by the real size of its input: element counts claimed by a header are
// checked against the bytes left before anything is reserved for them.
#include "quadparam/mesh/load.h"

#include <charconv>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace quadparam::detail {

//! A polygon mesh as stored in a file.
struct RawMesh {
  std::vector<Vec3> positions;      //!< file vertices, in file order
  std::vector<Vec3f> colors;        //!< empty or one per file vertex (sRGB [0,1])
  std::vector<Vec2f> uvs;           //!< texture coordinate pool, glTF convention (v down)
  std::vector<int> face_offsets{0}; //!< CSR offsets into corner_vertex, one more than faces
  std::vector<int> corner_vertex;   //!< file vertex index of each face corner (validated)
  std::vector<int> corner_uv;       //!< uv index per corner, -1 none; empty when the file has no uvs
  //! Shading normal pool, as stored (not normalized, may hold zero or non-finite vectors): OBJ vn,
  //! or one per file vertex (PLY nx/ny/nz, glTF NORMAL already under the node transform).
  std::vector<Vec3f> normals;
  //! Normal index per corner, -1 none; empty when the file has no normals. triangulate() (load.cpp)
  //! turns these into one normal per file vertex (angle-weighted mean over its corners).
  std::vector<int> corner_normal;
  std::vector<int> face_material;   //!< material per face, -1 none; empty when there are no materials
  std::vector<Image> textures;      //!< per material: colour texture (may be empty)
  std::vector<Vec3f> fallback_colors; //!< per material: constant colour (sRGB)
  long long stored_faces = 0;       //!< faces as stored in the file, including dropped ones
  long long dropped_small_faces = 0; //!< stored faces with fewer than 3 corners (dropped)
  std::vector<std::string> repairs; //!< reader-level repairs and notes

  int n_faces() const { return static_cast<int>(face_offsets.size()) - 1; }
};

//! The file content and its name, for messages.
struct FileData {
  std::string path;
  std::string bytes;
};

//! Reads a whole regular file (rejecting directories, missing files, empty files and files above
//! max_bytes).
FileData read_file(const std::string& path, std::uint64_t max_bytes);

//! Records a file the current load_mesh() call reads (mesh, material, buffers, textures), so that
//! the caller can protect every input file from being overwritten. read_file() records by itself.
void note_file_read(const std::string& path);

RawMesh read_obj(const FileData& file, const LoadOptions& options);
RawMesh read_ply(const FileData& file, const LoadOptions& options);
RawMesh read_off(const FileData& file, const LoadOptions& options);
RawMesh read_stl(const FileData& file, const LoadOptions& options);
RawMesh read_gltf(const FileData& file, const LoadOptions& options, bool binary);

//! Largest element count any reader accepts (indices are int).
constexpr long long max_elements = 0x7fffffffLL - 1;

//! Splits text into lines without copying ('\n', '\r\n' or '\r' endings).
class LineReader {
public:
  explicit LineReader(std::string_view text) : text_(text) {}
  //! Next line (without its ending); false at the end.
  bool next(std::string_view& line) {
    if (pos_ >= text_.size()) return false;
    const std::size_t start = pos_;
    std::size_t end = start;
    while (end < text_.size() && text_[end] != '\n' && text_[end] != '\r') ++end;
    line = text_.substr(start, end - start);
    pos_ = end;
    if (pos_ < text_.size()) {
      if (text_[pos_] == '\r' && pos_ + 1 < text_.size() && text_[pos_ + 1] == '\n') ++pos_;
      ++pos_;
    }
    ++line_number_;
    return true;
  }
  long long line_number() const { return line_number_; }
  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return text_.size() - pos_; }

private:
  std::string_view text_;
  std::size_t pos_ = 0;
  long long line_number_ = 0;
};

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\v' || c == '\f' || c == '\r' || c == '\n'; }

//! Whitespace tokens of one line.
class Tokens {
public:
  explicit Tokens(std::string_view s) : s_(s) {}
  bool next(std::string_view& tok) {
    while (pos_ < s_.size() && is_space(s_[pos_])) ++pos_;
    if (pos_ >= s_.size()) return false;
    const std::size_t start = pos_;
    while (pos_ < s_.size() && !is_space(s_[pos_])) ++pos_;
    tok = s_.substr(start, pos_ - start);
    return true;
  }
  std::string_view rest() {
    while (pos_ < s_.size() && is_space(s_[pos_])) ++pos_;
    std::string_view r = s_.substr(pos_);
    while (!r.empty() && is_space(r.back())) r.remove_suffix(1);
    return r;
  }

private:
  std::string_view s_;
  std::size_t pos_ = 0;
};

//! Parses a whole token as a double (accepts "nan"/"inf": validation rejects those values later).
inline bool parse_double(std::string_view tok, double& value) {
  if (!tok.empty() && tok[0] == '+') tok.remove_prefix(1);
  const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), value);
  return r.ec == std::errc() && r.ptr == tok.data() + tok.size() && !tok.empty();
}

//! Parses a whole token as a 64-bit integer.
inline bool parse_int(std::string_view tok, long long& value) {
  if (!tok.empty() && tok[0] == '+') tok.remove_prefix(1);
  const auto r = std::from_chars(tok.data(), tok.data() + tok.size(), value);
  return r.ec == std::errc() && r.ptr == tok.data() + tok.size() && !tok.empty();
}

//! Printable, bounded excerpt of a token for messages.
std::string excerpt(std::string_view s);

//! Whether a (relative) reference stays inside the input's folder: not absolute, no drive letter or
//! URI scheme, no ".." component.
bool is_contained_relative_path(std::string_view p);

} // namespace quadparam::detail
