// Coarse mesh extraction M_B (§3.4, §5).
#include "poly_checks.h"
#include "quadparam/domain/coarse_mesh.h"
#include "quadparam/segment/constraints.h"
#include "quadparam/segment/normal_clustering.h"
#include "test_common.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

using namespace quadparam;

TEST_CASE("coarse mesh of the cube's normal regions is the cube", "[domain]") {
  const TriangleMesh cube = qptest::make_cube_grid(4);
  const MeshTopology topo = build_topology(cube);
  const NormalClustering nc = cluster_normals(cube, topo);
  const CoarseMesh cm = extract_coarse_mesh(cube, topo, nc.partition, {});
  CHECK(cm.mesh.n_faces() == 6);
  CHECK(cm.mesh.n_vertices() == 8);
  CHECK(cm.mesh.is_all_quads());
  CHECK(cm.edges.size() == 12);
  CHECK(cm.inserted_corners == 0);
  CHECK(cm.collapsed_edges == 0);
  for (int v = 0; v < cm.mesh.n_vertices(); ++v) {
    CHECK(cm.mesh.positions[v].cwiseAbs().minCoeff() == Approx(0.5)); // cube corners
    CHECK(cube.positions[cm.vertex_input[v]] == cm.mesh.positions[v]);
  }
  for (const auto& path : cm.edge_paths) CHECK(path.size() == 5); // 4 mesh edges per cube edge
  const auto t = qptest::poly_topology(cm.mesh);
  CHECK(t.manifold);
  CHECK(t.euler() == 2);
}

TEST_CASE("coarse mesh of an open cylinder tags its boundary", "[domain]") {
  const TriangleMesh cyl = qptest::make_open_cylinder(32, 8);
  const MeshTopology topo = build_topology(cyl);
  const Constraints cons = find_constraints(cyl, topo);
  const NormalClustering nc = cluster_normals(cyl, topo, {}, cons.corner_constrained);
  REQUIRE(nc.partition.n_regions == 8);
  const CoarseMesh cm = extract_coarse_mesh(cyl, topo, nc.partition, cons.corner_constrained);
  CHECK(cm.mesh.n_faces() == 8);
  CHECK(cm.mesh.n_vertices() == 16);
  CHECK(cm.mesh.sharp_edges.size() == 16);
  CHECK(cm.mesh.sharp_vertices.empty()); // the rim turns by 45 degrees at each corner
  for (auto t : cm.vertex_tagged) CHECK(t == 1);
  const auto t = qptest::poly_topology(cm.mesh);
  CHECK(t.manifold);
  CHECK(t.boundary_loops == 2);
  CHECK(t.euler() == 0);
}

TEST_CASE("corners are inserted where regions meet along a closed curve only", "[domain]") {
  // two hemispheres: no vertex where three regions meet
  const TriangleMesh sphere = qptest::make_icosphere(3);
  const MeshTopology topo = build_topology(sphere);
  std::vector<int> labels(sphere.triangles.size());
  for (std::size_t t = 0; t < labels.size(); ++t) {
    const auto& tri = sphere.triangles[t];
    labels[t] = (sphere.positions[tri[0]] + sphere.positions[tri[1]] + sphere.positions[tri[2]]).z() > 0 ? 0 : 1;
  }
  const Partition p = connected_pieces(topo, labels);
  REQUIRE(p.n_regions == 2);
  const CoarseMesh cm = extract_coarse_mesh(sphere, topo, p, {});
  CHECK(cm.natural_corners == 0);
  CHECK(cm.inserted_corners == 4);
  CHECK(cm.mesh.n_faces() == 2);
  CHECK(cm.mesh.is_all_quads());
  const auto t = qptest::poly_topology(cm.mesh);
  CHECK(t.manifold);
  CHECK(t.euler() == 2);
}

TEST_CASE("a non-disk region is rejected", "[domain]") {
  const TriangleMesh torus = qptest::make_torus(24, 12);
  const MeshTopology topo = build_topology(torus);
  CHECK_THROWS_AS(extract_coarse_mesh(torus, topo, Partition{std::vector<int>(torus.triangles.size(), 0), 1}, {}),
                  ProcessingError);
}

