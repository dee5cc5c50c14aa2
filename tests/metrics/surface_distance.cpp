// Metro-style surface distances, volume ratio and flipped faces (§6) on shapes with known answers;
// the sampling's numpy-compatible generator (metrics/numpy_random.h) against values numpy printed,
// and the samples against ../shared/eval/meshdist.py's own sample() where Python and numpy exist.
#include "quadparam/metrics/surface_distance.h"

#include "metrics/numpy_random.h"
#include "quadparam/mesh/write_mesh.h"
#include "test_common.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <numbers>

using namespace quadparam;

namespace {

PolyMesh to_poly(const TriangleMesh& t, double scale = 1.0) {
  PolyMesh p;
  for (const Vec3& x : t.positions) p.positions.push_back(scale * x);
  for (const auto& tri : t.triangles) p.add_face({tri[0], tri[1], tri[2]});
  return p;
}

using internal::NumpyPcg64;
using internal::uint128;

uint128 u128(std::uint64_t hi, std::uint64_t lo) { return (static_cast<uint128>(hi) << 64) | lo; }

//! A torus of nu x nv quads, coordinates that 9 significant digits do not hold exactly.
PolyMesh make_quad_torus(int nu, int nv, double R = 1.0, double r = 0.3) {
  PolyMesh p;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double a = 2 * std::numbers::pi * i / nu, b = 2 * std::numbers::pi * j / nv;
      p.positions.emplace_back((R + r * std::cos(b)) * std::cos(a), (R + r * std::cos(b)) * std::sin(a), r * std::sin(b));
    }
  auto id = [&](int i, int j) { return ((i + nu) % nu) * nv + (j + nv) % nv; };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) p.add_face({id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)});
  return p;
}

std::vector<double> read_doubles(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<double> v(bytes.size() / sizeof(double));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(double));
  return v;
}

//! Points equal bit for bit (x, y, z of each point in order).
long long count_equal(const std::vector<Vec3>& pts, const std::vector<double>& xyz) {
  long long n = 0;
  for (std::size_t i = 0; i < pts.size() && 3 * i + 2 < xyz.size(); ++i)
    n += pts[i].x() == xyz[3 * i] && pts[i].y() == xyz[3 * i + 1] && pts[i].z() == xyz[3 * i + 2];
  return n;
}

} // namespace

// Values printed by numpy 1.24: default_rng(s).bit_generator.state, .random_raw(3), .random(3).
TEST_CASE("numpy's default_rng: seeded state, raw bits and random() bit for bit", "[metrics]") {
  struct Case {
    uint128 seed, state, inc;
    std::uint64_t raw[3];
    double random[3];
  };
  const Case cases[] = {
      {0, u128(0x1aa1b5345996452d, 0x09585eb7a69561e3), u128(0x418ddadb3af71a82, 0x588133bc447873a9),
       {0xa30febcfd9c2825f, 0x4510bdf882d9d721, 0x0a7d3da94ecde8b8},
       {0.6369616873214543, 0.2697867137638703, 0.04097352393619469}},
      {1, u128(0x9c5b484bfedb756c, 0x2a6e7d6f320fbc7e), u128(0x922af2da2645f895, 0xa19857b95740937b),
       {0x8306bdf37922e4ff, 0xf35196bbc152a866, 0x24e7a4f608ec18cd},
       {0.5118216247002567, 0.9504636963259353, 0.14415961271963373}},
      {12345, u128(0x1905e0335aae9634, 0x9199b0d09775add5), u128(0xc9c7353e6e2b1f28, 0x7d761f2d4027fae7),
       {0x3a32b18db2ffc19d, 0x51171315c9e4c4de, 0xcc2024823444efd9},
       {0.22733602246716966, 0.31675833970975287, 0.7973654573327341}},
      {0xffffffffffffffffULL, u128(0xddc419442aebde79, 0x4d8b0a3b048acdb0), u128(0x37762aacb3cc854f, 0x4ed623c7d18951ed),
       {0xae163a7a8c47568f, 0xd86659f5f3382359, 0x01e52b195bc2d24a},
       {0.6800266789616931, 0.8453117585624743, 0.007403081599260064}},
      {u128(1, 0), u128(0xa9accc95fbef0b60, 0x06e48f7ba888665f), u128(0x0a735a66d6cc20ff, 0x6fb87b076eab3685),
       {0x730150b2e3c8c450, 0x641b4e08066ad287, 0x93b439efc465df22},
       {0.4492388188116676, 0.39104163833546157, 0.5769687853211488}},
  };
  for (const Case& c : cases) {
    INFO("seed " << static_cast<std::uint64_t>(c.seed >> 64) << ":" << static_cast<std::uint64_t>(c.seed));
    NumpyPcg64 g(c.seed);
    CHECK(g.state() == c.state);
    CHECK(g.increment() == c.inc);
    NumpyPcg64 raw = g;
    for (std::uint64_t r : c.raw) CHECK(raw.next_uint64() == r);
    for (double r : c.random) CHECK(g.random() == r);
  }
}

