// M_H0 of §4.1: "one step of subdivision leads to a quadrilateral base mesh with a predominant
// number of regular vertices", vertices on the input (§4.2: "the vertices of M_B lie on the input
// mesh"); data along tagged edges follows the constraint curves by arc length (§5 "Resampling").
// Added here: a repair of faces that the placement folds or collapses (closest points across a
// feature edge or on another sheet of the surface), and an evening out of the quads' shapes, see
// repair_and_even_out().
#include "quadparam/domain/base_mesh.h"

#include "internal/edge_key.h"
#include "internal/input_path.h"
#include "internal/subdivision.h"
#include "internal/triangle_geometry.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <optional>

namespace quadparam {

namespace {

using internal::edge_key;

using internal::closest_on_triangle;
using internal::point_triangle_d2;

// Closest points on the input for the repair of folded faces (repair_and_even_out below): unrestricted, or
// restricted to the regions of the vertex's own faces. A face of M_H0 covers part of one region
// (one face of M_B), so its vertices lie on that region or on its border; the unrestricted closest
// point can lie on another region -- across a feature edge next to a thin polygon, or on a nearby
// part of the surface (a thin limb, a fold) -- and then the quads around the vertex fold onto a
// line. The restricted query falls back to the triangles of the allowed regions, one by one.
class RegionProjector {
public:
  RegionProjector(const TriangleMesh& mesh, const SurfaceQuery& surface,
                  const std::vector<int>& triangle_region, int n_regions, const PolyMesh& base,
                  const std::vector<int>& face_region)
      : mesh_(mesh), surface_(surface), triangle_region_(triangle_region) {
    region_triangles_.resize(n_regions);
    for (int t = 0; t < static_cast<int>(triangle_region.size()); ++t) {
      const int r = triangle_region[t];
      if (r >= 0 && r < n_regions) region_triangles_[r].push_back(t);
    }
    allowed_.resize(base.n_vertices());
    for (int f = 0; f < base.n_faces(); ++f)
      for (int v : base.face(f)) allowed_[v].push_back(face_region[f]);
    for (auto& a : allowed_) {
      std::sort(a.begin(), a.end());
      a.erase(std::unique(a.begin(), a.end()), a.end());
    }
  }

  //! Closest point to p on the input (p itself if the input has none).
  Vec3 closest(const Vec3& p) const {
    const ClosestPoint cp = surface_.closest_point_near(p);
    return cp.found() ? cp.point : p;
  }
  //! Closest point to p on the regions around vertex v (p itself if the input has none).
  Vec3 project(int v, const Vec3& p) const {
    const ClosestPoint cp = surface_.closest_point_near(p);
    const auto& allowed = allowed_[v];
    if (allowed.empty()) return cp.found() ? cp.point : p;
    if (cp.found() && std::binary_search(allowed.begin(), allowed.end(), triangle_region_[cp.triangle]))
      return cp.point;
    double best = std::numeric_limits<double>::infinity();
    Vec3 out = cp.found() ? cp.point : p;
    for (int r : allowed)
      for (int t : region_triangles_[r]) {
        const auto& tri = mesh_.triangles[t];
        const Vec3 q =
            closest_on_triangle(p, mesh_.positions[tri[0]], mesh_.positions[tri[1]], mesh_.positions[tri[2]]);
        const double d = (q - p).squaredNorm();
        if (d < best) { // ties: the lowest region, then triangle index (deterministic)
          best = d;
          out = q;
        }
      }
    return out;
  }

