// The diagonal of each finest quad as written (§6, output; diagonals.h). Boier-Martin, Rushmeier &
// Jin, SGP 2004 fit the hierarchy as a subdivision surface (§4.2) and leave its control meshes'
// triangulation to the renderer; the level files here are read as polygons fan-split from their
// first corner, so the first corner decides which diagonal a reader splits along.
#include "hierarchy/diagonals.h"

#include "internal/edge_key.h"
#include "internal/flip_rule.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <stdexcept>

namespace quadparam::hierarchy_detail {

std::vector<std::uint8_t> choose_fan_starts(const SurfaceQuery& surface, const std::vector<Vec3>& face_normals,
                                            const PolyMesh& m) {
  std::vector<std::uint8_t> start(m.n_faces(), 0);
  const double min_area = internal::degenerate_area(m.positions);
  tbb::parallel_for(tbb::blocked_range<int>(0, m.n_faces(), 512), [&](const tbb::blocked_range<int>& r) {
    for (int f = r.begin(); f != r.end(); ++f) {
      const auto fv = m.face(f);
      if (fv.size() != 4) continue;
      const std::array<Vec3, 4> p{m.positions[fv[0]], m.positions[fv[1]], m.positions[fv[2]], m.positions[fv[3]]};
      // the fan from corner s: (s, s+1, s+2), (s, s+2, s+3)
      auto tri = [&](int s, int k) {
        return std::array<Vec3, 3>{p[s], p[(s + k + 1) % 4], p[(s + k + 2) % 4]};
      };
      std::array<int, 2> against{0, 0};
      for (int s = 0; s < 2; ++s)
        for (int k = 0; k < 2; ++k) {
          const auto t = tri(s, k);
          against[s] += internal::triangle_against_input(t[0], t[1], t[2], surface, face_normals, min_area) == 1;
        }
      if (against[1] < against[0]) start[f] = 1;
    }
  });
  // A diagonal that is an edge of the mesh (the two faces of an interior valence-2 vertex share it)
  // or another face's diagonal would give an edge of more than two triangles: such a face keeps
  // corner 0 (as subdivided).
  if (std::find(start.begin(), start.end(), std::uint8_t{1}) == start.end()) return start;
  std::vector<std::uint64_t> keys;
  keys.reserve(m.face_vertices.size());
  for (int f = 0; f < m.n_faces(); ++f) {
    const auto fv = m.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) keys.push_back(internal::edge_key(fv[i], fv[(i + 1) % fv.size()]));
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  auto diagonal = [&](int f) {
    const auto fv = m.face(f);
    return start[f] ? internal::edge_key(fv[1], fv[3]) : internal::edge_key(fv[0], fv[2]);
  };
  for (int f = 0; f < m.n_faces(); ++f)
    if (m.face_size(f) == 4) keys.push_back(diagonal(f));
  std::sort(keys.begin(), keys.end());
  for (int f = 0; f < m.n_faces(); ++f) {
    if (!start[f]) continue;
    const auto range = std::equal_range(keys.begin(), keys.end(), diagonal(f));
    if (range.second - range.first > 1) start[f] = 0;
  }
  return start;
}

void apply_fan_starts(PolyMesh& m, const std::vector<std::uint8_t>& start) {
  if (start.empty()) return;
  if (static_cast<int>(start.size()) != m.n_faces()) throw std::invalid_argument("apply_fan_starts: one entry per face");
  for (int f = 0; f < m.n_faces(); ++f) {
    const int s = start[f];
    if (s == 0) continue;
    const int n = m.face_size(f);
    if (s >= n) throw std::invalid_argument("apply_fan_starts: start beyond the face's corners");
    auto first = m.face_vertices.begin() + m.face_offsets[f];
    std::rotate(first, first + s, first + n);
  }
}

} // namespace quadparam::hierarchy_detail
