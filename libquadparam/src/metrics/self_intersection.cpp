// Self-intersection count of a polygon mesh (quality report, §6): triangle edges cast as segments
// against the mesh itself; see self_intersection.h.
#include "quadparam/metrics/self_intersection.h"

#include "quadparam/mesh/surface_query.h"
#include "quadparam/metrics/surface_distance.h"

#include "internal/triangle_geometry.h"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <stdexcept>
#include <vector>

namespace quadparam {

SelfIntersections count_self_intersections(const PolyMesh& mesh, const SelfIntersectionOptions& options) {
  SelfIntersections out;
  for (int v : mesh.face_vertices)
    if (v < 0 || v >= mesh.n_vertices()) throw std::invalid_argument("count_self_intersections: vertex index out of range");
  const TriangleMesh tm = triangulate(mesh); // fans (0, k, k + 1), face by face
  std::vector<int> tri_face; // fan triangle -> its polygon
  tri_face.reserve(tm.triangles.size());
  for (int f = 0; f < mesh.n_faces(); ++f)
    for (int k = 2; k < mesh.face_size(f); ++k) tri_face.push_back(f);
  if (tm.triangles.empty()) {
    out.intersecting.assign(static_cast<std::size_t>(mesh.n_faces()), 0);
    return out;
  }
  const SurfaceQuery query(tm, SurfaceQuery::Build::fast); // one pass of rays: a quick build pays
  // Face f shares a vertex with face g: compared through the polygons' vertex lists.
  auto shares_vertex = [&](int f, int g) {
    if (f == g) return true;
    for (int a : mesh.face(f))
      for (int b : mesh.face(g))
        if (a == b) return true;
    return false;
  };
  const double m = std::clamp(options.end_margin, 0.0, 0.25);
  // Segments: every polygon edge once (an interior edge is cast from the face where it runs from
  // the smaller vertex index to the larger, with the face of the opposite half-edge as its twin;
  // a boundary edge from its only face) and each polygon's fan diagonals. The directed edges,
  // sorted, find each edge's opposite half-edge (the first face that has it, for non-manifold
  // edges) by binary search.
  struct Directed {
    std::uint64_t key;
    int face;
    bool operator<(const Directed& o) const { return key != o.key ? key < o.key : face < o.face; }
  };
  auto key = [](int a, int b) { return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b); };
  std::vector<Directed> directed;
  directed.reserve(mesh.face_vertices.size());
  for (int f = 0; f < mesh.n_faces(); ++f) {
    const auto fv = mesh.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) directed.push_back({key(fv[i], fv[(i + 1) % fv.size()]), f});
  }
  tbb::parallel_sort(directed.begin(), directed.end());
  auto opposite_face = [&](int a, int b) {
    const auto it = std::lower_bound(directed.begin(), directed.end(), Directed{key(b, a), -1});
    return it != directed.end() && it->key == key(b, a) ? it->face : -2; // -2: none
  };
  std::vector<Ray> rays;
  std::vector<int> ray_face, ray_twin; // the faces that contain the segment (twin -1: none)
  rays.reserve(2 * mesh.face_vertices.size());
  ray_face.reserve(rays.capacity());
  ray_twin.reserve(rays.capacity());
  auto add = [&](int f, int twin, int va, int vb) {
    const Vec3& a = mesh.positions[va];
    const Vec3& b = mesh.positions[vb];
    if (!((b - a).squaredNorm() > 0)) return;
    Ray r;
    r.origin = a;
    r.dir = b - a; // t in units of the edge: the segment is [m, 1 - m]
    r.tnear = m;
    r.tfar = 1 - m;
    rays.push_back(r);
    ray_face.push_back(f);
    ray_twin.push_back(twin);
  };
  for (int f = 0; f < mesh.n_faces(); ++f) {
    const auto fv = mesh.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) {
      const int a = fv[i], b = fv[(i + 1) % fv.size()];
      const int twin = opposite_face(a, b);
      if (twin == -2) add(f, -1, a, b);
      else if (a < b) add(f, twin, a, b);
    }
    for (std::size_t k = 2; k + 1 < fv.size(); ++k) add(f, -1, fv[0], fv[k]);
  }
  out.edges_tested = static_cast<long long>(rays.size());
  // Every polygon a segment pierces, all along it (one traversal per segment): a pierced polygon
  // that shares no vertex with a polygon containing the segment marks both. Embree's candidates
  // are checked in double precision: the segment's ends lie strictly on opposite sides of the
  // triangle's plane (beyond 1e-9 of the segment's length) and the crossing point inside the
  // triangle, so that a segment grazing a (nearly) coplanar triangle, whose single-precision hit
  // depends on the BVH, is not a crossing (coplanar overlaps are not counted, see the header).
  std::vector<std::atomic<char>> hit_face(static_cast<std::size_t>(mesh.n_faces()));
  for (auto& h : hit_face) h.store(0, std::memory_order_relaxed);
  auto pierces = [&](const Ray& r, int t) {
    const auto& tri = tm.triangles[static_cast<std::size_t>(t)];
    return internal::segment_crosses_triangle(r.origin + r.tnear * r.dir, r.origin + r.tfar * r.dir,
                                              tm.positions[tri[0]], tm.positions[tri[1]], tm.positions[tri[2]]);
  };
  query.intersect_all(rays, [&](std::size_t i, int t) {
    const int g = tri_face[static_cast<std::size_t>(t)];
    const int f0 = ray_face[i], f1 = ray_twin[i];
    const bool c0 = f0 >= 0 && !shares_vertex(f0, g), c1 = f1 >= 0 && !shares_vertex(f1, g);
    if ((!c0 && !c1) || !pierces(rays[i], t)) return;
    for (int f : {c0 ? f0 : -1, c1 ? f1 : -1})
      if (f >= 0) {
        hit_face[static_cast<std::size_t>(f)].store(1, std::memory_order_relaxed);
        hit_face[static_cast<std::size_t>(g)].store(1, std::memory_order_relaxed);
      }
  });
  out.intersecting.resize(hit_face.size());
  for (std::size_t f = 0; f < hit_face.size(); ++f) {
    out.intersecting[f] = hit_face[f].load(std::memory_order_relaxed) != 0 ? 1 : 0;
    out.faces += out.intersecting[f];
  }
  return out;
}