  //! The closest point to p on the input when it lies on the regions around vertex v.
  std::optional<Vec3> project_if_allowed(int v, const Vec3& p) const {
    const ClosestPoint cp = surface_.closest_point_near(p);
    if (!cp.found()) return std::nullopt;
    const auto& allowed = allowed_[v];
    if (!allowed.empty() && !std::binary_search(allowed.begin(), allowed.end(), triangle_region_[cp.triangle]))
      return std::nullopt;
    return cp.point;
  }

private:
  const TriangleMesh& mesh_;
  const SurfaceQuery& surface_;
  const std::vector<int>& triangle_region_;
  std::vector<std::vector<int>> region_triangles_;
  std::vector<std::vector<int>> allowed_;
};

// Shape number of a quad (DESIGN.md) with orientation: a corner whose edges turn the wrong way
// about the reference normal n (folded over) counts as degenerate (1e6).
double oriented_quad_shape(const Vec3* p, const Vec3& n) {
  double sum = 0;
  for (int i = 0; i < 4; ++i) {
    const Vec3 a = p[(i + 1) % 4] - p[i], b = p[(i + 3) % 4] - p[i];
    const double cross = a.cross(b).dot(n);
    sum += cross > 1e-300 ? std::min(1e6, (a.squaredNorm() + b.squaredNorm()) / (2 * cross)) : 1e6;
  }
  return 0.25 * sum;
}

// Last steps of the placement (§4.1 asks for vertices on the input and a quad mesh that the
// resampling of §4.2 can start from), first the repair: faces that came out folded or nearly
// degenerate (oriented shape number above options.untangle_shape) get their free vertices moved to
// the best of a few positions on the input: where they are, the projection of the mean of their neighbours, of the
// halfway point, of their subdivided position, or of the exact placement (a corner on its input
// vertex, a border's edge point at the border's middle, a face point at its corners' mean), onto
// the whole input or only the vertex's regions. Face points first, then untagged corners (each
// an independent set: no two in one face, so they move in parallel), then edge points in index
// order; a move must lower the worst shape number of the faces around the vertex. Only where no
// position on the input removes a fold or a collapse and the subdivided position does, a face
// point keeps that position, off the input by less than its face's size. Then the evening out
// (options.shape_passes): face points and edge points move where the shape numbers of their faces
// drop, edge points on region borders along the border.
void repair_and_even_out(PolyMesh& m, const std::vector<std::array<int, 2>>& origin, const CoarseMesh& coarse,
              const std::vector<std::uint8_t>& quad_tagged, const std::vector<int>& face_coarse_face, const RegionProjector& projector,
              const std::vector<Vec3>& subdivided, const std::vector<Vec3>& exact,
              const std::vector<const std::vector<int>*>& border_path, const TriangleMesh& mesh,
              const BaseMeshOptions& options) {
  const int nv = m.n_vertices(), nf = m.n_faces();
  // orientation of every face: the normal of its diagonals as subdivided, unless that points
  // against the normal (Newell's) of its coarse polygon, the region's side of the surface
  std::vector<Vec3> coarse_normal(coarse.mesh.n_faces(), Vec3::Zero());
  for (int c = 0; c < coarse.mesh.n_faces(); ++c) {
    const Vec3 n = internal::newell_normal(coarse.mesh.positions, coarse.mesh.face(c));
    if (n.norm() > 0) coarse_normal[c] = n.normalized();
  }
  std::vector<Vec3> face_normal(nf);
  std::vector<std::vector<int>> vertex_faces(nv), nbr(nv);
  for (int f = 0; f < nf; ++f) {
    const auto fv = m.face(f);
    const Vec3 d = (subdivided[fv[2]] - subdivided[fv[0]]).cross(subdivided[fv[3]] - subdivided[fv[1]]);
    // the face's own normal where it agrees with its coarse polygon's (curved regions), else the
    // polygon's
    face_normal[f] = coarse_normal[face_coarse_face[f]];
    if (d.norm() > 0 && (face_normal[f].squaredNorm() == 0 || d.dot(face_normal[f]) > 0))
      face_normal[f] = d.normalized();
    for (int i = 0; i < 4; ++i) {
      vertex_faces[fv[i]].push_back(f);
      nbr[fv[i]].push_back(fv[(i + 1) % 4]);
      nbr[fv[(i + 1) % 4]].push_back(fv[i]);
    }
  }
  for (auto& n : nbr) {
    std::sort(n.begin(), n.end());
    n.erase(std::unique(n.begin(), n.end()), n.end());
  }
  // vertices that stay: tagged corners, sharp edges' points (arc-length middles), boundaries
  std::vector<std::uint8_t> fixed(nv, 0);
  std::map<std::uint64_t, int> edge_faces;
  for (int f = 0; f < nf; ++f) {
    const auto fv = m.face(f);
    for (int i = 0; i < 4; ++i) ++edge_faces[edge_key(fv[i], fv[(i + 1) % 4])];
  }
  for (const auto& [k, n] : edge_faces)
    if (n != 2) fixed[static_cast<int>(k >> 32)] = fixed[static_cast<int>(k & 0xffffffffu)] = 1;
  for (const auto& e : m.sharp_edges) fixed[e[0]] = fixed[e[1]] = 1;
  for (int v : m.sharp_vertices) fixed[v] = 1;
  for (int v = 0; v < nv; ++v)
    if (origin[v][0] == 2 && (options.exact_corners || quad_tagged[origin[v][1]])) fixed[v] = 1;
  auto shape = [&](int f, int v, const Vec3& p) {
    const auto fv = m.face(f);
    Vec3 q[4];
    for (int i = 0; i < 4; ++i) q[i] = fv[i] == v ? p : m.positions[fv[i]];
    return oriented_quad_shape(q, face_normal[f]);
  };
  auto worst_around = [&](int v, const Vec3& p) {
    double w = 0;
    for (int f : vertex_faces[v]) w = std::max(w, shape(f, v, p));
    return w;
  };
  const double limit = options.untangle_shape;
  const double degenerate = 100; // a corner nearly flat or folded over
  auto improve = [&](int v) {
    const Vec3 cur = m.positions[v];
    double best = worst_around(v, cur);
    if (best <= limit) return;
    Vec3 mean = Vec3::Zero();
    for (int w : nbr[v]) mean += m.positions[w];
    mean /= static_cast<double>(std::max<std::size_t>(nbr[v].size(), 1));
    const Vec3 half = 0.5 * (cur + mean);
    const Vec3 cands[8] = {projector.closest(mean),          projector.closest(half),
                           projector.closest(subdivided[v]), projector.closest(exact[v]),
                           projector.project(v, mean),       projector.project(v, half),
                           projector.project(v, subdivided[v]), projector.project(v, exact[v])};
    Vec3 pick = cur;
    for (const Vec3& c : cands) {
      const double w = worst_around(v, c);
      if (w < best) {
        best = w;
        pick = c;
      }
    }
    if (best > degenerate && origin[v][0] == 0 && worst_around(v, subdivided[v]) <= degenerate)
      pick = subdivided[v];
    m.positions[v] = pick;
  };
  for (int round = 0; round < 4 && limit > 0; ++round) {
    std::vector<std::uint8_t> on_bad(nv, 0);
    bool any = false;
    for (int f = 0; f < nf; ++f) {
      const auto fv = m.face(f);
      const Vec3 q[4] = {m.positions[fv[0]], m.positions[fv[1]], m.positions[fv[2]], m.positions[fv[3]]};
      if (oriented_quad_shape(q, face_normal[f]) > limit)
        for (int v : fv)
          if (!fixed[v]) on_bad[v] = any = 1;
    }
    if (!any) break;
    for (const int kind : {0, 2})
      tbb::parallel_for(0, nv, [&](int v) {
        if (on_bad[v] && origin[v][0] == kind) improve(v);
      });
    for (int v = 0; v < nv; ++v)
      if (on_bad[v] && origin[v][0] == 1) improve(v);
  }
  // Evening out: a free vertex searches its tangent plane for a place that lowers the sum of the
  // oriented shape numbers of its faces (eight directions, the step halving from a quarter of its
  // mean edge); the step is kept when that sum drops at its closest input point, which must lie on
  // the vertex's regions (a border's edge point: at its closest point on the border's path), within
  // options.shape_reach mean edges of where the vertex started.
  // even_out(v): v's best place (its own if nothing is better); reads the other vertices only
  auto even_out = [&](int v) -> Vec3 {
    if (fixed[v] || nbr[v].empty() || vertex_faces[v].empty()) return m.positions[v];
    // corners (where three or more regions meet, often a tip of the shape) stay; an edge point on
    // a region border slides along the border's input path, so the regions keep their borders
    if (origin[v][0] == 2) return m.positions[v];
    const std::vector<int>* path = border_path[v];
    auto place = [&](const Vec3& p) -> std::optional<Vec3> {
      if (!path) return projector.project_if_allowed(v, p);
      Vec3 best_q = mesh.positions[path->front()];
      double best_d = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k + 1 < path->size(); ++k) {
        const Vec3& a = mesh.positions[(*path)[k]];
        const Vec3 d = mesh.positions[(*path)[k + 1]] - a;
        const double dd = d.squaredNorm();
        const double t = dd > 0 ? std::clamp((p - a).dot(d) / dd, 0.0, 1.0) : 0.0;
        const Vec3 q = a + t * d;
        if ((q - p).squaredNorm() < best_d) {
          best_d = (q - p).squaredNorm();
          best_q = q;
        }
      }
      return best_q;
    };
    auto energy = [&](const Vec3& p) {
      double e = 0;
      for (int f : vertex_faces[v]) e += shape(f, v, p);
      return e;
    };
    Vec3 n = Vec3::Zero();
    for (int f : vertex_faces[v]) n += face_normal[f];
    if (!(n.norm() > 0)) return m.positions[v];
    n.normalize();
    Vec3 t1, t2;
    internal::tangent_frame(n, t1, t2);
    double len = 0;
    for (int w : nbr[v]) len += (m.positions[w] - m.positions[v]).norm();
    len /= static_cast<double>(nbr[v].size());
    const Vec3 start = m.positions[v];
    Vec3 cur = start;
    double e_cur = energy(cur);
    if (!(e_cur < 1e5)) return start; // folded or degenerate: the repair above decides
    double h = 0.25 * len;
    for (int it = 0; it < 8 && h > 1e-3 * len; ++it) {
      Vec3 best = cur;
      double e_best = e_cur;
      for (int k = 0; k < 8; ++k) {
        const double a = k * (std::numbers::pi / 4);
        const Vec3 c = cur + h * (std::cos(a) * t1 + std::sin(a) * t2);
        const double e = energy(c);
        if (e < e_best) {
          e_best = e;
          best = c;
        }
      }
      if (best == cur) {
        h *= 0.5;
        continue;
      }
      const std::optional<Vec3> on = place(best);
      const double e_on = on ? energy(*on) : e_cur;
      if (on && e_on < e_cur - 1e-9 && (*on - start).norm() <= options.shape_reach * len) {
        cur = *on;
        e_cur = e_on;
      } else {
        h *= 0.5;
      }
    }
    return cur;
  };
  // Face points first, in parallel (no two share a face, so each reads only fixed corners and edge
  // points: deterministic at any thread count), then edge points one after another in index order.
  std::vector<int> face_points, edge_points;
  for (int v = 0; v < nv; ++v) (origin[v][0] == 0 ? face_points : edge_points).push_back(v);
  std::vector<Vec3> placed(face_points.size());
  for (int pass = 0; pass < options.shape_passes; ++pass) {
    int moved = 0;
    tbb::parallel_for(std::size_t(0), face_points.size(), [&](std::size_t i) { placed[i] = even_out(face_points[i]); });
    for (std::size_t i = 0; i < face_points.size(); ++i)
      if (placed[i] != m.positions[face_points[i]]) {
        m.positions[face_points[i]] = placed[i];
        ++moved;
      }
    for (const int v : edge_points) {
      const Vec3 p = even_out(v);
      if (p != m.positions[v]) {
        m.positions[v] = p;
        ++moved;
      }
    }
    if (moved == 0) break;
  }
}

} // namespace

