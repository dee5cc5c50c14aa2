// M_H0 of §4.1: "one step of subdivision leads to a quadrilateral base mesh with a predominant
// number of regular vertices", vertices on the input (§4.2: "the vertices of M_B lie on the input
// mesh"); data along tagged edges follows the constraint curves by arc length (§5 "Resampling").
#include "quadparam/domain/base_mesh.h"

#include "internal/subdivision.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <limits>
#include <map>

namespace quadparam {

namespace {

std::uint64_t key(int a, int b) {
  return (static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b));
}

// Closest point on triangle (Ericson, Real-Time Collision Detection 5.1.5), squared distance.
double point_triangle_d2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return ap.squaredNorm();
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return bp.squaredNorm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return (p - (a + ab * (d1 / (d1 - d3)))).squaredNorm();
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return cp.squaredNorm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return (p - (a + ac * (d2 / (d2 - d6)))).squaredNorm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return (p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))))).squaredNorm();
  const double denom = 1.0 / (va + vb + vc);
  return (p - (a + ab * (vb * denom) + ac * (vc * denom))).squaredNorm();
}

} // namespace

BaseMesh build_base_mesh(const TriangleMesh& mesh, const SurfaceQuery& surface, const CoarseMesh& coarse,
                         const Quadrangulation& quads, const std::vector<int>& triangle_region,
                         const BaseMeshOptions& options) {
  BaseMesh out;
  const internal::CatmullClarkStep step(quads.mesh);
  out.mesh = step.refined();
  PolyMesh& m = out.mesh;
  std::map<std::uint64_t, int> arc_of;
  for (int e = 0; e < static_cast<int>(coarse.edges.size()); ++e) arc_of[key(coarse.edges[e][0], coarse.edges[e][1])] = e;
  const auto& origin = step.vertex_origin();
  const auto& cedges = step.coarse_edges();
  // which refined vertex is the child of each coarse vertex / coarse edge
  std::vector<int> vertex_child(quads.mesh.n_vertices(), -1), edge_child(cedges.size(), -1);
  for (int v = 0; v < m.n_vertices(); ++v) {
    if (origin[v][0] == 2) vertex_child[origin[v][1]] = v;
    if (origin[v][0] == 1) edge_child[origin[v][1]] = v;
  }
  // place vertices
  std::vector<std::uint8_t> project(m.n_vertices(), 0);
  for (int v = 0; v < m.n_vertices(); ++v) {
    const int kind = origin[v][0], idx = origin[v][1];
    if (kind == 2) {
      if (options.exact_corners || coarse.vertex_tagged[idx]) m.positions[v] = quads.mesh.positions[idx];
      else project[v] = 1;
    } else if (kind == 1) {
      const auto it = arc_of.find(key(cedges[idx][0], cedges[idx][1]));
      if (it == arc_of.end() || (!options.exact_corners && !coarse.edge_sharp[it->second])) {
        project[v] = 1;
        continue;
      }
      const auto& path = coarse.edge_paths[it->second];
      double total = 0;
      for (std::size_t k = 0; k + 1 < path.size(); ++k)
        total += (mesh.positions[path[k + 1]] - mesh.positions[path[k]]).norm();
      double acc = 0;
      Vec3 mid = mesh.positions[path.front()];
      for (std::size_t k = 0; k + 1 < path.size(); ++k) {
        const double len = (mesh.positions[path[k + 1]] - mesh.positions[path[k]]).norm();
        if (acc + len >= 0.5 * total) {
          const double t = len > 0 ? (0.5 * total - acc) / len : 0.0;
          mid = (1 - t) * mesh.positions[path[k]] + t * mesh.positions[path[k + 1]];
          break;
        }
        acc += len;
      }
      m.positions[v] = mid;
    } else {
      project[v] = 1;
    }
  }
  if (options.project) {
    tbb::parallel_for(0, m.n_vertices(), [&](int v) {
      if (!project[v]) return;
      const ClosestPoint cp = surface.closest_point(m.positions[v]);
      if (cp.found()) m.positions[v] = cp.point;
    });
  }
  // tangential relaxation (Jacobi passes, per-vertex writes: deterministic at any thread count)
  if (options.relaxation_passes > 0 && options.project) {
    const int nv = m.n_vertices();
    std::vector<std::vector<int>> nbr(nv);
    std::map<std::uint64_t, int> edge_faces;
    for (int f = 0; f < m.n_faces(); ++f) {
      const auto fv = m.face(f);
      for (std::size_t i = 0; i < fv.size(); ++i) {
        const int a = fv[i], b = fv[(i + 1) % fv.size()];
        ++edge_faces[key(a, b)];
        nbr[a].push_back(b);
      }
    }
    std::vector<std::uint8_t> fixed(nv, 0);
    for (const auto& [k, n] : edge_faces)
      if (n != 2) fixed[static_cast<int>(k >> 32)] = fixed[static_cast<int>(k & 0xffffffffu)] = 1;
    for (const auto& e : m.sharp_edges) fixed[e[0]] = fixed[e[1]] = 1;
    for (int v : m.sharp_vertices) fixed[v] = 1;
    for (int v = 0; v < nv; ++v) {
      const int kind = origin[v][0], idx = origin[v][1];
      if (kind == 2 && coarse.vertex_tagged[idx]) fixed[v] = 1;
      std::sort(nbr[v].begin(), nbr[v].end());
      nbr[v].erase(std::unique(nbr[v].begin(), nbr[v].end()), nbr[v].end());
    }
    std::vector<Vec3> next(nv);
    for (int pass = 0; pass < options.relaxation_passes; ++pass) {
      tbb::parallel_for(0, nv, [&](int v) {
        next[v] = m.positions[v];
        if (fixed[v] || nbr[v].empty()) return;
        Vec3 mean = Vec3::Zero();
        for (int w : nbr[v]) mean += m.positions[w];
        mean /= static_cast<double>(nbr[v].size());
        const ClosestPoint cp = surface.closest_point(0.5 * (m.positions[v] + mean));
        if (cp.found()) next[v] = cp.point;
      });
      m.positions.swap(next);
    }
  }
  std::map<std::uint64_t, int> cedge_index;
  for (int k = 0; k < static_cast<int>(cedges.size()); ++k) cedge_index[key(cedges[k][0], cedges[k][1])] = k;
  // constraint curves: every sharp coarse edge splits into two sharp M_H0 edges at its middle
  for (int e = 0; e < static_cast<int>(coarse.edges.size()); ++e) {
    if (!coarse.edge_sharp[e]) continue;
    const auto& path = coarse.edge_paths[e];
    const auto cit = cedge_index.find(key(coarse.edges[e][0], coarse.edges[e][1]));
    if (cit == cedge_index.end()) continue;
    const int ce = cit->second;
    const int vm = edge_child[ce];
    const int v0 = vertex_child[coarse.edges[e][0]], v1 = vertex_child[coarse.edges[e][1]];
    double total = 0;
    for (std::size_t k = 0; k + 1 < path.size(); ++k)
      total += (mesh.positions[path[k + 1]] - mesh.positions[path[k]]).norm();
    ConstraintCurve first, second;
    first.ends = {v0, vm};
    second.ends = {vm, v1};
    double acc = 0;
    bool in_second = false;
    first.points.push_back(mesh.positions[path.front()]);
    for (std::size_t k = 0; k + 1 < path.size(); ++k) {
      const double len = (mesh.positions[path[k + 1]] - mesh.positions[path[k]]).norm();
      if (!in_second && acc + len >= 0.5 * total) {
        first.points.push_back(m.positions[vm]);
        second.points.push_back(m.positions[vm]);
        in_second = true;
      }
      acc += len;
      (in_second ? second : first).points.push_back(mesh.positions[path[k + 1]]);
    }
    if (!in_second) {
      first.points.push_back(m.positions[vm]);
      second.points.push_back(m.positions[vm]);
      second.points.push_back(mesh.positions[path.back()]);
    }
    // drop a duplicated point where the middle fell on a path vertex
    for (ConstraintCurve* c : {&first, &second}) {
      auto& p = c->points;
      p.erase(std::unique(p.begin(), p.end(), [](const Vec3& a, const Vec3& b) { return (a - b).squaredNorm() == 0; }),
              p.end());
      if (p.size() < 2) p = {m.positions[c->ends[0]], m.positions[c->ends[1]]};
    }
    out.curves.push_back(std::move(first));
    out.curves.push_back(std::move(second));
  }
  // faces -> coarse faces
  const auto& fparent = step.face_parent();
  out.face_coarse_face.resize(m.n_faces());
  for (int f = 0; f < m.n_faces(); ++f) out.face_coarse_face[f] = quads.face_parent[fparent[f]];
  // input triangles -> nearest M_H0 face of their region
  std::vector<std::vector<int>> region_faces(coarse.mesh.n_faces());
  for (int f = 0; f < m.n_faces(); ++f) region_faces[out.face_coarse_face[f]].push_back(f);
  out.triangle_base_face.assign(mesh.triangles.size(), -1);
  tbb::parallel_for(std::size_t(0), mesh.triangles.size(), [&](std::size_t t) {
    const auto& tri = mesh.triangles[t];
    const Vec3 c = (mesh.positions[tri[0]] + mesh.positions[tri[1]] + mesh.positions[tri[2]]) / 3.0;
    double best = std::numeric_limits<double>::infinity();
    int best_f = -1;
    for (int f : region_faces[triangle_region[t]]) {
      const auto fv = m.face(f);
      const double d = std::min(point_triangle_d2(c, m.positions[fv[0]], m.positions[fv[1]], m.positions[fv[2]]),
                                point_triangle_d2(c, m.positions[fv[0]], m.positions[fv[2]], m.positions[fv[3]]));
      if (d < best) {
        best = d;
        best_f = f;
      }
    }
    out.triangle_base_face[t] = best_f;
  });
  return out;
}

} // namespace quadparam
