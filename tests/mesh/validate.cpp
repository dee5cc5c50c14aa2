// Validation and repair tests (quadparam/mesh/validate.h) on small hand-made meshes.
#include "quadparam/mesh/topology.h"
#include "quadparam/mesh/validate.h"

#include "test_common.h"

#include <catch2/catch.hpp>

using namespace quadparam;

namespace {

TopologySummary summarize(const TriangleMesh& m) { return summarize_topology(m, build_topology(m)); }

bool has_repair(const ValidateResult& r, const std::string& needle) {
  for (const std::string& s : r.repairs)
    if (s.find(needle) != std::string::npos) return true;
  return false;
}

void check_manifold(const TriangleMesh& m) {
  const TopologySummary s = summarize(m);
  CHECK(s.non_manifold_edges == 0);
  CHECK(s.non_manifold_vertices == 0);
  const MeshTopology topo = build_topology(m);
  for (int o : topo.opposite) CHECK(o != -2);
}

double signed_volume(const TriangleMesh& m) {
  double v = 0;
  for (const auto& t : m.triangles) v += m.positions[t[0]].dot(m.positions[t[1]].cross(m.positions[t[2]])) / 6.0;
  return v;
}

TriangleMesh unwelded(const TriangleMesh& m) {
  TriangleMesh out;
  for (const auto& t : m.triangles) {
    std::array<int, 3> n;
    for (int k = 0; k < 3; ++k) {
      n[k] = static_cast<int>(out.positions.size());
      out.positions.push_back(m.positions[t[k]]);
    }
    out.triangles.push_back(n);
  }
  return out;
}

} // namespace

TEST_CASE("a clean mesh passes unchanged", "[mesh][validate]") {
  const TriangleMesh torus = qptest::make_torus(16, 8);
  const ValidateResult r = validate_mesh(torus, "torus");
  CHECK(r.repairs.empty());
  CHECK(r.mesh.positions == torus.positions);
  CHECK(r.mesh.triangles == torus.triangles);
}

TEST_CASE("duplicate vertices are welded within the relative tolerance", "[mesh][validate]") {
  const TriangleMesh cube = qptest::make_cube_grid(2);
  TriangleMesh soup = unwelded(cube);
  for (std::size_t v = 0; v < soup.positions.size(); ++v) soup.positions[v].x() += (v % 3) * 1e-9; // below 1e-7 * diag
  const ValidateResult r = validate_mesh(soup, "soup");
  CHECK(has_repair(r, "welded"));
  CHECK(r.mesh.n_vertices() == cube.n_vertices());
  CHECK(summarize(r.mesh).genus == 0);
  CHECK(summarize(r.mesh).boundary_loops == 0);
  REQUIRE(r.mesh.file_vertex_to_vertex.size() == soup.positions.size());
  for (std::size_t v = 0; v < soup.positions.size(); ++v)
    CHECK((r.mesh.positions[r.mesh.file_vertex_to_vertex[v]] - soup.positions[v]).norm() < 1e-8);
  // With a zero tolerance only exact duplicates merge: the jittered copies stay apart.
  ValidateOptions exact;
  exact.weld_tolerance = 0;
  exact.tiny_component_fraction = 0;
  const ValidateResult e = validate_mesh(soup, "soup", exact);
  CHECK(e.mesh.n_vertices() > cube.n_vertices());
}

TEST_CASE("degenerate, zero-area and duplicate triangles are dropped, unreferenced vertices too", "[mesh][validate]") {
  TriangleMesh m = qptest::make_tetrahedron();
  const std::size_t n = m.triangles.size();
  m.triangles.push_back({0, 0, 1});                                       // repeated vertex
  m.positions.push_back((m.positions[0] + m.positions[1]) * 0.5);         // collinear point
  m.triangles.push_back({0, 1, static_cast<int>(m.positions.size()) - 1}); // zero area
  m.triangles.push_back(m.triangles[0]);                                  // duplicate
  m.triangles.push_back({m.triangles[1][0], m.triangles[1][2], m.triangles[1][1]}); // flipped duplicate
  m.positions.emplace_back(5, 5, 5);                                      // unreferenced
  m.file_vertex_to_vertex.clear();                                        // identity
  const ValidateResult r = validate_mesh(m, "t");
  CHECK(has_repair(r, "degenerate"));
  CHECK(has_repair(r, "zero-area"));
  CHECK(has_repair(r, "2 duplicate triangles"));
  CHECK(has_repair(r, "unreferenced"));
  CHECK(r.mesh.n_triangles() == n);
  CHECK(r.mesh.n_vertices() == 4);
  CHECK(summarize(r.mesh).genus == 0);
  CHECK(r.mesh.file_vertex_to_vertex.back() == -1);
}

