// Metro-style surface distances (Cignoni, Rocchini & Scopigno 1998 [11]) and the quality measures
// of §6 (Hausdorff distance, volume ratio) plus flipped faces. Closest points through SurfaceQuery
// (Embree); sampling seeded, queries parallel with per-point writes, sums in index order.
#include "quadparam/metrics/surface_distance.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <unordered_map>

namespace quadparam {

namespace {

// Area-weighted samples plus the vertices used by faces.
std::vector<Vec3> sample_surface(const TriangleMesh& m, int samples, std::uint64_t seed) {
  std::vector<Vec3> pts;
  std::vector<double> cdf(m.triangles.size());
  double acc = 0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tr = m.triangles[t];
    acc += 0.5 * (m.positions[tr[1]] - m.positions[tr[0]]).cross(m.positions[tr[2]] - m.positions[tr[0]]).norm();
    cdf[t] = acc;
  }
  pts.reserve(static_cast<std::size_t>(samples) + m.positions.size());
  if (acc > 0) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    for (int i = 0; i < samples; ++i) {
      const double x = u01(rng) * acc;
      std::size_t t = static_cast<std::size_t>(std::upper_bound(cdf.begin(), cdf.end(), x) - cdf.begin());
      t = std::min(t, cdf.size() - 1);
      const double r1 = u01(rng), r2 = u01(rng);
      const double s = std::sqrt(r1);
      const auto& tr = m.triangles[t];
      pts.push_back((1 - s) * m.positions[tr[0]] + s * (1 - r2) * m.positions[tr[1]] + s * r2 * m.positions[tr[2]]);
    }
  }
  std::vector<char> used(m.positions.size(), 0);
  for (const auto& tr : m.triangles) used[tr[0]] = used[tr[1]] = used[tr[2]] = 1;
  for (std::size_t v = 0; v < m.positions.size(); ++v)
    if (used[v]) pts.push_back(m.positions[v]);
  return pts;
}

// The closest point of q's surface to p. Most points lie within a small fraction of the diagonal
// of the other surface: a query bounded by 2 % of it visits far fewer BVH nodes, and when it finds a
// point that point is the global closest one. Points farther away are asked again without a bound.
// Same result either way.
ClosestPoint closest_near_first(const SurfaceQuery& q, const Vec3& p, double diag) {
  const ClosestPoint c = q.closest_point(p, 0.02 * diag);
  return c.found() ? c : q.closest_point(p);
}

DirectedDistance directed(const std::vector<Vec3>& pts, const SurfaceQuery& q, double diag) {
  std::vector<double> d(pts.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pts.size(), 1024), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const ClosestPoint c = closest_near_first(q, pts[i], diag);
      d[i] = c.found() ? c.distance : 0.0;
    }
  });
  DirectedDistance out;
  out.points = static_cast<long long>(pts.size());
  if (pts.empty()) return out;
  double mx = 0, sum = 0, sq = 0;
  for (double x : d) {
    mx = std::max(mx, x);
    sum += x;
    sq += x * x;
  }
  out.max = mx / diag;
  out.mean = sum / d.size() / diag;
  out.rms = std::sqrt(sq / d.size()) / diag;
  return out;
}

bool is_closed(const TriangleMesh& m) {
  std::unordered_map<std::uint64_t, int> count;
  count.reserve(m.triangles.size() * 3);
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const auto a = static_cast<std::uint32_t>(t[k]), b = static_cast<std::uint32_t>(t[(k + 1) % 3]);
      const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      count[key] += a < b ? 1 : -1;
    }
  for (const auto& [k, c] : count)
    if (c != 0) return false; // an edge not matched by an opposite half-edge
  return true;
}

} // namespace

TriangleMesh triangulate(const PolyMesh& mesh) {
  TriangleMesh t;
  t.positions = mesh.positions;
  t.triangles.reserve(mesh.face_vertices.size());
  for (int f = 0; f < mesh.n_faces(); ++f) {
    const auto fv = mesh.face(f);
    for (std::size_t i = 1; i + 1 < fv.size(); ++i) t.triangles.push_back({fv[0], fv[i], fv[i + 1]});
  }
  return t;
}

double signed_volume(const TriangleMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles)
    v += m.positions[t[0]].dot(m.positions[t[1]].cross(m.positions[t[2]]));
  return v / 6.0;
}

SurfaceDistance measure_surface_distance(const TriangleMesh& input, const SurfaceQuery& input_query,
                                         const PolyMesh& mesh, const SurfaceDistanceOptions& options) {
  if (input.triangles.empty()) throw std::invalid_argument("surface distance: the input has no triangles");
  if (mesh.n_faces() <= 0) throw std::invalid_argument("surface distance: the mesh has no faces");
  if (options.samples < 0) throw std::invalid_argument("surface distance: samples must be >= 0");
  for (int v : mesh.face_vertices)
    if (v < 0 || v >= mesh.n_vertices()) throw std::invalid_argument("surface distance: face index out of range");
  SurfaceDistance out;
  out.bbox_diagonal = bounding_box_diagonal(input.positions);
  const double diag = out.bbox_diagonal > 0 ? out.bbox_diagonal : 1.0;
  const TriangleMesh tm = triangulate(mesh);
  const SurfaceQuery mesh_query(tm);
  out.input_to_mesh = directed(sample_surface(input, options.samples, options.seed), mesh_query, diag);
  out.mesh_to_input = directed(sample_surface(tm, options.samples, options.seed + 1), input_query, diag);
  out.hausdorff = std::max(out.input_to_mesh.max, out.mesh_to_input.max);
  out.mean = std::max(out.input_to_mesh.mean, out.mesh_to_input.mean);
  out.rms = std::max(out.input_to_mesh.rms, out.mesh_to_input.rms);
  const double vi = signed_volume(input);
  if (std::abs(vi) > 0 && is_closed(input) && is_closed(tm)) out.volume_ratio = signed_volume(tm) / vi;
  if (options.count_flips) {
    const std::vector<Vec3> vn = vertex_normals(input);
    const std::vector<Vec3> fn = face_normals(input);
    std::vector<char> flipped(mesh.n_faces(), 0);
    tbb::parallel_for(tbb::blocked_range<int>(0, mesh.n_faces(), 512), [&](const tbb::blocked_range<int>& r) {
      for (int f = r.begin(); f != r.end(); ++f) {
        const auto fv = mesh.face(f);
        Vec3 area = Vec3::Zero(), centroid = Vec3::Zero();
        for (std::size_t i = 1; i + 1 < fv.size(); ++i)
          area += (mesh.positions[fv[i]] - mesh.positions[fv[0]]).cross(mesh.positions[fv[i + 1]] - mesh.positions[fv[0]]);
        for (int v : fv) centroid += mesh.positions[v];
        centroid /= static_cast<double>(fv.size());
        const ClosestPoint c = closest_near_first(input_query, centroid, diag);
        if (!c.found()) continue;
        const auto& t = input.triangles[c.triangle];
        const Vec3 n = (1 - c.u - c.v) * vn[t[0]] + c.u * vn[t[1]] + c.v * vn[t[2]];
        flipped[f] = area.dot(n) < 0 && area.dot(fn[c.triangle]) < 0 ? 1 : 0;
      }
    });
    out.flipped_faces = static_cast<int>(std::count(flipped.begin(), flipped.end(), 1));
  }
  return out;
}

} // namespace quadparam
