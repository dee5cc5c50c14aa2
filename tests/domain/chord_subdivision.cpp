// Chord subdivision of the quadrangulated coarse mesh (elongated quads split along their chords,
// before the Catmull-Clark step of §4.1).
#include "poly_checks.h"
#include "quadparam/domain/build_domain.h"
#include "quadparam/domain/chord_subdivision.h"
#include "quadparam/mesh/load.h"
#include "quadparam/metrics/quad_quality.h"
#include "quadparam/segment/constraints.h"
#include "quadparam/segment/normal_clustering.h"
#include "test_common.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <map>

using namespace quadparam;

namespace {
struct Stages {
  CoarseMesh coarse;
  Quadrangulation quads;
};

// M_B of an open cylinder's eight normal regions (wedges) and its quadrangulation
Stages cylinder_stages(const TriangleMesh& cyl) {
  const MeshTopology topo = build_topology(cyl);
  const Constraints cons = find_constraints(cyl, topo);
  const NormalClustering nc = cluster_normals(cyl, topo, {}, cons.corner_constrained);
  Stages s;
  s.coarse = extract_coarse_mesh(cyl, topo, nc.partition, cons.corner_constrained);
  s.quads = quadrangulate(s.coarse.mesh);
  return s;
}

// every edge in one or two faces, used once in each direction
bool conforming(const PolyMesh& m) {
  std::map<std::pair<int, int>, int> directed;
  for (int f = 0; f < m.n_faces(); ++f) {
    const auto fv = m.face(f);
    for (std::size_t k = 0; k < fv.size(); ++k)
      if (++directed[{fv[k], fv[(k + 1) % fv.size()]}] > 1) return false;
  }
  return true;
}
} // namespace

TEST_CASE("a tall cylinder's wedges split along their chord, conforming, the new points on the walls", "[domain]") {
  // radius 0.5, height 1: the eight wedges are 0.39 wide, about 2.5 times as high
  const TriangleMesh cyl = qptest::make_open_cylinder(32, 8);
  const Stages s = cylinder_stages(cyl);
  REQUIRE(s.coarse.mesh.n_faces() == 8);
  REQUIRE(s.quads.mesh.n_faces() == 8);
  const Quadrangulation q = subdivide_chords(cyl, s.coarse, s.quads);
  CHECK(q.subdivided_chords == 1);
  CHECK(q.mesh.n_faces() == 24);
  CHECK(q.quads == 24);
  REQUIRE(q.mesh.n_vertices() == 16 + 16);
  REQUIRE(q.face_parent.size() == 24u);
  for (int f = 0; f < 8; ++f) CHECK(std::count(q.face_parent.begin(), q.face_parent.end(), f) == 3);
  CHECK(conforming(q.mesh));
  const auto t = qptest::poly_topology(q.mesh);
  CHECK(t.manifold);
  CHECK(t.euler() == 0);
  CHECK(t.boundary_loops == 2);
  // the new vertices: two on each of the eight vertical edges, at a third and two thirds of the
  // height, on the cylinder; the rims (constraint edges) are not split
  REQUIRE(q.vertex_coarse_edge.size() == 32u);
  REQUIRE(q.vertex_edge_t.size() == 32u);
  for (int v = 0; v < 16; ++v) CHECK(q.vertex_coarse_edge[v] == -1);
  for (int v = 16; v < 32; ++v) {
    const int e = q.vertex_coarse_edge[v];
    REQUIRE(e >= 0);
    CHECK_FALSE(s.coarse.edge_sharp[e]);
    CHECK((std::abs(q.vertex_edge_t[v] - 1.0 / 3) < 1e-9 || std::abs(q.vertex_edge_t[v] - 2.0 / 3) < 1e-9));
    // on the edge's input path (an input edge of the cylinder), at that fraction of its length
    const auto& path = s.coarse.edge_paths[e];
    const Vec3& p = q.mesh.positions[v];
    double total = 0, at = -1;
    for (std::size_t k = 0; k + 1 < path.size(); ++k) {
      const Vec3 a = cyl.positions[path[k]], b = cyl.positions[path[k + 1]];
      const double len = (b - a).norm(), u = (p - a).dot(b - a) / (len * len);
      if (at < 0 && u >= -1e-12 && u <= 1 + 1e-12 && (a + u * (b - a) - p).norm() < 1e-9) at = total + u * len;
      total += len;
    }
    REQUIRE(at >= 0);
    CHECK(at / total == Approx(q.vertex_edge_t[v]));
  }
  CHECK(q.mesh.sharp_edges.size() == 16u);
  CHECK(q.mesh.sharp_vertices == s.quads.mesh.sharp_vertices);
  // off, or a short cylinder: nothing changes
  ChordSubdivisionOptions off;
  off.min_ratio = 0;
  const Quadrangulation same = subdivide_chords(cyl, s.coarse, s.quads, off);
  CHECK(same.mesh.face_vertices == s.quads.mesh.face_vertices);
  CHECK(same.vertex_coarse_edge.empty());
  const TriangleMesh coin = qptest::make_open_cylinder(32, 2, 0.5, 0.4);
  const Stages c = cylinder_stages(coin);
  const Quadrangulation qc = subdivide_chords(coin, c.coarse, c.quads);
  CHECK(qc.subdivided_chords == 0);
  CHECK(qc.mesh.positions == c.quads.mesh.positions);
}