// numpy.random.SeedSequence(e).generate_state(4, numpy.uint64).
TEST_CASE("numpy's SeedSequence: generate_state bit for bit", "[metrics]") {
  const auto w1 = internal::entropy_words(1);
  CHECK(internal::seed_sequence_state(w1, 4) ==
        std::vector<std::uint64_t>{7434755675892716031ULL, 10007452063617845036ULL, 5266248848659119178ULL,
                                   15045448681910192573ULL});
  CHECK(internal::seed_sequence_state(internal::entropy_words(12345), 4) ==
        std::vector<std::uint64_t>{13091511679009522556ULL, 13538552136045918767ULL, 7269824232120749972ULL,
                                   4520223790601600371ULL});
  // 2^100 + 7: four entropy words, one beyond the pool
  const auto w = internal::entropy_words((static_cast<uint128>(1) << 100) + 7);
  CHECK(w == std::vector<std::uint32_t>{7, 0, 0, 16});
  CHECK(internal::seed_sequence_state(w, 4) ==
        std::vector<std::uint64_t>{0x0075dd2b5acf567aULL, 0xab0ad26d75c16270ULL, 0xefa19a0f852d9d38ULL,
                                   0x34d9857edf708801ULL});
  CHECK(internal::entropy_words(0) == std::vector<std::uint32_t>{0});
}

// default_rng(1).choice(5, size=20, p=[0.1, 0, 0.25, 0.05, 0.6]), then .random().
TEST_CASE("numpy's Generator.choice with p: the indices numpy draws", "[metrics]") {
  NumpyPcg64 g(1);
  const std::vector<double> p{0.1, 0.0, 0.25, 0.05, 0.6};
  const std::vector<std::size_t> expected{4, 4, 2, 4, 2, 4, 4, 4, 4, 0, 4, 4, 2, 4, 2, 4, 2, 4, 2, 2};
  CHECK(internal::numpy_choice(g, p, 20) == expected);
  CHECK(g.random() == 0.7503646726300526);
}

// numpy.sum(1.0 / numpy.arange(1, n + 1)): pairwise, not sequential (the last three differ).
TEST_CASE("numpy.sum's pairwise summation bit for bit", "[metrics]") {
  const std::pair<int, double> cases[] = {{5, 2.283333333333333},
                                          {100, 5.187377517639621},
                                          {1000, 7.485470860550345},
                                          {10000, 9.787606036044384},
                                          {100003, 12.090176129263448}};
  for (const auto& [n, sum] : cases) {
    std::vector<double> a(n);
    for (int i = 0; i < n; ++i) a[i] = 1.0 / (i + 1);
    INFO("n = " << n);
    CHECK(internal::numpy_sum(a) == sum);
  }
}

