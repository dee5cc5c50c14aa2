// build_domain end to end on procedural meshes: cube (seed Fig. 10), open cylinder, bad input,
// determinism at 1 and 2 threads, constraints (a box with feature curves: no degenerate quads).
#include "poly_checks.h"
#include "quadparam/domain/build_domain.h"
#include "quadparam/mesh/load.h"
#include "quadparam/mesh/refine.h"
#include "quadparam/mesh/surface_query.h"
#include "quadparam/metrics/quad_quality.h"
#include "test_common.h"

#include <catch2/catch.hpp>
#include <tbb/global_control.h>

#include <algorithm>
#include <random>
#include <string>

using namespace quadparam;

namespace {
void check_valid(const TriangleMesh& mesh, const Domain& d) {
  const TopologySummary in = summarize_topology(mesh, build_topology(mesh));
  REQUIRE(d.base.is_all_quads());
  const auto t = qptest::poly_topology(d.base);
  CHECK(t.manifold);
  CHECK(t.genus == in.genus);
  CHECK(t.components == in.components);
  CHECK(t.boundary_loops == in.boundary_loops);
  REQUIRE(d.triangle_region.size() == mesh.triangles.size());
  REQUIRE(d.triangle_base_face.size() == mesh.triangles.size());
  REQUIRE(static_cast<int>(d.base_face_region.size()) == d.base.n_faces());
  for (std::size_t tri = 0; tri < mesh.triangles.size(); ++tri) {
    REQUIRE(d.triangle_region[tri] >= 0);
    REQUIRE(d.triangle_region[tri] < d.coarse.n_faces());
    REQUIRE(d.triangle_base_face[tri] >= 0);
    CHECK(d.base_face_region[d.triangle_base_face[tri]] == d.triangle_region[tri]);
  }
  // every region a disk
  const MeshTopology topo = build_topology(mesh);
  const ShapeTest st = test_shapes(mesh, topo, Partition{d.triangle_region, d.coarse.n_faces()}, face_normals(mesh));
  for (const RegionShape& r : st.regions) CHECK(r.disk);
  CHECK(d.base_curves.size() == d.base.sharp_edges.size());
  for (const ConstraintCurve& c : d.base_curves) CHECK(c.points.size() >= 2);
}
} // namespace

TEST_CASE("cube: six coarse faces straight from normal clustering", "[domain]") {
  const TriangleMesh cube = qptest::make_cube_grid(4);
  const Domain d = build_domain(cube);
  CHECK(d.stats.normal_regions == 6);
  CHECK(d.stats.passed_shape_test);
  CHECK(d.stats.spatial_generators == 0);
  CHECK(d.coarse.n_faces() == 6);
  CHECK(d.coarse.n_vertices() == 8);
  CHECK(d.coarse.is_all_quads());
  CHECK(d.stats.triangles_after_quadrangulation == 0);
  CHECK(d.base.n_faces() == 24);
  CHECK(d.base.n_vertices() == 26);
  const QuadQuality q = measure_quad_quality(d.base);
  CHECK(q.irregular_vertices == 8);
  CHECK(q.valence_histogram.at(3) == 8);
  CHECK(q.valence_histogram.at(4) == 18);
  check_valid(cube, d);
  for (std::size_t t = 0; t < cube.triangles.size(); ++t) CHECK(d.triangle_region[t] == d.triangle_region[t]);
  for (int s : region_sizes(Partition{d.triangle_region, 6})) CHECK(s == 32);
}