SelfIntersections count_self_intersections(const TriangleMesh& mesh, const SelfIntersectionOptions& options) {
  PolyMesh p;
  p.positions = mesh.positions;
  p.face_vertices.reserve(3 * mesh.triangles.size());
  p.face_offsets.reserve(mesh.triangles.size() + 1);
  for (const auto& t : mesh.triangles) p.add_face({t[0], t[1], t[2]});
  return count_self_intersections(p, options);
}

InheritedIntersections inherited_intersections(const PolyMesh& mesh, const SelfIntersections& found,
                                               const TriangleMesh& input, const SelfIntersections& input_crossing) {
  if (found.intersecting.size() != static_cast<std::size_t>(mesh.n_faces()))
    throw std::invalid_argument("inherited_intersections: one entry per face of the mesh expected");
  if (input_crossing.intersecting.size() != input.triangles.size())
    throw std::invalid_argument("inherited_intersections: one entry per input triangle expected");
  InheritedIntersections out;
  out.inherited.assign(found.intersecting.size(), 0);
  TriangleMesh crossing;
  crossing.positions = input.positions;
  for (std::size_t t = 0; t < input.triangles.size(); ++t)
    if (input_crossing.intersecting[t]) crossing.triangles.push_back(input.triangles[t]);
  out.input_triangles = static_cast<long long>(crossing.triangles.size());
  if (crossing.triangles.empty() || found.faces == 0) return out;
  const SurfaceQuery query(crossing, SurfaceQuery::Build::fast);
  for (int f = 0; f < mesh.n_faces(); ++f) {
    if (!found.intersecting[f]) continue;
    const auto fv = mesh.face(f);
    Vec3 c = Vec3::Zero();
    double longest = 0;
    for (std::size_t i = 0; i < fv.size(); ++i) {
      c += mesh.positions[fv[i]];
      longest = std::max(longest, (mesh.positions[fv[(i + 1) % fv.size()]] - mesh.positions[fv[i]]).norm());
    }
    c /= static_cast<double>(fv.size());
    if (query.closest_point(c, longest).found()) {
      out.inherited[f] = 1;
      ++out.faces;
    }
  }
  return out;
}

} // namespace quadparam