// The samples against meshdist.py's sample(), run by Python on the same files: the input written
// with 17 digits, the mesh with write_obj, read back by ../shared/eval/meshio.py.
TEST_CASE("the samples are those meshdist.py draws, bit for bit", "[metrics]") {
  const std::filesystem::path eval_dir = QUADPARAM_EVAL_DIR;
  const auto probe = qptest::run_command("/usr/bin/python3 -c \"import numpy, open3d\"", 120);
  if (!std::filesystem::is_regular_file(eval_dir / "meshdist.py") || probe.exit_code != 0) {
    WARN("skipped: needs /usr/bin/python3 with numpy and open3d and " << (eval_dir / "meshdist.py").string());
    return;
  }
  const TriangleMesh input = qptest::make_torus(40, 20);
  const PolyMesh mesh = make_quad_torus(24, 10, 1.0, 0.33);
  const std::filesystem::path dir = qptest::temp_dir("numpy-samples");
  qptest::write_obj(dir / "input.obj", input);
  write_obj((dir / "mesh.obj").string(), mesh);
  std::ofstream(dir / "draw.py") << "import sys\n"
                                    "import numpy as np\n"
                                    "sys.path.insert(0, sys.argv[1])\n"
                                    "from meshdist import sample\n"
                                    "from meshio import read_any\n"
                                    "rng = np.random.default_rng(1)\n"
                                    "for name in ('input', 'mesh'):\n"
                                    "    m = read_any(sys.argv[2] + '/' + name + '.obj')\n"
                                    "    P, _ = sample(m.V, m.triangles(), int(sys.argv[3]), rng)\n"
                                    "    np.ascontiguousarray(P, dtype=np.float64).tofile(sys.argv[2] + '/' + name + '.bin')\n";
  const int n = 20000;
  const auto r = qptest::run_command("/usr/bin/python3 \"" + (dir / "draw.py").string() + "\" \"" + eval_dir.string() +
                                         "\" \"" + dir.string() + "\" " + std::to_string(n),
                                     300);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::vector<double> ref_input = read_doubles(dir / "input.bin"), ref_mesh = read_doubles(dir / "mesh.bin");
  SurfaceDistanceOptions o;
  o.samples = n;
  const SurfaceSamples s = surface_distance_samples(input, mesh, o);
  REQUIRE(s.input.size() == n + input.positions.size());
  REQUIRE(s.mesh.size() == n + mesh.positions.size());
  REQUIRE(ref_input.size() == 3 * s.input.size());
  REQUIRE(ref_mesh.size() == 3 * s.mesh.size());
  CHECK(count_equal(s.input, ref_input) == static_cast<long long>(s.input.size()));
  CHECK(count_equal(s.mesh, ref_mesh) == static_cast<long long>(s.mesh.size()));
  // the mesh's positions as write_obj stores them matter: unrounded, the mesh's points differ
  o.mesh_digits = 0;
  const SurfaceSamples exact = surface_distance_samples(input, mesh, o);
  CHECK(count_equal(exact.input, ref_input) == static_cast<long long>(s.input.size()));
  CHECK(count_equal(exact.mesh, ref_mesh) < static_cast<long long>(s.mesh.size()) / 2);
}

TEST_CASE("identical surfaces are at distance zero", "[metrics]") {
  const TriangleMesh s = qptest::make_icosphere(3);
  const SurfaceQuery q(s);
  const SurfaceDistance d = measure_surface_distance(s, q, to_poly(s));
  CHECK(d.hausdorff < 1e-6);
  CHECK(d.rms < 1e-6);
  CHECK(d.volume_ratio == Approx(1.0).epsilon(1e-12));
  CHECK(d.flipped_faces == 0);
  CHECK(d.bbox_diagonal == Approx(bounding_box_diagonal(s.positions)));
  CHECK(d.input_to_mesh.points == 200000 + static_cast<long long>(s.positions.size()));
}

TEST_CASE("concentric spheres are at the radius difference", "[metrics]") {
  const TriangleMesh s = qptest::make_icosphere(5);
  const SurfaceQuery q(s);
  SurfaceDistanceOptions o;
  o.samples = 50000;
  const SurfaceDistance d = measure_surface_distance(s, q, to_poly(s, 1.1), o);
  const double diag = bounding_box_diagonal(s.positions);
  // 0.1 apart, up to the icosphere's sagitta (< 1e-4)
  CHECK(d.hausdorff * diag == Approx(0.1).margin(3e-4));
  CHECK(d.mean * diag == Approx(0.1).margin(3e-4));
  CHECK(d.rms * diag == Approx(0.1).margin(3e-4));
  CHECK(d.input_to_mesh.max * diag == Approx(0.1).margin(3e-4));
  CHECK(d.mesh_to_input.max * diag == Approx(0.1 * 1.0).margin(3e-4));
  CHECK(d.volume_ratio == Approx(1.331).epsilon(1e-9));
}