TEST_CASE("a non-manifold edge is cut and bowtie vertices are split", "[mesh][validate]") {
  // Three triangles on edge (0,1).
  TriangleMesh fin;
  fin.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0.5, 1, 0), Vec3(0.5, -1, 0), Vec3(0.5, 0, 1)};
  fin.triangles = {{0, 1, 2}, {1, 0, 3}, {0, 1, 4}};
  ValidateOptions keep_all;
  keep_all.tiny_component_fraction = 0;
  const ValidateResult r = validate_mesh(fin, "fin", keep_all);
  CHECK(has_repair(r, "non-manifold edge"));
  CHECK(r.mesh.n_triangles() == 3);
  check_manifold(r.mesh);

  // Two triangles touching at one vertex (bowtie).
  TriangleMesh bow;
  bow.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(-1, 0, 0), Vec3(-1, -1, 0)};
  bow.triangles = {{0, 1, 2}, {0, 3, 4}};
  const ValidateResult b = validate_mesh(bow, "bow", keep_all);
  CHECK(has_repair(b, "non-manifold vert"));
  CHECK(b.mesh.n_vertices() == 6);
  check_manifold(b.mesh);
  CHECK(summarize(b.mesh).components == 2);
  // The file vertex maps onto the first fan's copy.
  CHECK(b.mesh.file_vertex_to_vertex[0] == 0);

  // Two cubes sharing an edge.
  TriangleMesh two = qptest::make_cube_triangles();
  TriangleMesh other = qptest::make_cube_triangles();
  const int off = static_cast<int>(two.positions.size());
  for (Vec3 p : other.positions) two.positions.push_back(p + Vec3(1, 1, 0));
  for (auto t : other.triangles) two.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
  const ValidateResult c = validate_mesh(two, "two cubes");
  CHECK(has_repair(c, "welded 2 duplicate vertices"));
  check_manifold(c.mesh);
  CHECK(summarize(c.mesh).components == 2);
  CHECK(summarize(c.mesh).genus == 0);
}

TEST_CASE("orientation is made consistent, closed components face outwards", "[mesh][validate]") {
  TriangleMesh cube = qptest::make_cube_grid(2);
  const double volume = signed_volume(cube);
  REQUIRE(volume > 0);
  TriangleMesh bad = cube;
  for (std::size_t t = 0; t < bad.triangles.size(); t += 3) std::swap(bad.triangles[t][1], bad.triangles[t][2]);
  const ValidateResult r = validate_mesh(bad, "flipped");
  CHECK(has_repair(r, "reoriented"));
  check_manifold(r.mesh);
  CHECK(signed_volume(r.mesh) == Approx(volume));
  // Fully inverted cube: flipped outwards.
  TriangleMesh inside = cube;
  for (auto& t : inside.triangles) std::swap(t[1], t[2]);
  const ValidateResult in = validate_mesh(inside, "inside");
  CHECK(signed_volume(in.mesh) == Approx(volume));
  // Open surface: the majority orientation wins.
  TriangleMesh grid = qptest::make_grid(4, 4);
  const TriangleMesh grid_ref = grid;
  std::swap(grid.triangles[5][1], grid.triangles[5][2]);
  const ValidateResult g = validate_mesh(grid, "grid");
  CHECK(has_repair(g, "reoriented 1 triangle"));
  CHECK(g.mesh.triangles == grid_ref.triangles);
}

TEST_CASE("a Moebius strip is cut where it cannot be oriented", "[mesh][validate]") {
  TriangleMesh m;
  const int n = 12;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n, w = 0.3;
    for (int s = -1; s <= 1; s += 2)
      m.positions.emplace_back((1 + s * w * std::cos(a / 2)) * std::cos(a), (1 + s * w * std::cos(a / 2)) * std::sin(a),
                               s * w * std::sin(a / 2));
  }
  for (int i = 0; i < n; ++i) {
    const int a0 = 2 * i, a1 = 2 * i + 1;
    int b0 = 2 * ((i + 1) % n), b1 = b0 + 1;
    if (i == n - 1) std::swap(b0, b1); // the half twist
    m.triangles.push_back({a0, b0, a1});
    m.triangles.push_back({a1, b0, b1});
  }
  ValidateOptions o;
  o.tiny_component_fraction = 0;
  const ValidateResult r = validate_mesh(m, "moebius", o);
  CHECK(has_repair(r, "cannot be oriented"));
  check_manifold(r.mesh);
  CHECK(r.mesh.n_triangles() == m.n_triangles());
}

