// Metro-style surface distances (Cignoni, Rocchini & Scopigno 1998 [11]) and the quality measures
// of §6 (Hausdorff distance, volume ratio) plus flipped faces. Closest points through SurfaceQuery
// (Embree); queries parallel with per-point writes, sums in index order.
//
// The samples are drawn as ../shared/eval/meshdist.py draws them with numpy (metrics/numpy_random.h),
// so that both measures see the same points and differ only by their closest-point arithmetic:
// one numpy.random.default_rng(seed + 1) stream, the input sampled first, then the mesh; per
// surface p = area / area.sum(), choice(len(T), n, p), n values r1, n values r2, the point
// V0 (1 - sqrt r1) + V1 sqrt r1 (1 - r2) + V2 sqrt r1 r2, then the vertices used by a triangle in
// index order; every floating-point step in numpy's order (compiled without FMA contraction).
#include "quadparam/metrics/surface_distance.h"

#include "internal/flip_rule.h"
#include "internal/spatial_order.h"
#include "metrics/numpy_random.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

namespace quadparam {

namespace {

using internal::NumpyPcg64;

// Triangle areas as numpy computes 0.5 * norm(cross(V1 - V0, V2 - V0), axis=1).
std::vector<double> triangle_areas(const TriangleMesh& m) {
  std::vector<double> area(m.triangles.size());
  for (std::size_t t = 0; t < area.size(); ++t) {
    const Vec3& p0 = m.positions[m.triangles[t][0]];
    const Vec3& p1 = m.positions[m.triangles[t][1]];
    const Vec3& p2 = m.positions[m.triangles[t][2]];
    const double a0 = p1.x() - p0.x(), a1 = p1.y() - p0.y(), a2 = p1.z() - p0.z();
    const double b0 = p2.x() - p0.x(), b1 = p2.y() - p0.y(), b2 = p2.z() - p0.z();
    const double c0 = a1 * b2 - a2 * b1, c1 = a2 * b0 - a0 * b2, c2 = a0 * b1 - a1 * b0;
    area[t] = 0.5 * std::sqrt(c0 * c0 + c1 * c1 + c2 * c2);
  }
  return area;
}

// Area-weighted samples plus the vertices used by triangles, drawn from rng (numpy's order). A
// surface of zero area gets no samples and draws nothing.
std::vector<Vec3> sample_surface(const TriangleMesh& m, int samples, NumpyPcg64& rng) {
  std::vector<Vec3> pts;
  std::vector<double> p = triangle_areas(m);
  const double total = internal::numpy_sum(p);
  pts.reserve(static_cast<std::size_t>(samples) + m.positions.size());
  if (total > 0 && std::isfinite(total) && samples > 0) {
    for (double& x : p) x /= total;
    const auto n = static_cast<std::size_t>(samples);
    const std::vector<std::size_t> face = internal::numpy_choice(rng, p, n);
    std::vector<double> r1(n), r2(n);
    for (double& r : r1) r = rng.random();
    for (double& r : r2) r = rng.random();
    for (std::size_t i = 0; i < n; ++i) {
      const double s = std::sqrt(r1[i]);
      const double u = 1 - s, v = s * (1 - r2[i]), w = s * r2[i];
      const auto& tr = m.triangles[face[i]];
      const Vec3 &a = m.positions[tr[0]], &b = m.positions[tr[1]], &c = m.positions[tr[2]];
      pts.emplace_back(a.x() * u + b.x() * v + c.x() * w, a.y() * u + b.y() * v + c.y() * w,
                       a.z() * u + b.z() * v + c.z() * w);
    }
  }
  std::vector<char> used(m.positions.size(), 0);
  for (const auto& tr : m.triangles) used[tr[0]] = used[tr[1]] = used[tr[2]] = 1;
  for (std::size_t v = 0; v < m.positions.size(); ++v)
    if (used[v]) pts.push_back(m.positions[v]);
  return pts;
}

// x as read back from its shortest text of `digits` significant digits (std::to_chars general, the
// bytes of printf's %.<digits>g), the way write_obj stores positions.
double round_trip(double x, int digits) {
  char buf[64];
  const auto w = std::to_chars(buf, buf + sizeof buf, x, std::chars_format::general, digits);
  double y = x;
  std::from_chars(buf, w.ptr, y);
  return y;
}

void check_face_indices(const PolyMesh& mesh) {
  for (int v : mesh.face_vertices)
    if (v < 0 || v >= mesh.n_vertices()) throw std::invalid_argument("surface distance: face index out of range");
}

// The mesh as sampled and queried: its fan triangulation (0, i, i+1), as triangulate() and meshio
// fan a polygon, with positions as write_obj stores them when options.mesh_digits > 0.
TriangleMesh measured_mesh(TriangleMesh tm, const SurfaceDistanceOptions& options) {
  if (options.mesh_digits < 0 || options.mesh_digits > 17)
    throw std::invalid_argument("surface distance: mesh_digits must be in [0, 17]");
  if (options.mesh_digits > 0)
    for (Vec3& p : tm.positions)
      for (int k = 0; k < 3; ++k) p[k] = round_trip(p[k], options.mesh_digits);
  return tm;
}

// One numpy.random.default_rng(seed + 1) stream: the input's samples, then the mesh's.
SurfaceSamples draw_samples(const TriangleMesh& input, const TriangleMesh& mesh, const SurfaceDistanceOptions& options) {
  if (options.samples < 0) throw std::invalid_argument("surface distance: samples must be >= 0");
  NumpyPcg64 rng(static_cast<internal::uint128>(options.seed) + 1);
  SurfaceSamples out;
  out.input = sample_surface(input, options.samples, rng);
  out.mesh = sample_surface(mesh, options.samples, rng);
  return out;
}

DirectedDistance directed(const std::vector<Vec3>& pts, const SurfaceQuery& q, double diag) {
  std::vector<double> d(pts.size());
  const std::vector<std::uint32_t> order = internal::spatial_order(pts); // cache-friendly query order
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, pts.size(), 1024), [&](const auto& r) {
    for (std::size_t j = r.begin(); j != r.end(); ++j) {
      const std::size_t i = order[j];
      // a point repeated (the vertices that OBJ texture seams split, as meshio reads them) lies
      // next to its copy in the spatial order: the same distance without a query
      if (j > r.begin() && pts[order[j - 1]] == pts[i]) {
        d[i] = d[order[j - 1]];
        continue;
      }
      const ClosestPoint c = q.closest_point_near(pts[i]);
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

// Closed: every edge is used as often from its smaller vertex to its larger one as the other way
// (the half-edges of each orientation, sorted, are the same multiset of edges).
bool is_closed(const TriangleMesh& m) {
  std::vector<std::uint64_t> up, down;
  up.reserve(m.triangles.size() * 3 / 2 + 1);
  down.reserve(m.triangles.size() * 3 / 2 + 1);
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      const auto a = static_cast<std::uint32_t>(t[k]), b = static_cast<std::uint32_t>(t[(k + 1) % 3]);
      const std::uint64_t key = (static_cast<std::uint64_t>(std::min(a, b)) << 32) | std::max(a, b);
      (a < b ? up : down).push_back(key);
    }
  if (up.size() != down.size()) return false;
  tbb::parallel_sort(up.begin(), up.end());
  tbb::parallel_sort(down.begin(), down.end());
  return up == down;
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

SurfaceSamples surface_distance_samples(const TriangleMesh& input, const PolyMesh& mesh,
                                        const SurfaceDistanceOptions& options) {
  check_face_indices(mesh);
  return draw_samples(input, measured_mesh(triangulate(mesh), options), options);
}

SurfaceDistance measure_surface_distance(const TriangleMesh& input, const SurfaceQuery& input_query,
                                         const PolyMesh& mesh, const SurfaceDistanceOptions& options) {
  if (input.triangles.empty()) throw std::invalid_argument("surface distance: the input has no triangles");
  if (mesh.n_faces() <= 0) throw std::invalid_argument("surface distance: the mesh has no faces");
  if (options.samples < 0) throw std::invalid_argument("surface distance: samples must be >= 0");
  check_face_indices(mesh);
  SurfaceDistance out;
  out.bbox_diagonal = bounding_box_diagonal(input.positions);
  const double diag = out.bbox_diagonal > 0 ? out.bbox_diagonal : 1.0;
  const TriangleMesh given = triangulate(mesh);
  const TriangleMesh tm = measured_mesh(given, options);
  const SurfaceQuery mesh_query(tm);
  const SurfaceSamples points = draw_samples(input, tm, options);
  out.input_to_mesh = directed(points.input, mesh_query, diag);
  out.mesh_to_input = directed(points.mesh, input_query, diag);
  out.hausdorff = std::max(out.input_to_mesh.max, out.mesh_to_input.max);
  out.mean = std::max(out.input_to_mesh.mean, out.mesh_to_input.mean);
  out.rms = std::max(out.input_to_mesh.rms, out.mesh_to_input.rms);
  const double vi = signed_volume(input);
  if (std::abs(vi) > 0 && is_closed(input) && is_closed(given)) out.volume_ratio = signed_volume(given) / vi;
  if (options.count_flips) {
    const std::vector<Vec3> fn = face_normals(input);
    const internal::FlipJudge judge(input_query, input, fn);
    const double min_area = internal::degenerate_area(mesh.positions);
    std::vector<std::uint8_t>& flipped = out.flipped;
    flipped.assign(mesh.n_faces(), 0);
    tbb::parallel_for(tbb::blocked_range<int>(0, mesh.n_faces(), 512), [&](const tbb::blocked_range<int>& r) {
      for (int f = r.begin(); f != r.end(); ++f) {
        const auto fv = mesh.face(f);
        for (std::size_t i = 1; i + 1 < fv.size() && !flipped[f]; ++i)
          flipped[f] = judge.triangle(tm.positions[fv[0]], tm.positions[fv[i]], tm.positions[fv[i + 1]], min_area) == 1;
      }
    });
    out.flipped_faces = static_cast<int>(std::count(flipped.begin(), flipped.end(), std::uint8_t{1}));
  }
  return out;
}

} // namespace quadparam
