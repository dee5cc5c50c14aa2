// Projection onto the input, Alg. 3 (§4.2), with the constrained resampling of feature and boundary
// curves by arc length (§5), Boier-Martin, Rushmeier & Jin, SGP 2004. project() is the
// normal-shooting / closest-point scheme of [31] (rays both ways, nearest hit within a bound that
// faces the same way and lies in the vertex's part of the domain, closest point as fallback), after
// which the faces that end up against the input normal are untangled (untangling.cpp); the
// vertices of constraint edges are placed on their input curves by arc length instead, each
// subdivision step halving an edge's stretch of its curve.
#include "hierarchy/projection.h"

#include "internal/edge_key.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <unordered_map>

namespace quadparam::hierarchy_detail {

using internal::edge_key;

Vec3 ConstraintCurves::Curve::at(double s) const {
  if (points.size() == 1 || cumulative.back() <= 0) return points.front();
  s = std::clamp(s, 0.0, 1.0);
  const auto it = std::upper_bound(cumulative.begin(), cumulative.end(), s);
  std::size_t i = static_cast<std::size_t>(it - cumulative.begin());
  if (i == 0) return points.front();
  if (i >= points.size()) return points.back();
  const double s0 = cumulative[i - 1], s1 = cumulative[i];
  const double w = s1 > s0 ? (s - s0) / (s1 - s0) : 0.0;
  return (1 - w) * points[i - 1] + w * points[i];
}

ConstraintCurves::ConstraintCurves(const Domain& domain) {
  const PolyMesh& b = domain.base;
  std::unordered_map<std::uint64_t, int> sharp;
  for (std::size_t i = 0; i < b.sharp_edges.size(); ++i) sharp.emplace(edge_key(b.sharp_edges[i][0], b.sharp_edges[i][1]), static_cast<int>(i));
  std::vector<int> edge_curve(b.sharp_edges.size(), -1);
  for (const auto& c : domain.base_curves) {
    const auto it = sharp.find(edge_key(c.ends[0], c.ends[1]));
    if (it == sharp.end())
      throw std::invalid_argument("build_hierarchy: a constraint curve does not follow a sharp edge of the base");
    Curve cv;
    cv.points = c.points;
    cv.cumulative.assign(cv.points.size(), 0.0);
    for (std::size_t i = 1; i < cv.points.size(); ++i)
      cv.cumulative[i] = cv.cumulative[i - 1] + (cv.points[i] - cv.points[i - 1]).norm();
    const double total = cv.cumulative.back();
    if (total > 0)
      for (double& s : cv.cumulative) s /= total;
    curves_.push_back(std::move(cv));
    edge_curve[it->second] = static_cast<int>(curves_.size()) - 1;
  }
  for (std::size_t i = 0; i < b.sharp_edges.size(); ++i) {
    CurveEdge ce;
    ce.curve = edge_curve[i];
    if (ce.curve >= 0) {
      // orient the record along the curve
      const auto& c = domain.base_curves[ce.curve];
      ce.a = c.ends[0];
      ce.b = c.ends[1];
    } else {
      ce.a = b.sharp_edges[i][0];
      ce.b = b.sharp_edges[i][1];
    }
    ce.sa = 0;
    ce.sb = 1;
    curve_edges_.push_back(ce);
  }
}

LevelConstraints ConstraintCurves::constraints_of(const PolyMesh& m) const {
  LevelConstraints constraints;
  constraints.fixed.assign(m.n_vertices(), 0);
  constraints.on_curve.assign(m.n_vertices(), 0);
  for (const auto& e : m.sharp_edges) constraints.fixed[e[0]] = constraints.fixed[e[1]] = 1;
  for (int v : m.sharp_vertices) constraints.fixed[v] = 1;
  for (const CurveEdge& ce : curve_edges_)
    if (ce.curve >= 0) constraints.on_curve[ce.a] = constraints.on_curve[ce.b] = 1;
  return constraints;
}

int ConstraintCurves::apply(PolyMesh& m) const {
  std::vector<char> done(m.n_vertices(), 0);
  for (const CurveEdge& ce : curve_edges_) {
    if (ce.curve < 0) continue;
    const Curve& c = curves_[ce.curve];
    if (!done[ce.a]) m.positions[ce.a] = c.at(ce.sa), done[ce.a] = 1;
    if (!done[ce.b]) m.positions[ce.b] = c.at(ce.sb), done[ce.b] = 1;
  }
  return static_cast<int>(std::count(done.begin(), done.end(), 1));
}

void ConstraintCurves::refine(const internal::CatmullClarkStep& step) {
  const auto& origin = step.vertex_origin();
  const auto& cedges = step.coarse_edges();
  std::vector<int> vertex_child, edge_child(cedges.size(), -1);
  for (std::size_t v = 0; v < origin.size(); ++v) {
    if (origin[v][0] == 2) {
      if (static_cast<int>(vertex_child.size()) <= origin[v][1]) vertex_child.resize(origin[v][1] + 1, -1);
      vertex_child[origin[v][1]] = static_cast<int>(v);
    } else if (origin[v][0] == 1) {
      edge_child[origin[v][1]] = static_cast<int>(v);
    }
  }
  std::unordered_map<std::uint64_t, int> edge_index;
  edge_index.reserve(curve_edges_.size() * 2);
  for (const CurveEdge& ce : curve_edges_) edge_index.emplace(edge_key(ce.a, ce.b), -1);
  for (std::size_t e = 0; e < cedges.size(); ++e) {
    auto it = edge_index.find(edge_key(cedges[e][0], cedges[e][1]));
    if (it != edge_index.end()) it->second = static_cast<int>(e);
  }
  std::vector<CurveEdge> next;
  next.reserve(curve_edges_.size() * 2);
  for (const CurveEdge& ce : curve_edges_) {
    const int e = edge_index[edge_key(ce.a, ce.b)];
    if (e < 0 || edge_child[e] < 0) continue; // not an edge of the mesh: dropped
    const int a = vertex_child[ce.a], b = vertex_child[ce.b], mid = edge_child[e];
    const double sm = 0.5 * (ce.sa + ce.sb);
    next.push_back({a, mid, ce.curve, ce.sa, sm});
    next.push_back({mid, b, ce.curve, sm, ce.sb});
  }
  curve_edges_ = std::move(next);
}

void project(const ResamplingContext& ctx, const ProjectionOptions& options, PolyMesh& m,
             const PolyAdjacency& adj, ResamplingLevelStats& st, bool patches) {
  const int nv = m.n_vertices();
  const std::vector<Vec3> p = m.positions;
  Placements placed{p, std::vector<Vec3>(nv, Vec3::Zero()), std::vector<Placement>(nv, Placement::kept)};
  std::vector<Vec3>& out = placed.positions;
  std::vector<Vec3>& n_in = placed.input_normals; // input normal at each vertex's new place
  std::vector<Placement>& how = placed.how;
  const std::vector<Vec3> areas = face_vector_areas(m, p);
  tbb::parallel_for(tbb::blocked_range<int>(0, nv, 256), [&](const tbb::blocked_range<int>& r) {
    for (int v = r.begin(); v != r.end(); ++v) {
      if (ctx.constraints.on_curve[v]) {
        how[v] = Placement::curve;
        continue;
      }
      Vec3 n = vertex_area_normal(adj, areas, v);
      double len = 0;
      const int nb = adj.neighbour_offsets[v + 1] - adj.neighbour_offsets[v];
      for (int k = adj.neighbour_offsets[v]; k < adj.neighbour_offsets[v + 1]; ++k) len += (p[adj.neighbours[k]] - p[v]).norm();
      len = nb > 0 ? len / nb : 0.0;
      const double nn = n.norm();
      if (nn > 0 && len > 0 && !ctx.constraints.fixed[v]) {
        n /= nn;
        const double bound = options.bound * len;
        double best_t = std::numeric_limits<double>::infinity();
        for (int dir = 0; dir < 2; ++dir) {
          const Vec3 d = dir == 0 ? n : Vec3(-n);
          double tnear = 0;
          for (int attempt = 0; attempt < 4; ++attempt) {
            const RayHit h = ctx.input.query.intersect(p[v], d, tnear, std::min(bound, best_t));
            if (!h.hit() || h.t > bound || h.t >= best_t) break;
            // the sheet faces the same way and belongs to the vertex's part of the domain (§4.2:
            // input regions are height fields over their base faces)
            if (ctx.input.face_normals[h.triangle].dot(n) > 0 && ctx.regions.allows(adj, v, h.triangle)) {
              best_t = h.t;
              out[v] = p[v] + h.t * d;
              n_in[v] = ctx.input.normal_at(h.triangle, h.u, h.v);
              how[v] = Placement::ray;
              break;
            }
            tnear = h.t + 1e-9 * len; // back-facing sheet (e.g. the other side of a thin part)
          }
        }
      }
      if (how[v] != Placement::ray) {
        const ClosestPoint c = ctx.input.query.closest_point_near(p[v]);
        if (c.found()) {
          out[v] = c.point;
          n_in[v] = ctx.input.normal_at(c.triangle, c.u, c.v);
          how[v] = Placement::closest;
        }
      }
    }
  });
  untangle(ctx, options.untangle, m, adj, areas, placed, st, patches);
  for (int v = 0; v < nv; ++v) {
    switch (how[v]) {
    case Placement::ray: ++st.ray_hits; break;
    case Placement::closest: ++st.closest_points; break;
    case Placement::kept: ++st.kept; break;
    default: break;
    }
  }
  m.positions = std::move(out);
}

} // namespace quadparam::hierarchy_detail