TEST_CASE("open cylinder: eight wedges, all regular, boundary curves", "[domain]") {
  const TriangleMesh cyl = qptest::make_open_cylinder(32, 8);
  const Domain d = build_domain(cyl);
  CHECK(d.stats.passed_shape_test);
  CHECK(d.coarse.n_faces() == 8);
  CHECK(d.coarse.n_vertices() == 16);
  CHECK(d.coarse.sharp_edges.size() == 16);
  // each wedge (0.39 wide, 1 high) is split in three along its one chord round the cylinder:
  // 8 x 3 quads, then the Catmull-Clark step
  CHECK(d.stats.subdivided_chords == 1);
  CHECK(d.base.n_faces() == 96);
  CHECK(d.base.n_vertices() == 112);
  CHECK(d.base.sharp_edges.size() == 32);
  CHECK(d.base_curves.size() == 32);
  DomainOptions whole;
  whole.chords.min_ratio = 0;
  const Domain w = build_domain(cyl, whole);
  CHECK(w.stats.subdivided_chords == 0);
  CHECK(w.base.n_faces() == 32);
  CHECK(w.base.n_vertices() == 48);
  CHECK(measure_quad_quality(d.base).shape_mean < measure_quad_quality(w.base).shape_mean);
  const QuadQuality q = measure_quad_quality(d.base);
  CHECK(q.irregular_vertices == 0);
  CHECK(q.regular_fraction == 1.0);
  check_valid(cyl, d);
  // boundary curves lie on the rims: |z| = 0.5, radius 0.5
  for (const ConstraintCurve& c : d.base_curves)
    for (const Vec3& p : c.points) {
      CHECK(std::abs(p.z()) == Approx(0.5));
      CHECK(std::hypot(p.x(), p.y()) <= 0.5 + 1e-9);
      CHECK(std::hypot(p.x(), p.y()) >= 0.5 * std::cos(M_PI / 32) - 1e-9);
    }
  for (const Vec3& p : d.base.positions) CHECK(std::hypot(p.x(), p.y()) == Approx(0.5).margin(0.01));
}

TEST_CASE("caps triangulated as fans keep the same small domain however fine their rims", "[domain]") {
  // R2 (§6) measures a boundary curve's distance from its coarse edge in edge lengths and, since
  // 2048-edge rims, never less than a tenth of the chord: a cap's 45-degree rim arc (sagitta 0.10
  // of the chord) passes at any rim resolution. In edge lengths alone it failed from about 512
  // rim edges on, and every split of a fan is a set of wedges meeting at its centre: 1024 rim
  // edges gave 300 coarse faces and a vertex of valence 153, 2048 gave 2007 and 971.
  for (const int n : {64, 1024, 2048}) {
    const TriangleMesh cyl = qptest::make_fan_cylinder(n);
    const Domain d = build_domain(cyl);
    INFO(n << " rim edges: " << d.coarse.n_faces() << " coarse faces");
    CHECK(d.coarse.n_faces() == 10); // eight wall strips of the cube directions, two octagonal caps
    const QuadQuality q = measure_quad_quality(d.base);
    REQUIRE_FALSE(q.valence_histogram.empty());
    CHECK(q.valence_histogram.rbegin()->first <= 4);
    check_valid(cyl, d);
  }
  // without the floor the 1024-edge caps fall apart again (what the floor is for)
  DomainOptions edge_lengths_only;
  edge_lengths_only.shape.boundary_chord_fraction = 0;
  CHECK(build_domain(qptest::make_fan_cylinder(1024), edge_lengths_only).coarse.n_faces() > 100);
}

TEST_CASE("a cone keeps its eight wedges however many sides it has", "[domain]") {
  // The wedges of the cone's side along the diagonal cube directions have their bounding-box
  // centre off the surface; measured from it, R3's flatness failed them (and not the wedges along
  // the axes) and the cleanup split the fan round the apex: 1024 sides gave 448 coarse faces, an
  // apex of valence 435 and 642 flipped faces at the finest level.
  for (const int n : {64, 1024}) {
    const TriangleMesh cone = qptest::make_cone(n);
    const Domain d = build_domain(cone);
    INFO(n << " sides");
    CHECK(d.stats.passed_shape_test);
    CHECK(d.coarse.n_faces() == 9); // eight wedges meeting at the apex, the octagonal base
    const QuadQuality q = measure_quad_quality(d.base);
    CHECK(q.valence_histogram.rbegin()->first == 8);
    check_valid(cone, d);
  }
}

TEST_CASE("torus and sphere give valid domains", "[domain]") {
  for (const TriangleMesh& m : {qptest::make_torus(64, 32), qptest::make_icosphere(4)}) {
    const Domain d = build_domain(m);
    check_valid(m, d);
    const QuadQuality q = measure_quad_quality(d.base);
    CHECK(q.regular_fraction >= 0.7);
  }
}

TEST_CASE("domain is identical at 1 and 2 threads", "[domain]") {
  const TriangleMesh m = qptest::make_torus(96, 48);
  Domain a, b;
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 1);
    a = build_domain(m);
  }
  {
    tbb::global_control g(tbb::global_control::max_allowed_parallelism, 2);
    b = build_domain(m);
  }
  CHECK(a.coarse.positions == b.coarse.positions);
  CHECK(a.coarse.face_vertices == b.coarse.face_vertices);
  CHECK(a.base.positions == b.base.positions);
  CHECK(a.base.face_vertices == b.base.face_vertices);
  CHECK(a.triangle_region == b.triangle_region);
  CHECK(a.triangle_base_face == b.triangle_base_face);
  DomainOptions other;
  other.seed = 12345;
  const Domain c = build_domain(m, other);
  check_valid(m, c);
}