TEST_CASE("the wedges' chord is split into the pieces that bring its quads closest to square", "[domain]") {
  for (const auto& [height, pieces] : {std::pair{1.0, 3}, std::pair{2.0, 5}, std::pair{4.0, 10}}) {
    INFO("height " << height);
    const TriangleMesh cyl = qptest::make_open_cylinder(32, 16, 0.5, height);
    const Stages s = cylinder_stages(cyl);
    REQUIRE(s.quads.mesh.n_faces() == 8);
    const Quadrangulation q = subdivide_chords(cyl, s.coarse, s.quads);
    CHECK(q.mesh.n_faces() == 8 * pieces);
    CHECK(conforming(q.mesh));
  }
}

TEST_CASE("pipe: the walls' chords run through sliver triangles and wedges, M_H0 close to square", "[domain][shared]") {
  // pipe.obj's walls are needle triangles from rim to rim: its normal regions are full-height
  // strips, quadrangulated into long quads, sliver triangles and wedges (two long sides adjacent)
  const TriangleMesh pipe = load_mesh(qptest::shared_data("pipe.obj").string()).mesh;
  const Domain d = build_domain(pipe);
  DomainOptions whole;
  whole.chords.min_ratio = 0;
  const Domain w = build_domain(pipe, whole);
  // measured: mean shape number 2.023 -> 1.088, regular vertices 0.862 -> 0.948, 138 -> 482 quads
  CHECK(d.stats.subdivided_chords == 2);
  CHECK(w.stats.subdivided_chords == 0);
  const QuadQuality qd = measure_quad_quality(d.base), qw = measure_quad_quality(w.base);
  INFO("mean shape number " << qw.shape_mean << " -> " << qd.shape_mean);
  CHECK(qw.shape_mean > 1.8);
  CHECK(qd.shape_mean <= 1.15);
  CHECK(qd.regular_fraction >= qw.regular_fraction);
  CHECK(d.coarse.n_faces() == w.coarse.n_faces());
  REQUIRE(d.base.is_all_quads());
  const auto t = qptest::poly_topology(d.base);
  CHECK(t.manifold);
  CHECK(t.genus == 1);
  CHECK(t.boundary_loops == 0);
  // every M_H0 face still belongs to its region
  REQUIRE(static_cast<int>(d.base_face_region.size()) == d.base.n_faces());
  for (std::size_t tri = 0; tri < pipe.triangles.size(); ++tri)
    CHECK(d.base_face_region[d.triangle_base_face[tri]] == d.triangle_region[tri]);
}