TEST_CASE("short collinear edges collapse, tagged vertices stay", "[domain]") {
  // flat grid 12x4 (cells i, j): A = left bottom, D = left top, B = right bottom, C = right top plus
  // the cell (6, 1): A, B, C meet at Q = (0.5, 0.25) and A, C, D at P = (0.5, 0.5), one row apart on
  // the straight line x = 0.5
  const TriangleMesh grid = qptest::make_grid(12, 4);
  const MeshTopology topo = build_topology(grid);
  std::vector<int> labels(grid.triangles.size());
  for (std::size_t t = 0; t < labels.size(); ++t) {
    const int i = static_cast<int>((t / 2) % 12), j = static_cast<int>((t / 2) / 12);
    if (i < 6) labels[t] = j < 2 ? 0 : 3;
    else labels[t] = (j >= 2 || (i == 6 && j == 1)) ? 2 : 1;
  }
  const Partition p = connected_pieces(topo, labels);
  REQUIRE(p.n_regions == 4);
  CoarseMeshOptions none;
  none.collinear_angle_deg = 0;
  const CoarseMesh a = extract_coarse_mesh(grid, topo, p, {}, none);
  const auto ta = qptest::poly_topology(a.mesh);
  CHECK(ta.manifold);
  CHECK(ta.euler() == 1);
  CHECK(a.collapsed_edges == 0);
  const CoarseMesh b = extract_coarse_mesh(grid, topo, p, {});
  const auto tb = qptest::poly_topology(b.mesh);
  CHECK(tb.manifold);
  CHECK(tb.euler() == 1);
  CHECK(b.collapsed_edges >= 1);
  CHECK(b.mesh.n_vertices() + b.collapsed_edges == a.mesh.n_vertices());
  // with the boundary tagged (constraints), the boundary corners never move
  const Constraints cons = find_constraints(grid, topo);
  const CoarseMesh c = extract_coarse_mesh(grid, topo, p, cons.corner_constrained);
  for (int v = 0; v < c.mesh.n_vertices(); ++v)
    if (c.vertex_tagged[v]) {
      const Vec3& q = c.mesh.positions[v];
      CHECK((q.x() < 1e-12 || q.x() > 1 - 1e-12 || q.y() < 1e-12 || q.y() > 1 - 1e-12));
    }
}

TEST_CASE("a border bent far from its chord gets a corner at its bend", "[domain]") {
  // flat grid 8x8 on the unit square: A = the cells i < 3, j < 5, B = the rest. A and B meet the
  // outside at (3/8, 0) and (0, 5/8) only; their border turns by 90 degrees at (3/8, 5/8), and
  // A's outer boundary at (0, 0)
  const TriangleMesh grid = qptest::make_grid(8, 8);
  const MeshTopology topo = build_topology(grid);
  std::vector<int> labels(grid.triangles.size());
  for (std::size_t t = 0; t < labels.size(); ++t) {
    const int i = static_cast<int>((t / 2) % 8), j = static_cast<int>((t / 2) / 8);
    labels[t] = i < 3 && j < 5 ? 0 : 1;
  }
  const Partition p = connected_pieces(topo, labels);
  REQUIRE(p.n_regions == 2);
  const int a_region = p.triangle_region[0];
  auto corners_of_a = [&](const CoarseMesh& cm) {
    std::vector<Vec3> out;
    for (int v : cm.mesh.face(a_region)) out.push_back(cm.mesh.positions[v]);
    return out;
  };
  auto has = [](const std::vector<Vec3>& pts, const Vec3& q) {
    return std::any_of(pts.begin(), pts.end(), [&](const Vec3& x) { return (x - q).norm() < 1e-9; });
  };
  const CoarseMesh bent = extract_coarse_mesh(grid, topo, p, {});
  const auto a = corners_of_a(bent);
  CHECK(a.size() == 4);
  CHECK(has(a, Vec3(0, 0, 0)));
  CHECK(has(a, Vec3(3.0 / 8, 0, 0)));
  CHECK(has(a, Vec3(3.0 / 8, 5.0 / 8, 0)));
  CHECK(has(a, Vec3(0, 5.0 / 8, 0)));
  const auto tb = qptest::poly_topology(bent.mesh);
  CHECK(tb.manifold);
  CHECK(tb.euler() == 1);
  CoarseMeshOptions off;
  off.max_arc_bend = 0;
  const CoarseMesh plain = extract_coarse_mesh(grid, topo, p, {}, off);
  CHECK_FALSE(has(corners_of_a(plain), Vec3(3.0 / 8, 5.0 / 8, 0)));
  CHECK(plain.inserted_corners < bent.inserted_corners);
}

