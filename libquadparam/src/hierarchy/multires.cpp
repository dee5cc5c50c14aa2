// Multiresolution analysis and synthesis on a Catmull-Clark hierarchy (§4.3, after Zorin, Schroder
// & Sweldens 1997 [48]) and the editing built on it (§6 "Scanning/editing", seed Figs. 8d and 12):
// restriction by least squares through the subdivision matrix, details in local frames of the
// subdivided coarser level, synthesis, detail filtering and control point moves.
#include "quadparam/hierarchy/multires.h"

#include "hierarchy/multires_internal.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>
#include <string>

namespace quadparam {

namespace hierarchy_detail {

namespace {

constexpr int max_levels = 10;

// Per-column dot products summed in index order (deterministic).
Vec3 column_dots(const std::vector<Vec3>& a, const std::vector<Vec3>& b) {
  Vec3 s = Vec3::Zero();
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i].cwiseProduct(b[i]);
  return s;
}

// Least-squares restriction: argmin |S x - fine|^2 + lambda |x - anchor|^2 by Jacobi-preconditioned
// conjugate gradients on the normal equations, the three coordinates solved side by side. The
// solution only needs to be close (the details absorb the rest), so the tolerance is loose.
std::vector<Vec3> restrict_level(const internal::CatmullClarkStep& step, const std::vector<Vec3>& fine,
                                 const std::vector<Vec3>& anchor) {
  const double lambda = 1e-6;
  const std::size_t n = anchor.size();
  const auto& s = step.stencils();
  std::vector<double> diag(n, lambda);
  for (std::size_t k = 0; k < s.indices.size(); ++k) diag[s.indices[k]] += s.weights[k] * s.weights[k];
  auto apply_a = [&](const std::vector<Vec3>& x) {
    std::vector<Vec3> y = step.apply_transpose(step.apply(x));
    for (std::size_t i = 0; i < n; ++i) y[i] += lambda * x[i];
    return y;
  };
  std::vector<Vec3> b = step.apply_transpose(fine);
  for (std::size_t i = 0; i < n; ++i) b[i] += lambda * anchor[i];
  std::vector<Vec3> x = anchor;
  const std::vector<Vec3> ax = apply_a(x);
  std::vector<Vec3> r(n), z(n), p(n);
  for (std::size_t i = 0; i < n; ++i) {
    r[i] = b[i] - ax[i];
    z[i] = r[i] / diag[i];
  }
  p = z;
  Vec3 rz = column_dots(r, z);
  const Vec3 bb = column_dots(b, b);
  const double tol = 1e-12;
  for (int it = 0; it < 12; ++it) {
    const Vec3 rr = column_dots(r, r);
    if (rr[0] <= tol * bb[0] + 1e-300 && rr[1] <= tol * bb[1] + 1e-300 && rr[2] <= tol * bb[2] + 1e-300) break;
    const std::vector<Vec3> ap = apply_a(p);
    const Vec3 pap = column_dots(p, ap);
    Vec3 alpha;
    for (int c = 0; c < 3; ++c) alpha[c] = pap[c] > 0 ? rz[c] / pap[c] : 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      x[i] += alpha.cwiseProduct(p[i]);
      r[i] -= alpha.cwiseProduct(ap[i]);
      z[i] = r[i] / diag[i];
    }
    const Vec3 rz_new = column_dots(r, z);
    Vec3 beta;
    for (int c = 0; c < 3; ++c) beta[c] = rz[c] > 0 ? rz_new[c] / rz[c] : 0.0;
    for (std::size_t i = 0; i < n; ++i) p[i] = z[i] + beta.cwiseProduct(p[i]);
    rz = rz_new;
  }
  return x;
}

void check_shape(const Hierarchy& h) {
  if (h.levels.empty() || h.n_levels() > max_levels)
    throw std::invalid_argument("hierarchy: the number of levels must be in [1, 10]");
}

void check_level(const Hierarchy& h, const LevelOperators& ops, int k) {
  if (ops.steps[k - 1]->refined().n_vertices() != h.levels[k].n_vertices())
    throw std::invalid_argument("hierarchy: level " + std::to_string(k) + " has no subdivision connectivity");
}

// Level k from the subdivided level k-1 and details[k] (may be empty = zero).
void synthesize_level(const Hierarchy& h, const LevelOperators& ops, int k, std::vector<Vec3>& out) {
  const internal::CatmullClarkStep& step = *ops.steps[k - 1];
  const std::vector<Vec3> q = step.apply(h.levels[k - 1].positions);
  const std::vector<Vec3>* d = static_cast<std::size_t>(k) < h.details.size() ? &h.details[k] : nullptr;
  if (d && !d->empty() && d->size() != q.size())
    throw std::invalid_argument("hierarchy: details[" + std::to_string(k) + "] has the wrong size");
  if (!d || d->empty()) {
    out = q;
    return;
  }
  const PolyMesh& fine = step.refined();
  const PolyAdjacency& adj = *ops.adjacency[k];
  const std::vector<Vec3> areas = face_vector_areas(fine, q);
  out.resize(q.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, q.size(), 1024), [&](const auto& r) {
    for (std::size_t v = r.begin(); v != r.end(); ++v)
      out[v] = q[v] + local_frame(fine, adj, q, areas, static_cast<int>(v)) * (*d)[v];
  });
}

} // namespace

LevelOperators LevelOperators::of(const Hierarchy& h) {
  LevelOperators ops;
  ops.adjacency.emplace_back();
  for (int k = 0; k + 1 < h.n_levels(); ++k) ops.push(k == 0 ? h.levels[0] : ops.steps.back()->refined());
  return ops;
}