TEST_CASE("tiny components are dropped with a warning, the largest is kept", "[mesh][validate]") {
  TriangleMesh big = qptest::make_icosphere(4); // 5120 triangles
  const std::size_t n_big = big.n_triangles();
  for (int k = 0; k < 3; ++k) {
    const int off = static_cast<int>(big.positions.size());
    big.positions.emplace_back(10 + k, 0, 0);
    big.positions.emplace_back(10.5 + k, 0, 0);
    big.positions.emplace_back(10 + k, 0.5, 0);
    big.triangles.push_back({off, off + 1, off + 2});
  }
  std::vector<std::string> warnings;
  ValidateOptions o;
  o.tiny_component_fraction = 1e-3; // 5 triangles
  o.log = [&](LogLevel level, std::string_view msg) {
    if (level == LogLevel::warning) warnings.emplace_back(msg);
  };
  const ValidateResult r = validate_mesh(big, "spheres", o);
  CHECK(r.mesh.n_triangles() == n_big);
  CHECK(has_repair(r, "dropped 3 tiny components"));
  CHECK(warnings.size() == 1);
  CHECK(summarize(r.mesh).components == 1);
  // A mesh made only of tiny pieces keeps its largest one.
  TriangleMesh pieces;
  for (int k = 0; k < 5; ++k) {
    const int off = static_cast<int>(pieces.positions.size());
    pieces.positions.emplace_back(k, 0, 0);
    pieces.positions.emplace_back(k + 0.5, 0, 0);
    pieces.positions.emplace_back(k, 0.5, 0);
    pieces.triangles.push_back({off, off + 1, off + 2});
  }
  ValidateOptions all;
  all.tiny_component_fraction = 1.0;
  CHECK(validate_mesh(pieces, "pieces", all).mesh.n_triangles() == 1);
}

TEST_CASE("invalid meshes are rejected with the file name", "[mesh][validate]") {
  auto rejects = [](const TriangleMesh& m, const std::string& needle) {
    try {
      validate_mesh(m, "bad.obj");
    } catch (const InputError& e) {
      CHECK(e.file() == "bad.obj");
      INFO(e.what());
      CHECK(std::string(e.what()).find(needle) != std::string::npos);
      return true;
    }
    return false;
  };
  CHECK(rejects(TriangleMesh{}, "no vertices"));
  TriangleMesh no_faces;
  no_faces.positions = {Vec3(0, 0, 0)};
  CHECK(rejects(no_faces, "no faces"));
  TriangleMesh t = qptest::make_tetrahedron();
  t.triangles[1][2] = 17;
  CHECK(rejects(t, "out of range"));
  t = qptest::make_tetrahedron();
  t.positions[2].y() = std::numeric_limits<double>::quiet_NaN();
  CHECK(rejects(t, "non-finite"));
  t = qptest::make_tetrahedron();
  t.positions[2].y() = std::numeric_limits<double>::infinity();
  CHECK(rejects(t, "non-finite"));
  t = qptest::make_tetrahedron();
  t.positions[2].y() = 1e30;
  CHECK(rejects(t, "magnitude"));
  TriangleMesh flat;
  flat.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(2, 0, 0)};
  flat.triangles = {{0, 1, 2}, {0, 0, 1}};
  CHECK(rejects(flat, "degenerate"));
  TriangleMesh sizes = qptest::make_tetrahedron();
  sizes.colors.resize(2);
  CHECK_THROWS_AS(validate_mesh(sizes, "x"), std::invalid_argument);
}

TEST_CASE("large offsets and tiny scales keep their topology", "[mesh][validate]") {
  for (double scale : {1e-7, 1.0, 1e6})
    for (double offset : {0.0, 1e6}) {
      TriangleMesh m = qptest::make_torus(24, 12);
      for (Vec3& p : m.positions) p = p * scale + Vec3::Constant(offset);
      INFO(scale << " " << offset);
      const ValidateResult r = validate_mesh(m, "torus");
      const TopologySummary s = summarize(r.mesh);
      CHECK(s.genus == 1);
      CHECK(s.faces == static_cast<int>(m.n_triangles()));
      CHECK(s.vertices == static_cast<int>(m.n_vertices()));
    }
}