TEST_CASE("a feature curve bowing into its face gets a corner, whatever its input edge lengths", "[domain]") {
  // A polar sector of 100 degrees in four bands: a flat fan r < 0.5 (region C) and ring r < 1 (A),
  // then a cone rising at 60 degrees (B: r < 1.5, D: r < 2). The border of A and B is the arc r = 1
  // in six input edges (0.29 long), a feature curve (dihedral 60 degrees) between two corners where
  // A and B meet the boundary; it bows 0.23 of its chord into A, less than two of its input edges.
  const int na = 6;
  const double span = 100.0 * std::numbers::pi / 180.0;
  const std::vector<double> radii = {0.0, 0.5, 1.0, 1.5, 2.0};
  const int band_region[4] = {2, 0, 1, 3};
  TriangleMesh m;
  auto vid = [&](int ring, int k) { return ring == 0 ? 0 : 1 + (ring - 1) * (na + 1) + k; };
  m.positions.push_back(Vec3::Zero());
  for (std::size_t ring = 1; ring < radii.size(); ++ring)
    for (int k = 0; k <= na; ++k) {
      const double a = span * k / na, r = radii[ring];
      m.positions.push_back(Vec3(r * std::cos(a), r * std::sin(a), std::max(0.0, r - 1.0) * std::sqrt(3.0)));
    }
  std::vector<int> labels;
  for (int k = 0; k < na; ++k) {
    m.triangles.push_back({vid(0, 0), vid(1, k), vid(1, k + 1)});
    labels.push_back(band_region[0]);
  }
  for (int ring = 1; ring + 1 < static_cast<int>(radii.size()); ++ring)
    for (int k = 0; k < na; ++k) {
      m.triangles.push_back({vid(ring, k), vid(ring + 1, k), vid(ring + 1, k + 1)});
      m.triangles.push_back({vid(ring, k), vid(ring + 1, k + 1), vid(ring, k + 1)});
      labels.push_back(band_region[ring]);
      labels.push_back(band_region[ring]);
    }
  const MeshTopology topo = build_topology(m);
  ConstraintOptions copt;
  copt.feature_angle_deg = 40;
  const Constraints cons = find_constraints(m, topo, copt);
  REQUIRE(cons.dihedral_edges == na);
  const Partition p = connected_pieces(topo, labels);
  REQUIRE(p.n_regions == 4);
  auto on_arc_middle = [&](const CoarseMesh& cm) {
    const Vec3 mid = m.positions[vid(2, na / 2)];
    for (const Vec3& q : cm.mesh.positions)
      if ((q - mid).norm() < 1e-9) return true;
    return false;
  };
  const CoarseMesh split = extract_coarse_mesh(m, topo, p, cons.corner_constrained);
  CHECK(on_arc_middle(split));
  const auto t = qptest::poly_topology(split.mesh);
  CHECK(t.manifold);
  CHECK(t.euler() == 1);
  // with the feature rule off it is judged as any other border, whose allowance for jagged input
  // edges keeps it whole
  CoarseMeshOptions off;
  off.max_feature_bend = 0;
  CHECK_FALSE(on_arc_middle(extract_coarse_mesh(m, topo, p, cons.corner_constrained, off)));
  // the same border without its crease is no feature curve: kept whole
  CHECK_FALSE(on_arc_middle(extract_coarse_mesh(m, topo, p, {})));
}