BaseMesh build_base_mesh(const TriangleMesh& mesh, const SurfaceQuery& surface, const CoarseMesh& coarse,
                         const Quadrangulation& quads, const std::vector<int>& triangle_region,
                         const BaseMeshOptions& options) {
  BaseMesh out;
  const internal::CatmullClarkStep step(quads.mesh);
  out.mesh = step.refined();
  PolyMesh& m = out.mesh;
  // the quadrangulation's vertices: those of M_B, then any that subdivide_chords() put on an edge of
  // M_B (tagged where that edge is a constraint) or inside a face; its edges along M_B's edges,
  // each a span of arc-length fractions of the M_B edge's input path (the whole path unless split)
  const int n_coarse = coarse.mesh.n_vertices();
  std::vector<std::uint8_t> quad_tagged(quads.mesh.n_vertices(), 0);
  std::vector<std::vector<std::pair<double, int>>> chain(coarse.edges.size()); // (fraction, vertex)
  for (int v = 0; v < quads.mesh.n_vertices(); ++v) {
    if (v < n_coarse) {
      quad_tagged[v] = coarse.vertex_tagged[v];
      continue;
    }
    const int e = quads.vertex_coarse_edge.empty() ? -1 : quads.vertex_coarse_edge[v];
    if (e < 0) continue;
    quad_tagged[v] = coarse.edge_sharp[e];
    chain[e].push_back({quads.vertex_edge_t[v], v});
  }
  struct Span {
    int edge;
    double t0, t1; // fractions of the span's ends (t0 < t1)
    int q0, q1;    // their vertices of the quadrangulation
  };
  std::map<std::uint64_t, Span> arc_of;
  std::vector<std::vector<Span>> spans(coarse.edges.size());
  for (int e = 0; e < static_cast<int>(coarse.edges.size()); ++e) {
    auto& c = chain[e];
    std::sort(c.begin(), c.end());
    c.insert(c.begin(), {0.0, coarse.edges[e][0]});
    c.push_back({1.0, coarse.edges[e][1]});
    for (std::size_t k = 0; k + 1 < c.size(); ++k) {
      const Span sp{e, c[k].first, c[k + 1].first, c[k].second, c[k + 1].second};
      arc_of[edge_key(sp.q0, sp.q1)] = sp;
      spans[e].push_back(sp);
    }
  }
  const auto& origin = step.vertex_origin();
  const auto& cedges = step.coarse_edges();
  // which refined vertex is the child of each coarse vertex / coarse edge
  std::vector<int> vertex_child(quads.mesh.n_vertices(), -1), edge_child(cedges.size(), -1);
  for (int v = 0; v < m.n_vertices(); ++v) {
    if (origin[v][0] == 2) vertex_child[origin[v][1]] = v;
    if (origin[v][0] == 1) edge_child[origin[v][1]] = v;
  }
  // place vertices; exact: the placement with every corner on its input vertex, every border
  // edge point at its border's middle, face and diagonal points at their coarse corners' mean
  // (the last two are not on the input)
  std::vector<std::uint8_t> project(m.n_vertices(), 0);
  std::vector<Vec3> exact(m.n_vertices());
  for (int v = 0; v < m.n_vertices(); ++v) {
    const int kind = origin[v][0], idx = origin[v][1];
    if (kind == 2) {
      exact[v] = quads.mesh.positions[idx];
      if (options.exact_corners || quad_tagged[idx]) m.positions[v] = exact[v];
      else project[v] = 1;
    } else if (kind == 1) {
      const auto it = arc_of.find(edge_key(cedges[idx][0], cedges[idx][1]));
      if (it == arc_of.end()) {
        exact[v] = 0.5 * (quads.mesh.positions[cedges[idx][0]] + quads.mesh.positions[cedges[idx][1]]);
        project[v] = 1;
        continue;
      }
      const Span& sp = it->second;
      exact[v] = internal::path_point(mesh, coarse.edge_paths[sp.edge], 0.5 * (sp.t0 + sp.t1));
      if (!options.exact_corners && !coarse.edge_sharp[sp.edge]) project[v] = 1;
      else m.positions[v] = exact[v];
    } else {
      const auto qv = quads.mesh.face(idx);
      exact[v] = Vec3::Zero();
      for (int c : qv) exact[v] += quads.mesh.positions[c];
      exact[v] /= static_cast<double>(qv.size());
      project[v] = 1;
    }
  }
  // faces -> coarse faces
  const auto& fparent = step.face_parent();
  out.face_coarse_face.resize(m.n_faces());
  for (int f = 0; f < m.n_faces(); ++f) out.face_coarse_face[f] = quads.face_parent[fparent[f]];
  const std::vector<Vec3> subdivided = m.positions;
  if (options.project) {
    tbb::parallel_for(0, m.n_vertices(), [&](int v) {
      if (!project[v]) return;
      const ClosestPoint cp = surface.closest_point_near(m.positions[v]);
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
        ++edge_faces[edge_key(a, b)];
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
      if (kind == 2 && quad_tagged[idx]) fixed[v] = 1;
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
        const ClosestPoint cp = surface.closest_point_near(0.5 * (m.positions[v] + mean));
        if (cp.found()) next[v] = cp.point;
      });
      m.positions.swap(next);
    }
  }
  if (options.project && (options.untangle_shape > 0 || options.shape_passes > 0)) {
    const RegionProjector projector(mesh, surface, triangle_region, coarse.mesh.n_faces(), m,
                                    out.face_coarse_face);
    // an edge point on a region border (a face of M_B each side) keeps to the border's input path
    std::vector<const std::vector<int>*> border_path(m.n_vertices(), nullptr);
    for (int v = 0; v < m.n_vertices(); ++v)
      if (origin[v][0] == 1) {
        const auto it = arc_of.find(edge_key(cedges[origin[v][1]][0], cedges[origin[v][1]][1]));
        if (it != arc_of.end()) border_path[v] = &coarse.edge_paths[it->second.edge];
      }
    repair_and_even_out(m, origin, coarse, quad_tagged, out.face_coarse_face, projector, subdivided, exact, border_path, mesh, options);
  }
  std::map<std::uint64_t, int> cedge_index;
  for (int k = 0; k < static_cast<int>(cedges.size()); ++k) cedge_index[edge_key(cedges[k][0], cedges[k][1])] = k;
  // constraint curves: every sharp edge of the quadrangulation (a span of a sharp M_B edge, the
  // whole edge unless subdivide_chords() split it) splits into two sharp M_H0 edges at its middle
  for (int e = 0; e < static_cast<int>(coarse.edges.size()); ++e) {
    if (!coarse.edge_sharp[e]) continue;
    const auto& path = coarse.edge_paths[e];
    const double total = internal::path_length(mesh, path);
    for (const Span& sp : spans[e]) {
      const auto cit = cedge_index.find(edge_key(sp.q0, sp.q1));
      if (cit == cedge_index.end()) continue;
      const int vm = edge_child[cit->second];
      const int v0 = vertex_child[sp.q0], v1 = vertex_child[sp.q1];
      const double lo = sp.t0 * total, hi = sp.t1 * total, mid = 0.5 * (sp.t0 + sp.t1) * total;
      ConstraintCurve first, second;
      first.ends = {v0, vm};
      second.ends = {vm, v1};
      double acc = 0;
      bool in_second = false;
      first.points.push_back(sp.t0 == 0 ? mesh.positions[path.front()] : internal::path_point(mesh, path, sp.t0));
      for (std::size_t k = 0; k + 1 < path.size(); ++k) {
        const double s = acc + (mesh.positions[path[k + 1]] - mesh.positions[path[k]]).norm();
        if (!in_second && s >= mid) {
          first.points.push_back(m.positions[vm]);
          second.points.push_back(m.positions[vm]);
          in_second = true;
        }
        acc = s;
        if (s <= lo) continue;
        if (s >= hi) break;
        (in_second ? second : first).points.push_back(mesh.positions[path[k + 1]]);
      }
      if (!in_second) {
        first.points.push_back(m.positions[vm]);
        second.points.push_back(m.positions[vm]);
      }
      second.points.push_back(sp.t1 == 1 ? mesh.positions[path.back()] : internal::path_point(mesh, path, sp.t1));
      // drop a duplicated point where the middle fell on a path vertex
      for (ConstraintCurve* c : {&first, &second}) {
        auto& p = c->points;
        p.erase(std::unique(p.begin(), p.end(), [](const Vec3& x, const Vec3& y) { return (x - y).squaredNorm() == 0; }),
                p.end());
        if (p.size() < 2) p = {m.positions[c->ends[0]], m.positions[c->ends[1]]};
      }
      out.curves.push_back(std::move(first));
      out.curves.push_back(std::move(second));
    }
  }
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