void LevelOperators::push(const PolyMesh& mesh) {
  if (adjacency.empty()) adjacency.emplace_back();
  steps.push_back(std::make_unique<internal::CatmullClarkStep>(mesh));
  adjacency.push_back(std::make_unique<PolyAdjacency>(steps.back()->refined()));
}

void analyze_with(Hierarchy& h, const LevelOperators& ops) {
  h.details.resize(h.n_levels());
  h.details[0].clear();
  for (int k = h.n_levels() - 1; k >= 1; --k) {
    check_level(h, ops, k);
    const internal::CatmullClarkStep& step = *ops.steps[k - 1];
    const PolyMesh& fine = step.refined();
    h.levels[k - 1].positions = restrict_level(step, h.levels[k].positions, h.levels[k - 1].positions);
    const std::vector<Vec3> q = step.apply(h.levels[k - 1].positions);
    const std::vector<Vec3> areas = face_vector_areas(fine, q);
    const PolyAdjacency& adj = *ops.adjacency[k];
    std::vector<Vec3>& d = h.details[k];
    d.resize(q.size());
    const std::vector<Vec3>& p = h.levels[k].positions;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, q.size(), 1024), [&](const auto& r) {
      for (std::size_t v = r.begin(); v != r.end(); ++v)
        d[v] = local_frame(fine, adj, q, areas, static_cast<int>(v)).transpose() * (p[v] - q[v]);
    });
  }
}

void synthesize_with(Hierarchy& h, const LevelOperators& ops, int first) {
  for (int k = std::max(1, first); k < h.n_levels(); ++k) {
    check_level(h, ops, k);
    synthesize_level(h, ops, k, h.levels[k].positions);
  }
}

void move_control_points_with(Hierarchy& h, const LevelOperators& ops, int level, std::span<const int> vertices,
                              std::span<const Vec3> positions) {
  PolyMesh& m = h.levels[level];
  if (level == 0) {
    for (std::size_t i = 0; i < vertices.size(); ++i) m.positions[vertices[i]] = positions[i];
  } else {
    const internal::CatmullClarkStep& step = *ops.steps[level - 1];
    const std::vector<Vec3> q = step.apply(h.levels[level - 1].positions);
    const std::vector<Vec3> areas = face_vector_areas(step.refined(), q);
    if (h.details.size() <= static_cast<std::size_t>(level)) h.details.resize(level + 1);
    std::vector<Vec3>& d = h.details[level];
    if (d.empty()) d.assign(q.size(), Vec3::Zero());
    for (std::size_t i = 0; i < vertices.size(); ++i) {
      const int v = vertices[i];
      d[v] = local_frame(step.refined(), *ops.adjacency[level], q, areas, v).transpose() * (positions[i] - q[v]);
    }
  }
  synthesize_with(h, ops, level == 0 ? 1 : level);
}

} // namespace hierarchy_detail

using hierarchy_detail::LevelOperators;

Hierarchy subdivide_hierarchy(const PolyMesh& base, int n_levels) {
  if (n_levels < 1 || n_levels > 10) throw std::invalid_argument("hierarchy: the number of levels must be in [1, 10]");
  Hierarchy h;
  h.levels.push_back(base);
  h.details.assign(n_levels, {});
  h.face_base.emplace_back(base.n_faces());
  for (int f = 0; f < base.n_faces(); ++f) h.face_base[0][f] = f;
  h.face_parent.emplace_back();
  for (int k = 1; k < n_levels; ++k) {
    const internal::CatmullClarkStep step(h.levels[k - 1]);
    h.levels.push_back(step.refined());
    h.details[k].assign(step.refined().n_vertices(), Vec3::Zero());
    h.face_parent.push_back(step.face_parent());
    std::vector<int> fb(step.face_parent().size());
    for (std::size_t f = 0; f < fb.size(); ++f) fb[f] = h.face_base[k - 1][step.face_parent()[f]];
    h.face_base.push_back(std::move(fb));
  }
  return h;
}

void analyze(Hierarchy& h) {
  hierarchy_detail::check_shape(h);
  analyze_with(h, LevelOperators::of(h));
}

void synthesize(Hierarchy& h) {
  hierarchy_detail::check_shape(h);
  synthesize_with(h, LevelOperators::of(h), 1);
}

void filter_details(Hierarchy& h, const DetailFilter& filter) {
  hierarchy_detail::check_shape(h);
  if (filter.above_level < 0) throw std::invalid_argument("filter_details: above_level must be >= 0");
  for (int k = filter.above_level + 1; k < static_cast<int>(h.details.size()); ++k)
    for (Vec3& d : h.details[k]) d *= filter.scale;
  synthesize(h);
}

void move_control_points(Hierarchy& h, int level, std::span<const int> vertices, std::span<const Vec3> positions) {
  hierarchy_detail::check_shape(h);
  if (level < 0 || level >= h.n_levels()) throw std::invalid_argument("move_control_points: no such level");
  if (vertices.size() != positions.size())
    throw std::invalid_argument("move_control_points: vertex and position counts differ");
  PolyMesh& m = h.levels[level];
  for (int v : vertices)
    if (v < 0 || v >= m.n_vertices()) throw std::invalid_argument("move_control_points: vertex index out of range");
  hierarchy_detail::move_control_points_with(h, LevelOperators::of(h), level, vertices, positions);
}

} // namespace quadparam