TEST_CASE("a constraint curve ending between two regions loses its last stretch, not a two-face corner", "[domain]") {
  // flat grid 8x8 on the unit square, A = the cells i < 4, B = the rest: their border is x = 0.5
  // from the bottom boundary to the top one. A feature curve of four edges runs up that border
  // from (0.5, 0) and ends at (0.5, 0.5), where only A and B meet.
  const TriangleMesh grid = qptest::make_grid(8, 8);
  const MeshTopology topo = build_topology(grid);
  std::vector<int> labels(grid.triangles.size());
  for (std::size_t t = 0; t < labels.size(); ++t) labels[t] = static_cast<int>((t / 2) % 8) < 4 ? 0 : 1;
  const Partition p = connected_pieces(topo, labels);
  REQUIRE(p.n_regions == 2);
  ConstraintOptions co;
  auto vid = [](int i, int j) { return j * 9 + i; };
  for (int j = 0; j < 4; ++j) co.feature_edges.push_back({vid(4, j), vid(4, j + 1)});
  const Constraints cons = find_constraints(grid, topo, co);
  REQUIRE(cons.explicit_edges == 4);
  const int end = vid(4, 4);
  auto faces_at = [](const CoarseMesh& cm, int input_vertex) {
    int v = -1;
    for (int i = 0; i < cm.mesh.n_vertices(); ++i)
      if (cm.vertex_input[i] == input_vertex) v = i;
    int n = 0;
    for (int f = 0; v >= 0 && f < cm.mesh.n_faces(); ++f)
      for (int k = 0; k < cm.mesh.face_size(f); ++k) n += cm.mesh.face(f)[k] == v ? 1 : 0;
    return v < 0 ? -1 : n;
  };
  auto interior_sharp = [](const CoarseMesh& cm) {
    int n = 0;
    for (std::size_t e = 0; e < cm.edges.size(); ++e) {
      const Vec3 a = cm.mesh.positions[cm.edges[e][0]], b = cm.mesh.positions[cm.edges[e][1]];
      n += cm.edge_sharp[e] && std::abs(a.x() - 0.5) < 1e-12 && std::abs(b.x() - 0.5) < 1e-12 ? 1 : 0;
    }
    return n;
  };
  CoarseMeshOptions off;
  off.retract_dangling_curves = false;
  const CoarseMesh before = extract_coarse_mesh(grid, topo, p, cons.corner_constrained, off);
  CHECK(faces_at(before, end) == 2); // the free end: a corner of both faces, a straight angle in each
  CHECK(interior_sharp(before) == 1);
  CHECK(before.retracted_curve_edges == 0);
  const CoarseMesh after = extract_coarse_mesh(grid, topo, p, cons.corner_constrained);
  CHECK(after.retracted_curve_edges == 4);
  CHECK(faces_at(after, end) == -1);
  CHECK(interior_sharp(after) == 0);
  for (int f = 0; f < after.mesh.n_faces(); ++f) CHECK(after.mesh.face_size(f) == 4);
  const auto t = qptest::poly_topology(after.mesh);
  CHECK(t.manifold);
  CHECK(t.euler() == 1);
}

