// STL reader (bounded, our own): binary (80-byte header, uint32 count, 50 bytes per facet) and
// ascii (solid / facet / outer loop / vertex / endloop / endfacet / endsolid). STL stores three
// separate vertices per facet; welding (validate.h) makes the surface. Not from the paper: it feeds
// the input mesh of §3.
// Rules: a binary file is recognised by its size (84 + 50 n bytes, even when the header starts
// with "solid"); a binary count that disagrees with the size is rejected before anything is
// reserved; ascii facets must close (endloop) and have at least 3 vertices.
#include "raw_mesh.h"

#include <cstring>

namespace quadparam::detail {
namespace {

std::uint32_t le32(const char* p) {
  std::uint32_t v = 0;
  for (int k = 3; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(p[k]);
  return v;
}

float lef32(const char* p) {
  const std::uint32_t u = le32(p);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

bool starts_with_solid(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size() && is_space(s[i])) ++i;
  return s.substr(i, 5) == "solid";
}

RawMesh read_binary(const FileData& file) {
  const std::string& b = file.bytes;
  if (b.size() < 84) throw InputError(file.path, "file is truncated (binary STL header)");
  const std::uint64_t n = le32(b.data() + 80);
  const std::uint64_t available = (b.size() - 84) / 50;
  if (n > available)
    throw InputError(file.path, "header claims " + std::to_string(n) + " facets, the file holds " + std::to_string(available));
  if (n == 0) throw InputError(file.path, "no faces");
  RawMesh raw;
  raw.positions.resize(3 * n);
  raw.corner_vertex.resize(3 * n);
  raw.face_offsets.resize(n + 1);
  for (std::uint64_t f = 0; f < n; ++f) {
    const char* p = b.data() + 84 + 50 * f + 12; // skip the normal
    for (int k = 0; k < 3; ++k)
      raw.positions[3 * f + k] = Vec3(lef32(p + 12 * k), lef32(p + 12 * k + 4), lef32(p + 12 * k + 8));
    for (int k = 0; k < 3; ++k) raw.corner_vertex[3 * f + k] = static_cast<int>(3 * f + k);
    raw.face_offsets[f + 1] = static_cast<int>(3 * (f + 1));
  }
  raw.stored_faces = static_cast<long long>(n);
  return raw;
}

RawMesh read_ascii(const FileData& file) {
  RawMesh raw;
  LineReader lines(file.bytes);
  std::string_view line;
  bool in_loop = false, ended = false, in_solid = false;
  std::vector<Vec3> loop;
  auto fail = [&](const std::string& problem) {
    throw InputError(file.path, "line " + std::to_string(lines.line_number()) + ": " + problem);
  };
  while (lines.next(line)) {
    Tokens tk(line);
    std::string_view kw;
    if (!tk.next(kw)) continue;
    if (kw == "solid") {
      in_solid = true;
      ended = false;
    } else if (kw == "endsolid") {
      if (in_loop) fail("endsolid inside a facet");
      ended = true;
      in_solid = false;
    } else if (kw == "facet") {
      if (!in_solid) fail("facet outside solid");
    } else if (kw == "outer") {
      if (in_loop) fail("nested outer loop");
      in_loop = true;
      loop.clear();
    } else if (kw == "vertex") {
      if (!in_loop) fail("vertex outside a loop");
      double v[3];
      for (double& x : v) {
        std::string_view tok;
        if (!tk.next(tok) || !parse_double(tok, x)) fail("bad vertex coordinate");
      }
      if (loop.size() > 1000000) fail("facet with too many vertices");
      loop.emplace_back(v[0], v[1], v[2]);
    } else if (kw == "endloop") {
      if (!in_loop) fail("endloop without outer loop");
      in_loop = false;
      ++raw.stored_faces;
      if (loop.size() < 3) {
        ++raw.dropped_small_faces;
        continue;
      }
      if (raw.positions.size() + loop.size() > static_cast<std::size_t>(max_elements)) fail("too many vertices");
      for (const Vec3& p : loop) {
        raw.corner_vertex.push_back(static_cast<int>(raw.positions.size()));
        raw.positions.push_back(p);
      }
      raw.face_offsets.push_back(static_cast<int>(raw.corner_vertex.size()));
    } else if (kw == "endfacet") {
      if (in_loop) fail("endfacet inside a loop");
    } else {
      fail("unexpected keyword '" + excerpt(kw) + "'");
    }
  }
  if (in_loop || !ended) throw InputError(file.path, "file is truncated (no endsolid)");
  if (raw.dropped_small_faces > 0)
    raw.repairs.push_back("dropped " + std::to_string(raw.dropped_small_faces) + " facets with fewer than 3 vertices");
  if (raw.positions.empty()) throw InputError(file.path, "no vertices");
  return raw;
}

} // namespace

RawMesh read_stl(const FileData& file, const LoadOptions& /*options*/) {
  const std::string& b = file.bytes;
  const bool size_matches_binary = b.size() >= 84 && (b.size() - 84) % 50 == 0 && le32(b.data() + 80) == (b.size() - 84) / 50;
  if (size_matches_binary || !starts_with_solid(b)) return read_binary(file);
  return read_ascii(file);
}

} // namespace quadparam::detail