TEST_CASE("domain over the caller's surface queries equals the one that builds its own", "[domain]") {
  const TriangleMesh m = qptest::make_torus(64, 32);
  const Domain a = build_domain(m);
  const SurfaceQuery surface(m);
  const Domain b = build_domain(m, surface);
  CHECK(a.coarse.positions == b.coarse.positions);
  CHECK(a.base.positions == b.base.positions);
  CHECK(a.base.face_vertices == b.base.face_vertices);
  CHECK(a.triangle_base_face == b.triangle_base_face);
}

TEST_CASE("target patches steers the number of coarse faces", "[domain]") {
  const TriangleMesh m = qptest::make_icosphere(5);
  DomainOptions opt;
  opt.target_patches = 40;
  const Domain a = build_domain(m, opt);
  opt.target_patches = 160;
  const Domain b = build_domain(m, opt);
  check_valid(m, a);
  check_valid(m, b);
  CHECK(b.coarse.n_faces() > 2 * a.coarse.n_faces());
}

TEST_CASE("feature constraints become sharp coarse edges", "[domain]") {
  const TriangleMesh cube = qptest::make_cube_grid(6);
  DomainOptions opt;
  opt.feature_angle_deg = 45;
  const Domain d = build_domain(cube, opt);
  CHECK(d.stats.constraint_edges == 12 * 6); // 12 cube edges x 6 mesh edges
  CHECK(d.coarse.sharp_edges.size() == 12);
  CHECK(d.coarse.sharp_vertices.size() == 8); // three curves meet at every corner
  check_valid(cube, d);
}

TEST_CASE("box with feature constraints and more patches than sides: no degenerate quad", "[domain]") {
  // The twelve cube edges are constraint curves; with more patches than sides, region borders meet
  // the curves at T-junctions, so the regions across have corners of 180 degrees along a straight
  // curve (tagged, never collapsed). A piece of the quadrangulation with such a corner made M_H0
  // quads of zero area (shape number 2.5e5).
  for (const auto& [n, target] :
       {std::pair{12, 40}, std::pair{12, 60}, std::pair{12, 80}, std::pair{16, 40}}) {
    INFO("grid " << n << ", target " << target);
    const TriangleMesh cube = qptest::make_cube_grid(n);
    DomainOptions opt;
    opt.feature_angle_deg = 40;
    opt.target_patches = target;
    const Domain d = build_domain(cube, opt);
    check_valid(cube, d);
    CHECK(d.coarse.n_faces() > 6);
    const QuadQuality q = measure_quad_quality(d.base);
    CHECK(q.shape_max < 10);
    CHECK(q.shape_mean < 1.5);
    for (int f = 0; f < d.base.n_faces(); ++f) {
      const auto fv = d.base.face(f);
      const auto& p = d.base.positions;
      // every corner turns the same way as the outward normal (positive area, nothing folded)
      const Vec3 c = 0.25 * (p[fv[0]] + p[fv[1]] + p[fv[2]] + p[fv[3]]);
      for (int i = 0; i < 4; ++i) {
        const Vec3 a = p[fv[(i + 1) % 4]] - p[fv[i]], b = p[fv[(i + 3) % 4]] - p[fv[i]];
        CHECK(a.cross(b).dot(c) > 1e-4 * (a.squaredNorm() + b.squaredNorm()));
      }
    }
    // constraint vertices stay on the cube's edges
    for (const auto& e : d.base.sharp_edges)
      for (int v : e) {
        int on_face = 0;
        for (int k = 0; k < 3; ++k)
          on_face += std::abs(std::abs(d.base.positions[v][k]) - 0.5) < 1e-9 ? 1 : 0;
        CHECK(on_face >= 2);
      }
  }
}

