// Interior vertices of valence 2 in M_H0 (see valence_two.h): the two quads around such a vertex
// become one, the quad spanned by their other corners.
#include "quadparam/domain/valence_two.h"

#include "internal/edge_key.h"
#include "quadparam/domain/quadrangulation.h"

#include <algorithm>
#include <array>
#include <map>
#include <vector>

namespace quadparam {

namespace {

Vec3 quad_normal(const std::vector<Vec3>& p, const std::array<int, 4>& q) {
  return (p[q[2]] - p[q[0]]).cross(p[q[3]] - p[q[1]]);
}

// The quad (a, f1, b, f2) replacing q1 and q2: every corner turns the way of the two quads'
// summed normal, and its shape number is below the worse of theirs.
bool merge_improves(const std::vector<Vec3>& p, const std::array<int, 4>& q1, const std::array<int, 4>& q2,
                    const std::array<int, 4>& merged) {
  const Vec3 n = quad_normal(p, q1) + quad_normal(p, q2);
  if (!(n.squaredNorm() > 0)) return false;
  for (int k = 0; k < 4; ++k) {
    const Vec3& c = p[merged[k]];
    const Vec3 corner = (p[merged[(k + 1) % 4]] - c).cross(p[merged[(k + 3) % 4]] - c);
    if (!(corner.dot(n) > 0)) return false;
  }
  auto shape = [&](const std::array<int, 4>& q) { return quad_shape_number(p[q[0]], p[q[1]], p[q[2]], p[q[3]]); };
  return shape(merged) < std::max(shape(q1), shape(q2));
}

} // namespace

int remove_valence_two_vertices(BaseMesh& base, const ValenceTwoOptions& options) {
  if (!options.enabled) return 0;
  PolyMesh& m = base.mesh;
  if (!m.is_all_quads()) return 0;
  const int nv = m.n_vertices(), nf = m.n_faces();
  std::vector<std::array<int, 4>> quads(nf);
  for (int f = 0; f < nf; ++f) {
    const auto fv = m.face(f);
    quads[f] = {fv[0], fv[1], fv[2], fv[3]};
  }
  std::vector<std::vector<int>> vertex_faces(nv);
  std::map<std::uint64_t, int> edge_count;
  for (int f = 0; f < nf; ++f)
    for (int k = 0; k < 4; ++k) {
      vertex_faces[quads[f][k]].push_back(f);
      ++edge_count[internal::edge_key(quads[f][k], quads[f][(k + 1) % 4])];
    }
  std::vector<std::uint8_t> fixed(nv, 0);
  for (const auto& [k, n] : edge_count)
    if (n != 2) fixed[static_cast<int>(k >> 32)] = fixed[static_cast<int>(k & 0xffffffffu)] = 1;
  for (const auto& e : m.sharp_edges) fixed[e[0]] = fixed[e[1]] = 1;
  for (int v : m.sharp_vertices) fixed[v] = 1;
  std::vector<std::uint8_t> face_alive(nf, 1), vertex_alive(nv, 1);
  std::vector<int> merged_into(nf);
  for (int f = 0; f < nf; ++f) merged_into[f] = f;
  auto rotate_to = [](std::array<int, 4>& q, int v) {
    while (q[0] != v) std::rotate(q.begin(), q.begin() + 1, q.end());
  };
  int removed = 0;
  std::vector<int> work;
  for (int v = 0; v < nv; ++v) work.push_back(v);
  while (!work.empty()) {
    std::vector<int> next;
    for (int v : work) {
      if (!vertex_alive[v] || fixed[v]) continue;
      auto& vf = vertex_faces[v];
      vf.erase(std::remove_if(vf.begin(), vf.end(), [&](int f) { return !face_alive[f]; }), vf.end());
      if (vf.size() != 2) continue;
      std::array<int, 4> q1 = quads[vf[0]], q2 = quads[vf[1]];
      if (std::count(q1.begin(), q1.end(), v) != 1 || std::count(q2.begin(), q2.end(), v) != 1) continue;
      rotate_to(q1, v);
      rotate_to(q2, v);
      const int a = q1[1], f1 = q1[2], b = q1[3];
      if (q2[1] != b || q2[3] != a) continue; // not the two sides of one vertex
      const int f2 = q2[2];
      if (f1 == f2 || a == b || f1 == a || f1 == b || f2 == a || f2 == b) continue;
      // only where the merged quad is better than the worse of the two and folds nowhere: a
      // reflex corner at v would make it a bow-tie
      if (!merge_improves(m.positions, q1, q2, {a, f1, b, f2})) continue;
      const int keep = vf[0], drop = vf[1];
      quads[keep] = {a, f1, b, f2};
      face_alive[drop] = 0;
      merged_into[drop] = keep;
      vertex_alive[v] = 0;
      vertex_faces[f2].push_back(keep);
      ++removed;
      next.push_back(a);
      next.push_back(b);
    }
    std::sort(next.begin(), next.end());
    next.erase(std::unique(next.begin(), next.end()), next.end());
    work.swap(next);
  }
  if (removed == 0) return 0;
  // renumber
  std::vector<int> vmap(nv, -1), fmap(nf, -1);
  PolyMesh out;
  for (int v = 0; v < nv; ++v)
    if (vertex_alive[v]) {
      vmap[v] = static_cast<int>(out.positions.size());
      out.positions.push_back(m.positions[v]);
    }
  std::vector<int> face_coarse;
  for (int f = 0; f < nf; ++f)
    if (face_alive[f]) {
      fmap[f] = out.n_faces();
      out.add_face({vmap[quads[f][0]], vmap[quads[f][1]], vmap[quads[f][2]], vmap[quads[f][3]]});
      if (f < static_cast<int>(base.face_coarse_face.size())) face_coarse.push_back(base.face_coarse_face[f]);
    }
  for (auto e : m.sharp_edges) out.sharp_edges.push_back({vmap[e[0]], vmap[e[1]]});
  for (int v : m.sharp_vertices) out.sharp_vertices.push_back(vmap[v]);
  for (auto& c : base.curves) c.ends = {vmap[c.ends[0]], vmap[c.ends[1]]};
  for (int& t : base.triangle_base_face)
    if (t >= 0 && t < nf) {
      int f = t;
      while (!face_alive[f]) f = merged_into[f];
      t = fmap[f];
    }
  if (base.face_coarse_face.size() == static_cast<std::size_t>(nf)) base.face_coarse_face = std::move(face_coarse);
  m = std::move(out);
  return removed;
}

} // namespace quadparam
