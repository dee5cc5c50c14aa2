// Self-intersection count of a polygon mesh (quality report, §6): triangle edges cast as segments
// against the mesh itself; see self_intersection.h.
#include "quadparam/metrics/self_intersection.h"

#include "quadparam/mesh/surface_query.h"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <unordered_map>
#include <vector>

namespace quadparam {

SelfIntersections count_self_intersections(const PolyMesh& mesh, const SelfIntersectionOptions& options) {
  SelfIntersections out;
  TriangleMesh tm;
  tm.positions = mesh.positions;
  std::vector<int> tri_face;
  for (int f = 0; f < mesh.n_faces(); ++f) {
    const auto fv = mesh.face(f);
    for (int v : fv)
      if (v < 0 || v >= mesh.n_vertices()) throw std::invalid_argument("count_self_intersections: vertex index out of range");
    for (std::size_t k = 1; k + 1 < fv.size(); ++k) {
      tm.triangles.push_back({fv[0], fv[k], fv[k + 1]});
      tri_face.push_back(f);
    }
  }
  if (tm.triangles.empty()) return out;
  const SurfaceQuery query(tm);
  // Face f shares a vertex with triangle t's face: compared through the polygons' vertex lists.
  auto shares_vertex = [&](int f, int g) {
    if (f == g) return true;
    for (int a : mesh.face(f))
      for (int b : mesh.face(g))
        if (a == b) return true;
    return false;
  };
  const double m = std::clamp(options.end_margin, 0.0, 0.25);
  // Segments: every polygon edge once (an interior edge is cast from the face where it runs from
  // the smaller vertex index to the larger, a boundary edge from its only face) and each polygon's
  // fan diagonals.
  std::unordered_map<std::uint64_t, int> directed; // directed polygon edge -> its face
  directed.reserve(mesh.face_vertices.size() * 2);
  auto key = [](int a, int b) { return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b); };
  for (int f = 0; f < mesh.n_faces(); ++f) {
    const auto fv = mesh.face(f);
    for (std::size_t i = 0; i < fv.size(); ++i) directed.emplace(key(fv[i], fv[(i + 1) % fv.size()]), f);
  }
  std::vector<Ray> rays;
  std::vector<int> ray_face, ray_twin; // the faces that contain the segment (twin -1: none)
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
      const auto twin = directed.find(key(b, a));
      if (twin == directed.end()) add(f, -1, a, b);
      else if (a < b) add(f, twin->second, a, b);
    }
    for (std::size_t k = 2; k + 1 < fv.size(); ++k) add(f, -1, fv[0], fv[k]);
  }
  out.edges_tested = static_cast<long long>(rays.size());
  std::vector<char> hit_face(static_cast<std::size_t>(mesh.n_faces()), 0);
  std::vector<RayHit> hits(rays.size());
  std::vector<std::size_t> active(rays.size());
  for (std::size_t i = 0; i < active.size(); ++i) active[i] = i;
  std::vector<Ray> batch;
  std::vector<RayHit> batch_hits;
  for (int pass = 0; pass <= options.max_skips && !active.empty(); ++pass) {
    batch.resize(active.size());
    batch_hits.assign(active.size(), RayHit{});
    for (std::size_t j = 0; j < active.size(); ++j) batch[j] = rays[active[j]];
    query.intersect(batch, batch_hits);
    std::vector<std::size_t> again;
    for (std::size_t j = 0; j < active.size(); ++j) {
      const RayHit& h = batch_hits[j];
      if (!h.hit()) continue;
      const std::size_t i = active[j];
      const int g = tri_face[static_cast<std::size_t>(h.triangle)];
      for (int f : {ray_face[i], ray_twin[i]}) // each face containing the segment crosses g
        if (f >= 0 && !shares_vertex(f, g)) {
          hit_face[static_cast<std::size_t>(f)] = 1;
          hit_face[static_cast<std::size_t>(g)] = 1;
        }
      // Go on past the hit: the segment may pierce further faces.
      const double next = h.t + 1e-9;
      if (next < rays[i].tfar) {
        rays[i].tnear = next;
        again.push_back(i);
      }
    }
    active.swap(again);
  }
  for (char c : hit_face) out.faces += c != 0;
  return out;
}

} // namespace quadparam