TEST_CASE("bad input gives a valid domain or a ProcessingError", "[domain]") {
  SECTION("empty") { CHECK_THROWS_AS(build_domain(TriangleMesh{}), ProcessingError); }
  SECTION("single triangle") {
    TriangleMesh m;
    m.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    m.triangles = {{0, 1, 2}};
    const Domain d = build_domain(m);
    check_valid(m, d);
    CHECK(d.coarse.n_faces() == 1);
    CHECK(d.base.n_faces() == 3);
  }
  SECTION("flat sheet") {
    const TriangleMesh m = qptest::make_grid(40, 40);
    const Domain d = build_domain(m);
    check_valid(m, d);
  }
  SECTION("needle-only strip") {
    TriangleMesh m = qptest::make_grid(200, 1);
    for (Vec3& p : m.positions) p.y() *= 1e-4;
    const Domain d = build_domain(m);
    check_valid(m, d);
  }
  SECTION("zero-area triangles") {
    TriangleMesh m = qptest::make_grid(8, 8);
    for (Vec3& p : m.positions) p.y() = 0; // every triangle collapses to a segment
    try {
      const Domain d = build_domain(m);
      CHECK(d.base.is_all_quads());
    } catch (const ProcessingError&) {
      SUCCEED("clear processing error");
    }
  }
  SECTION("hundreds of tiny components") {
    TriangleMesh m;
    for (int k = 0; k < 300; ++k) {
      const TriangleMesh t = qptest::make_tetrahedron();
      const int base = static_cast<int>(m.positions.size());
      for (const Vec3& p : t.positions) m.positions.push_back(p + Vec3(3.0 * (k % 20), 3.0 * (k / 20), 0));
      for (const auto& tri : t.triangles) m.triangles.push_back({tri[0] + base, tri[1] + base, tri[2] + base});
    }
    const Domain d = build_domain(m);
    check_valid(m, d);
    CHECK(d.coarse.n_faces() >= 300 * 2);
  }
}

TEST_CASE("evening out the quads lowers their shape numbers and keeps corners and topology", "[domain]") {
  for (const TriangleMesh& m : {qptest::make_torus(64, 32), qptest::make_icosphere(4)}) {
    DomainOptions off_options;
    off_options.base.shape_passes = 0;
    const Domain off = build_domain(m, off_options);
    const Domain on = build_domain(m);
    check_valid(m, on);
    REQUIRE(on.base.face_vertices == off.base.face_vertices);
    REQUIRE(on.base.n_vertices() == off.base.n_vertices());
    const QuadQuality q_off = measure_quad_quality(off.base), q_on = measure_quad_quality(on.base);
    CHECK(q_on.shape_mean < q_off.shape_mean - 0.005);
    CHECK(q_on.shape_max <= 1.1 * q_off.shape_max);
    // the children of M_B's corners stay put (at least as many vertices as M_B has corners keep
    // their place); others move
    int moved = 0;
    for (int v = 0; v < on.base.n_vertices(); ++v) moved += on.base.positions[v] != off.base.positions[v];
    CHECK(moved > 0);
    CHECK(on.base.n_vertices() - moved >= on.coarse.n_vertices());
    // every vertex on the input
    const SurfaceQuery q(m);
    const double diag = bounding_box_diagonal(m.positions);
    for (const Vec3& p : on.base.positions) CHECK(q.closest_point_near(p).distance < 1e-9 * diag);
  }
}

// CoarseMeshOptions::crease_border_deg: the normal clustering puts the cube's region borders on its
// edges; each border runs along input edges at 90 degrees, so it becomes a constraint edge (§5) and
// the domain keeps the cube's edges sharp, with no feature angle given.
TEST_CASE("region borders on input creases become constraint edges", "[domain]") {
  const TriangleMesh cube = qptest::make_cube_grid(4);
  const Domain d = build_domain(cube);
  CHECK(d.stats.crease_borders == 12);
  CHECK(d.stats.constraint_edges == 0); // no dihedral or explicit constraint was asked for
  CHECK(d.coarse.sharp_edges.size() == 12);
  CHECK(d.coarse.sharp_vertices.size() == 8); // three creases meet at every corner
  CHECK(d.base.sharp_edges.size() == 24);
  check_valid(cube, d);
  // every curve runs along the cube's edges: two of its coordinates at +-0.5
  for (const ConstraintCurve& c : d.base_curves)
    for (const Vec3& p : c.points) {
      int on_face = 0;
      for (int k = 0; k < 3; ++k) on_face += std::abs(std::abs(p[k]) - 0.5) < 1e-9 ? 1 : 0;
      CHECK(on_face >= 2);
    }
  DomainOptions off;
  off.coarse.crease_border_deg = 0;
  const Domain plain = build_domain(cube, off);
  CHECK(plain.stats.crease_borders == 0);
  CHECK(plain.coarse.sharp_edges.empty());
  CHECK(plain.base.sharp_edges.empty());
  // a crease flatter than the threshold stays smooth: the icosphere's borders bend by a few degrees
  const Domain sphere = build_domain(qptest::make_icosphere(3));
  CHECK(sphere.stats.crease_borders == 0);
}