TEST_CASE("two T-junctions on opposite sides of a feature curve merge into one corner of four faces", "[domain]") {
  // flat grid 12x4 on the unit square with a feature curve along y = 0.5. Below it A = the cells
  // i < 6 and B = the rest; above it H = i < 2, C = 2 <= i < 7, D = 7 <= i < 10, G = the rest. The
  // border of A and B meets the curve at P = (6/12, 0.5), that of C and D at Q = (7/12, 0.5): each
  // a straight angle in the face across the curve (C at P, B at Q), 1/12 apart.
  const TriangleMesh grid = qptest::make_grid(12, 4);
  const MeshTopology topo = build_topology(grid);
  std::vector<int> labels(grid.triangles.size());
  for (std::size_t t = 0; t < labels.size(); ++t) {
    const int i = static_cast<int>((t / 2) % 12), j = static_cast<int>((t / 2) / 12);
    if (j < 2) labels[t] = i < 6 ? 0 : 1;
    else labels[t] = i < 2 ? 2 : i < 7 ? 3 : i < 10 ? 4 : 5;
  }
  const Partition p = connected_pieces(topo, labels);
  REQUIRE(p.n_regions == 6);
  ConstraintOptions co;
  for (int i = 0; i < 12; ++i) co.feature_edges.push_back({2 * 13 + i, 2 * 13 + i + 1});
  const Constraints cons = find_constraints(grid, topo, co);
  REQUIRE(cons.explicit_edges == 12);
  // face corners at vertex v (all if v < 0) with an angle above 160 degrees
  auto straight_corners = [](const CoarseMesh& cm, int v) {
    int n = 0;
    for (int f = 0; f < cm.mesh.n_faces(); ++f) {
      const auto fv = cm.mesh.face(f);
      const int m = static_cast<int>(fv.size());
      for (int k = 0; k < m; ++k) {
        if (v >= 0 && fv[k] != v) continue;
        const Vec3 u = (cm.mesh.positions[fv[(k + m - 1) % m]] - cm.mesh.positions[fv[k]]).normalized();
        const Vec3 w = (cm.mesh.positions[fv[(k + 1) % m]] - cm.mesh.positions[fv[k]]).normalized();
        n += std::acos(std::clamp(u.dot(w), -1.0, 1.0)) * 180 / std::numbers::pi > 160 ? 1 : 0;
      }
    }
    return n;
  };
  auto faces_at = [](const CoarseMesh& cm, int v) {
    int n = 0;
    for (int f = 0; f < cm.mesh.n_faces(); ++f)
      for (int k = 0; k < cm.mesh.face_size(f); ++k) n += cm.mesh.face(f)[k] == v ? 1 : 0;
    return n;
  };
  auto on_curve = [](const Vec3& q) { return std::abs(q.y() - 0.5) < 1e-12; };
  CoarseMeshOptions off;
  off.collapse_along_curves = false;
  const CoarseMesh before = extract_coarse_mesh(grid, topo, p, cons.corner_constrained, off);
  // P, Q, and the ends of the borders of A and H (in A), of D and G (in B)
  CHECK(straight_corners(before, -1) == 4);
  const CoarseMesh after = extract_coarse_mesh(grid, topo, p, cons.corner_constrained);
  CHECK(after.collapsed_edges == before.collapsed_edges + 1);
  CHECK(after.mesh.n_vertices() == before.mesh.n_vertices() - 1);
  CHECK(straight_corners(after, -1) == 2);
  int merged = -1;
  for (int v = 0; v < after.mesh.n_vertices(); ++v) {
    const Vec3& q = after.mesh.positions[v];
    if (on_curve(q) && (std::abs(q.x() - 6.0 / 12) < 1e-12 || std::abs(q.x() - 7.0 / 12) < 1e-12)) {
      CHECK(merged < 0);
      merged = v;
    }
  }
  REQUIRE(merged >= 0);
  CHECK(faces_at(after, merged) == 4);
  CHECK(straight_corners(after, merged) == 0);
  CHECK(after.vertex_tagged[merged] == 1);
  // the curve stays where it was: its coarse edges' paths still cover y = 0.5 from end to end
  double along = 0;
  for (std::size_t e = 0; e < after.edges.size(); ++e) {
    if (!after.edge_sharp[e] || !on_curve(after.mesh.positions[after.edges[e][0]]) ||
        !on_curve(after.mesh.positions[after.edges[e][1]]))
      continue;
    const auto& path = after.edge_paths[e];
    for (std::size_t k = 0; k + 1 < path.size(); ++k) {
      CHECK(on_curve(grid.positions[path[k]]));
      along += (grid.positions[path[k + 1]] - grid.positions[path[k]]).norm();
    }
  }
  CHECK(along == Approx(1.0));
  const auto t = qptest::poly_topology(after.mesh);
  CHECK(t.manifold);
  CHECK(t.euler() == 1);
}