TEST_CASE("a bump is found by the Hausdorff distance, not by the RMS", "[metrics]") {
  const TriangleMesh grid = qptest::make_grid(40, 40, 1.0);
  const SurfaceQuery q(grid);
  PolyMesh bumped = to_poly(grid);
  bumped.positions[20 * 41 + 20].z() = 0.05; // one vertex lifted
  const SurfaceDistance d = measure_surface_distance(grid, q, bumped);
  const double diag = bounding_box_diagonal(grid.positions);
  CHECK(d.mesh_to_input.max * diag == Approx(0.05).epsilon(1e-9));
  CHECK(d.rms * diag < 0.005);
  CHECK(std::isnan(d.volume_ratio)); // open surfaces have no volume ratio
  CHECK(d.flipped_faces == 0);
}

TEST_CASE("faces against the input normal are counted as flipped", "[metrics]") {
  const TriangleMesh s = qptest::make_icosphere(2);
  const SurfaceQuery q(s);
  PolyMesh p = to_poly(s);
  for (int f = 0; f < 7; ++f) std::swap(p.face_vertices[3 * f + 1], p.face_vertices[3 * f + 2]);
  SurfaceDistanceOptions o;
  o.samples = 1000;
  CHECK(measure_surface_distance(s, q, p, o).flipped_faces == 7);
  o.count_flips = false;
  CHECK(measure_surface_distance(s, q, p, o).flipped_faces == -1);
}

TEST_CASE("sampling is seeded", "[metrics]") {
  const TriangleMesh s = qptest::make_torus(40, 20);
  const SurfaceQuery q(s);
  const TriangleMesh t = qptest::make_torus(12, 8);
  SurfaceDistanceOptions o;
  o.samples = 20000;
  const SurfaceDistance a = measure_surface_distance(s, q, to_poly(t), o);
  const SurfaceDistance b = measure_surface_distance(s, q, to_poly(t), o);
  CHECK(a.hausdorff == b.hausdorff);
  CHECK(a.rms == b.rms);
  o.seed = 5;
  const SurfaceDistance c = measure_surface_distance(s, q, to_poly(t), o);
  CHECK(c.rms != a.rms);
  CHECK(c.rms == Approx(a.rms).epsilon(0.05));
  CHECK_THROWS_AS(measure_surface_distance(s, q, PolyMesh{}), std::invalid_argument);
  o.mesh_digits = 18;
  CHECK_THROWS_AS(measure_surface_distance(s, q, to_poly(t), o), std::invalid_argument);
  CHECK_THROWS_AS(surface_distance_samples(s, to_poly(t), o), std::invalid_argument);
}

TEST_CASE("the samples are one numpy stream: default_rng(seed + 1), input first, then the mesh", "[metrics]") {
  const TriangleMesh s = qptest::make_icosphere(2);
  const PolyMesh m = to_poly(qptest::make_icosphere(1), 1.2);
  SurfaceDistanceOptions o;
  o.samples = 3;
  o.mesh_digits = 0;
  const SurfaceSamples a = surface_distance_samples(s, m, o);
  REQUIRE(a.input.size() == 3 + s.positions.size());
  REQUIRE(a.mesh.size() == 3 + m.positions.size());
  // the input's vertices come after its samples, in index order
  for (std::size_t v = 0; v < s.positions.size(); ++v) CHECK(a.input[3 + v] == s.positions[v]);
  // the mesh's draws continue the input's stream: 3 choices, 3 r1, 3 r2 per surface
  NumpyPcg64 g(1);
  for (int k = 0; k < 9; ++k) g.random();
  const std::vector<double> area = face_areas(qptest::make_icosphere(1));
  std::vector<double> p(area.size());
  for (std::size_t t = 0; t < p.size(); ++t) p[t] = area[t] / internal::numpy_sum(area);
  const std::vector<std::size_t> f = internal::numpy_choice(g, p, 3);
  const double r1 = g.random(), r1b = g.random(), r1c = g.random(), r2 = g.random();
  (void)r1b, (void)r1c;
  const auto& tr = m.face(static_cast<int>(f[0]));
  const double sq = std::sqrt(r1);
  const Vec3 expected = (1 - sq) * m.positions[tr[0]] + sq * (1 - r2) * m.positions[tr[1]] + sq * r2 * m.positions[tr[2]];
  CHECK((a.mesh[0] - expected).norm() < 1e-12);
  o.seed = 41; // default_rng(42)
  CHECK(surface_distance_samples(s, m, o).input[0] != a.input[0]);
}