TEST_CASE("a polygon soup is refused before the stages spend quadratic time on it", "[domain]") {
  const TriangleMesh soup = qptest::make_noisy_sphere();
  try {
    build_domain(soup);
    FAIL("no ProcessingError");
  } catch (const ProcessingError& e) {
    CHECK(std::string(e.what()).find("polygon soup") != std::string::npos);
  }
  // with the check off the stages run (slowly) and still give a valid result or a ProcessingError
  DomainOptions off;
  off.max_query_visits = 0;
  try {
    const Domain d = build_domain(soup, off);
    CHECK(d.base.is_all_quads());
  } catch (const ProcessingError&) {
  }
}

TEST_CASE("a low-polygon input keeps the domain of its split copy, a fine one its own", "[domain]") {
  // a 192-triangle torus: its own regions are a handful of triangles each (cut across the shape);
  // the copy split three times (12288 triangles) gives the domain that is kept
  const TriangleMesh torus = qptest::make_torus(12, 8);
  const SurfaceQuery surface(torus);
  RefinedMesh split = refine_mesh(torus);
  REQUIRE(split.steps == 3);
  const ChosenDomain chosen = build_domain_or_refined(torus, surface, split);
  CHECK(chosen.refined_used);
  REQUIRE(chosen.refined_surface.has_value());
  CHECK(chosen.refined.steps == 3);
  REQUIRE(chosen.refined.mesh.n_triangles() == 192 * 64);
  check_valid(chosen.refined.mesh, chosen.domain);
  const Domain direct = build_domain(split.mesh);
  CHECK(chosen.domain.base.positions == direct.base.positions);
  CHECK(chosen.domain.triangle_region == direct.triangle_region);
  CHECK(prefer_refined_domain(build_domain(torus), direct));
  REQUIRE(chosen.rejected.has_value()); // the torus's own
  CHECK(chosen.rejected->base.positions == build_domain(torus).base.positions);
  // no copy (steps 0): the input's own domain
  const TriangleMesh cube = qptest::make_cube_grid(4);
  const ChosenDomain own = build_domain_or_refined(cube, SurfaceQuery(cube), RefinedMesh{});
  CHECK_FALSE(own.refined_used);
  CHECK_FALSE(own.refined_surface.has_value());
  CHECK_FALSE(own.rejected.has_value());
  CHECK(own.domain.base.positions == build_domain(cube).base.positions);
  CHECK(own.domain.coarse.n_faces() == 6);
}

TEST_CASE("slivers of a million-face scan merge away: no degenerate face in M_B or M_H0", "[domain][shared]") {
  // igea_large split once at its edge midpoints (1.07M faces, children in the order the domain
  // benchmark makes them): four slivers of the forced splits (4 to 234 triangles) went into one
  // neighbour whose normals then spread beyond 90 degrees, so all four stayed, and the 4-triangle
  // one became a degenerate triangle of M_B: mean shape number 137.6, a quad of 250,021. Now the
  // largest sliver stays and the others merge: 1.123, at most 1.72.
  LoadOptions lo;
  lo.load_textures = false;
  const TriangleMesh input = load_mesh(qptest::shared_data("igea_large.ply").string(), lo).mesh;
  RefineOptions ro; // one step: the same mesh as bench_domain --subdivide 1
  ro.min_triangles = 4 * static_cast<long long>(input.triangles.size());
  ro.max_steps = 1;
  const TriangleMesh mesh = refine_mesh(input, ro).mesh;
  REQUIRE(mesh.triangles.size() == 4 * input.triangles.size());
  const Domain d = build_domain(mesh);
  const QuadQuality q = measure_quad_quality(d.base);
  CHECK(q.shape_max < 4);
  CHECK(q.shape_mean <= 1.25);
  const std::vector<int> sizes = region_sizes(Partition{d.triangle_region, d.coarse.n_faces()});
  CHECK(*std::min_element(sizes.begin(), sizes.end()) >= 100);
}
