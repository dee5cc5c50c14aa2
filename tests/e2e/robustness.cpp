// End-to-end robustness of `quadparam convert` (issue "Robustness"): valid-but-unkind meshes exit
// 0, 2 or 3 -- never a signal -- within a time and memory bound, leaving no partial output; the
// input is never opened for writing; -o onto the input's folder with clashing names is refused;
// SIGINT / SIGTERM during a run leave nothing partial; the committed fuzz corpus (crash
// regressions included) never crashes the readers.
//
// The CLI runs as a child process started with fork/exec (no shell), so its exit status, the
// signal that ended it and its peak RSS (wait4's ru_maxrss, the figure `/usr/bin/time -v` prints as
// "Maximum resident set size") are exact. Outside sanitizer builds the child also runs under an
// address-space limit (`ulimit -v`), so a runaway allocation fails inside the run instead of
// swapping the machine.
#include "test_common.h"

#include <catch2/catch.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <fcntl.h>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <sys/inotify.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <thread>
#include <tuple>
#include <unistd.h>

namespace fs = std::filesystem;
using quadparam::TriangleMesh;
using quadparam::Vec3;

namespace {

#if defined(QUADPARAM_SANITIZED)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

// Bounds for the small unkind meshes (a few thousand triangles at most): generous against the
// pipeline's real needs, tight against a runaway.
constexpr int kTimeLimitS = kSanitized ? 600 : 180;
constexpr long kRssLimitMb = kSanitized ? 4096 : 1536;
constexpr long kAddressSpaceMb = 16384; // non-sanitized runs only

struct Proc {
  int exit_code = -1;    //!< when exited normally
  int term_signal = 0;   //!< signal that killed it, 0 if it exited
  bool timed_out = false;
  bool signal_sent = false; //!< a requested signal was delivered while it still ran
  long max_rss_mb = 0;
  double seconds = 0;
  std::string err;
};

struct SpawnOptions {
  int timeout_s = kTimeLimitS;
  bool limit_address_space = !kSanitized;
  //! Send this signal after signal_after_s seconds (0: none).
  int signal = 0;
  double signal_after_s = 0;
  //! If set: send the signal only once the child holds this file open (it is reading its input),
  //! so the signal surely lands inside main, after the interrupt handler was installed.
  fs::path signal_when_open;
};

//! Whether process pid has the file open (a link in /proc/pid/fd resolves to it).
bool holds_open(pid_t pid, const fs::path& file) {
  std::error_code ec;
  const fs::path fd_dir = fs::path("/proc") / std::to_string(pid) / "fd";
  for (auto it = fs::directory_iterator(fd_dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    std::error_code e2;
    if (fs::read_symlink(it->path(), e2) == file) return true;
  }
  return false;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void spit(const fs::path& p, const std::string& s) {
  std::ofstream out(p, std::ios::binary);
  out << s;
}

//! Runs quadparam with args (no shell), stdout discarded, stderr captured.
Proc run_quadparam(const std::vector<std::string>& args, const SpawnOptions& opt = {}) {
  const std::string exe = qptest::quadparam_exe().string();
  const fs::path err_file = qptest::temp_dir("spawn") / "stderr";
  std::vector<std::string> argv_s{exe};
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);

  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (opt.limit_address_space) {
      rlimit lim{};
      lim.rlim_cur = lim.rlim_max = static_cast<rlim_t>(kAddressSpaceMb) << 20;
      ::setrlimit(RLIMIT_AS, &lim);
    }
    const int devnull = ::open("/dev/null", O_WRONLY);
    const int errfd = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(devnull, 1);
    ::dup2(errfd, 2);
    ::execv(exe.c_str(), argv.data());
    ::_exit(127);
  }
  REQUIRE(pid > 0);
  Proc r;
  int status = 0;
  rusage ru{};
  for (;;) {
    const pid_t w = ::wait4(pid, &status, WNOHANG, &ru);
    if (w == pid) break;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (opt.signal != 0 && !r.signal_sent && elapsed >= opt.signal_after_s &&
        (opt.signal_when_open.empty() || holds_open(pid, opt.signal_when_open))) {
      ::kill(pid, opt.signal);
      r.signal_sent = true;
    }
    if (elapsed > opt.timeout_s && !r.timed_out) {
      r.timed_out = true;
      ::kill(pid, SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(opt.signal_when_open.empty() ? 500 : 100));
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.max_rss_mb = ru.ru_maxrss / 1024;
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.term_signal = WTERMSIG(status);
  r.err = slurp(err_file);
  fs::remove_all(err_file.parent_path());
  return r;
}

//! Every file under dir (relative path -> content); folders listed with a trailing '/'.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  std::error_code ec;
  if (!fs::exists(dir, ec)) return files;
  for (auto it = fs::recursive_directory_iterator(dir); it != fs::recursive_directory_iterator(); ++it) {
    const std::string rel = fs::relative(it->path(), dir).string();
    if (it->is_directory())
      files[rel + "/"] = "";
    else
      files[rel] = slurp(it->path());
  }
  return files;
}

bool has_staging_leftover(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return false;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind(".quadparam-staging", 0) == 0) return true;
  return false;
}

// --- mesh writers: OBJ text with full precision and arbitrary polygons ------------------------

struct Poly {
  std::vector<Vec3> positions;
  std::vector<std::vector<int>> faces;
};

Poly from_triangles(const TriangleMesh& m) {
  Poly p;
  p.positions = m.positions;
  for (const auto& t : m.triangles) p.faces.push_back({t[0], t[1], t[2]});
  return p;
}

void append(Poly& a, const Poly& b, const Vec3& offset = Vec3::Zero(), double scale = 1.0) {
  const int base = static_cast<int>(a.positions.size());
  for (const auto& q : b.positions) a.positions.push_back(q * scale + offset);
  for (auto f : b.faces) {
    for (int& v : f) v += base;
    a.faces.push_back(f);
  }
}

void write_poly_obj(const fs::path& path, const Poly& m) {
  std::ofstream out(path);
  char buf[128];
  for (const auto& p : m.positions) {
    std::snprintf(buf, sizeof buf, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
    out << buf;
  }
  for (const auto& f : m.faces) {
    out << 'f';
    for (int v : f) out << ' ' << v + 1;
    out << '\n';
  }
}

Poly transformed(Poly m, double scale, const Vec3& offset) {
  for (auto& p : m.positions) p = p * scale + offset;
  return m;
}

//! Latitude-longitude sphere with nu x nv quads (poles as triangle fans), triangulated.
Poly uv_sphere(int nu, int nv, double r = 1.0) {
  Poly m;
  m.positions.emplace_back(0, 0, r);
  for (int j = 1; j < nv; ++j) {
    const double th = M_PI * j / nv;
    for (int i = 0; i < nu; ++i) {
      const double ph = 2 * M_PI * i / nu;
      m.positions.emplace_back(r * std::sin(th) * std::cos(ph), r * std::sin(th) * std::sin(ph), r * std::cos(th));
    }
  }
  m.positions.emplace_back(0, 0, -r);
  const int south = static_cast<int>(m.positions.size()) - 1;
  auto ring = [&](int j, int i) { return 1 + (j - 1) * nu + (i % nu); };
  for (int i = 0; i < nu; ++i) m.faces.push_back({0, ring(1, i), ring(1, i + 1)});
  for (int j = 1; j < nv - 1; ++j)
    for (int i = 0; i < nu; ++i) {
      m.faces.push_back({ring(j, i), ring(j + 1, i), ring(j + 1, i + 1)});
      m.faces.push_back({ring(j, i), ring(j + 1, i + 1), ring(j, i + 1)});
    }
  for (int i = 0; i < nu; ++i) m.faces.push_back({south, ring(nv - 1, i + 1), ring(nv - 1, i)});
  return m;
}

//! A closed prism over a regular n-gon: two n-gon caps and n quad sides (outward faces).
Poly ngon_prism(int n, double h = 1.0) {
  Poly m;
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < n; ++i)
      m.positions.emplace_back(std::cos(2 * M_PI * i / n), std::sin(2 * M_PI * i / n), k * h);
  std::vector<int> bottom, top;
  for (int i = 0; i < n; ++i) {
    bottom.push_back(n - 1 - i);
    top.push_back(n + i);
    m.faces.push_back({i, (i + 1) % n, n + (i + 1) % n, n + i});
  }
  m.faces.push_back(bottom);
  m.faces.push_back(top);
  return m;
}

//! The unkind-but-valid cases of the issue, written by the test.
std::vector<std::pair<std::string, Poly>> unkind_cases() {
  std::vector<std::pair<std::string, Poly>> cases;
  {
    Poly tri;
    tri.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
    tri.faces = {{0, 1, 2}};
    cases.emplace_back("single_triangle", tri);
  }
  cases.emplace_back("flat_grid", from_triangles(qptest::make_grid(16, 16)));
  cases.emplace_back("cube", from_triangles(qptest::make_cube_triangles()));
  {
    Poly two = from_triangles(qptest::make_icosphere(3));
    append(two, from_triangles(qptest::make_torus(32, 16)), Vec3(1000, -500, 250));
    cases.emplace_back("two_far_components", two);
  }
  {
    // 400 small tetrahedra scattered over a 20 x 20 lattice (4 triangles each).
    Poly many;
    const Poly tet = from_triangles(qptest::make_tetrahedron());
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 20; ++i) append(many, tet, Vec3(i * 3.0, j * 3.0, ((i * 7 + j * 3) % 5) * 0.5), 0.4 + 0.01 * i);
    cases.emplace_back("hundreds_of_tiny_components", many);
  }
  {
    // Non-manifold edges: three and four fins sharing one edge, fused to a grid.
    Poly nm = from_triangles(qptest::make_grid(6, 6));
    const int a = static_cast<int>(nm.positions.size());
    nm.positions.emplace_back(0, 0, 0.0);
    nm.positions.emplace_back(0, 0, 1.0);
    for (int k = 0; k < 4; ++k) {
      nm.positions.emplace_back(-std::cos(k * 0.7), -std::sin(k * 0.7), 0.5);
      nm.faces.push_back({a, a + 1, a + 2 + k});
    }
    // a second edge shared by three faces inside the grid: faces on an existing grid edge
    nm.positions.emplace_back(0.5, 0.5, 0.8);
    nm.faces.push_back({0, 1, static_cast<int>(nm.positions.size()) - 1});
    cases.emplace_back("non_manifold_edges", nm);
  }
  {
    // Bowtie vertices: two closed cones touching at their apex, and two grids sharing one corner.
    Poly bow;
    for (int s = -1; s <= 1; s += 2) {
      Poly cone;
      cone.positions.emplace_back(0, 0, 0);
      for (int i = 0; i < 12; ++i)
        cone.positions.emplace_back(std::cos(2 * M_PI * i / 12), std::sin(2 * M_PI * i / 12), s * 1.0);
      cone.positions.emplace_back(0, 0, s * 1.0);
      for (int i = 0; i < 12; ++i) {
        const int p = 1 + i, q = 1 + (i + 1) % 12;
        cone.faces.push_back(s > 0 ? std::vector<int>{0, q, p} : std::vector<int>{0, p, q});
        cone.faces.push_back(s > 0 ? std::vector<int>{13, p, q} : std::vector<int>{13, q, p});
      }
      append(bow, cone);
    }
    // weld the two apexes: redirect the second cone's apex (index 14) to vertex 0
    for (auto& f : bow.faces)
      for (int& v : f)
        if (v == 14) v = 0;
    Poly g1 = from_triangles(qptest::make_grid(4, 4));
    append(bow, g1, Vec3(5, 0, 0));
    const int corner = static_cast<int>(bow.positions.size()) - 1; // last grid vertex (1,1)
    Poly g2 = from_triangles(qptest::make_grid(4, 4));
    const int base = static_cast<int>(bow.positions.size());
    append(bow, g2, Vec3(6, 1, 0));
    for (std::size_t f = 0; f < bow.faces.size(); ++f)
      for (int& v : bow.faces[f])
        if (v == base) v = corner; // g2's (0,0) corner = g1's (1,1) corner
    cases.emplace_back("bowtie_vertices", bow);
  }
  {
    Poly dup = from_triangles(qptest::make_icosphere(2));
    const std::size_t n = dup.faces.size();
    for (std::size_t f = 0; f < n; f += 5) dup.faces.push_back(dup.faces[f]);
    cases.emplace_back("duplicate_faces", dup);
  }
  {
    Poly flip = from_triangles(qptest::make_icosphere(2));
    for (std::size_t f = 0; f < flip.faces.size(); f += 3) std::reverse(flip.faces[f].begin(), flip.faces[f].end());
    for (std::size_t f = 0; f < 40; f += 4) {
      std::vector<int> r = flip.faces[f];
      std::reverse(r.begin(), r.end());
      flip.faces.push_back(r); // the same face in both orientations
    }
    cases.emplace_back("flipped_faces", flip);
  }
  {
    Poly ng = ngon_prism(12);
    append(ng, ngon_prism(5, 2.0), Vec3(4, 0, 0));
    // a concave star-shaped 10-gon lid on an open box-like ring
    Poly star;
    for (int i = 0; i < 10; ++i) {
      const double r = i % 2 ? 0.4 : 1.0;
      star.positions.emplace_back(r * std::cos(2 * M_PI * i / 10), r * std::sin(2 * M_PI * i / 10), 0);
    }
    star.faces.push_back({0, 1, 2, 3, 4, 5, 6, 7, 8, 9});
    append(ng, star, Vec3(0, 4, 0));
    cases.emplace_back("ngons", ng);
  }
  const Poly sphere = from_triangles(qptest::make_icosphere(3));
  cases.emplace_back("scale_1e-7", transformed(sphere, 1e-7, Vec3::Zero()));
  cases.emplace_back("offset_1e6", transformed(sphere, 1.0, Vec3(1e6, -1e6, 1e6)));
  cases.emplace_back("scale_1e6", transformed(sphere, 1e6, Vec3::Zero()));
  return cases;
}

int count_lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

const std::vector<std::string> kConvertArgs{"--atlas-size", "256", "--levels", "3", "--formats",
                                            "glb,gltf,usdz,usda", "--quiet"};

} // namespace

TEST_CASE("valid but unkind meshes convert or are refused cleanly, within time and memory bounds", "[e2e][robustness]") {
  const fs::path dir = qptest::temp_dir("robust-unkind");
  for (const auto& [name, mesh] : unkind_cases()) {
    DYNAMIC_SECTION(name) {
      const fs::path input = dir / (name + ".obj");
      const fs::path outdir = dir / ("out-" + name);
      write_poly_obj(input, mesh);
      const std::string before = slurp(input);
      std::vector<std::string> args{"convert", input.string(), "-o", outdir.string()};
      args.insert(args.end(), kConvertArgs.begin(), kConvertArgs.end());
      const Proc r = run_quadparam(args);
      std::printf("robustness: %-28s exit %d signal %d  %.2f s  %ld MB  %s", name.c_str(), r.exit_code,
                  r.term_signal, r.seconds, r.max_rss_mb, r.err.empty() ? "\n" : r.err.c_str());
      INFO(name << ": exit " << r.exit_code << ", signal " << r.term_signal << ", " << r.seconds << " s, " << r.max_rss_mb
                << " MB, stderr: " << r.err);
      CHECK_FALSE(r.timed_out);
      CHECK(r.term_signal == 0);
      CHECK((r.exit_code == 0 || r.exit_code == 2 || r.exit_code == 3));
      CHECK(r.max_rss_mb < kRssLimitMb);
      CHECK(slurp(input) == before);
      if (r.exit_code == 0) {
        CHECK(fs::exists(outdir / "report.json"));
        CHECK_FALSE(has_staging_leftover(outdir));
      } else {
        CHECK_FALSE(fs::exists(outdir)); // created by the run, so removed again: no partial files
        CHECK(count_lines(r.err) == 1);  // --quiet: one clear line
        CHECK(r.err.rfind("Error: ", 0) == 0);
      }
      fs::remove_all(outdir);
    }
  }
  fs::remove_all(dir);
}

TEST_CASE("a box with collapsed corners (a fuzzing find) converts with every seed", "[e2e][robustness]") {
  // Coincident corners, a needle vertex and zero-area faces: the hierarchy's patch layout once
  // placed a vertex ~1e39 away, beyond single precision, and Embree aborted on the ray through it.
  const fs::path dir = qptest::temp_dir("robust-collapsed-box");
  spit(dir / "box.obj",
       "v 0 0 0\nv 10 0 79\nv 0 0 0\nv 0 0 0\nv 0 0 10\nv 10 0 0\nv 0 0 10\nv 10 0 0\nv 10 10 10\n"
       "v 10 0 10\nv 10 10 0\nf 4 3 1\nf 3 2 5\nf 6 3 5\nf 7 8 1\nf 2 6 1\nf 6 5 2\nf 3 7 2\nf 7 6 3\n"
       "f 4 8 3\nf 8 7 4\nf 1 5 4\nf 5 8 3\n");
  for (const char* seed : {"0", "1", "2", "3"}) {
    const fs::path out = dir / (std::string("out") + seed);
    std::vector<std::string> args{"convert", (dir / "box.obj").string(), "-o", out.string(), "--seed", seed};
    args.insert(args.end(), kConvertArgs.begin(), kConvertArgs.end());
    const Proc r = run_quadparam(args);
    INFO("seed " << seed << ": exit " << r.exit_code << ", signal " << r.term_signal << ", stderr: " << r.err);
    CHECK(r.term_signal == 0);
    CHECK((r.exit_code == 0 || r.exit_code == 3));
    if (r.exit_code == 0) CHECK(fs::exists(out / "report.json"));
  }
  fs::remove_all(dir);
}

TEST_CASE("a polygon soup is refused with one line and exit 3, leaving nothing", "[e2e][robustness]") {
  // A sphere whose vertices moved by about six edge lengths: its triangles overlap like a soup, and
  // every closest-point query would visit hundreds of them.
  const fs::path dir = qptest::temp_dir("robust-soup");
  const TriangleMesh soup = qptest::make_noisy_sphere();
  write_poly_obj(dir / "soup.obj", from_triangles(soup));
  const fs::path out = dir / "out";
  std::vector<std::string> args{"convert", (dir / "soup.obj").string(), "-o", out.string()};
  args.insert(args.end(), kConvertArgs.begin(), kConvertArgs.end());
  const Proc r = run_quadparam(args);
  INFO("exit " << r.exit_code << ", " << r.seconds << " s, stderr: " << r.err);
  CHECK(r.exit_code == 3);
  CHECK(count_lines(r.err) == 1);
  CHECK(r.err.find("polygon soup") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  fs::remove_all(dir);
}

TEST_CASE("a soup of lone triangles is refused with one line and exit 3, and a part of two is kept", "[e2e][robustness]") {
  // 60 triangles that share no edge, scattered and crossing each other (as the corpus's
  // soup_triangles.stl): no surface to parameterize
  const fs::path dir = qptest::temp_dir("robust-lone");
  Poly soup;
  for (int i = 0; i < 60; ++i) {
    const double a = 0.37 * i, z = 0.05 * i;
    const int v = static_cast<int>(soup.positions.size());
    soup.positions.emplace_back(std::cos(a), std::sin(a), z);
    soup.positions.emplace_back(-std::cos(a), -std::sin(a), z + 0.3);
    soup.positions.emplace_back(0.2 * std::sin(a), 0.2 * std::cos(a), z - 0.4);
    soup.faces.push_back({v, v + 1, v + 2});
  }
  write_poly_obj(dir / "lone.obj", soup);
  const fs::path out = dir / "out";
  std::vector<std::string> args{"convert", (dir / "lone.obj").string(), "-o", out.string()};
  args.insert(args.end(), kConvertArgs.begin(), kConvertArgs.end());
  const Proc r = run_quadparam(args);
  INFO("exit " << r.exit_code << ", " << r.seconds << " s, stderr: " << r.err);
  CHECK(r.exit_code == 3);
  CHECK(count_lines(r.err) == 1);
  CHECK(r.err.find("triangle soup") != std::string::npos);
  CHECK(r.err.find("60 of 60") != std::string::npos);
  CHECK_FALSE(fs::exists(out));
  // a sphere with a few lone triangles beside it is a surface with debris: it converts
  Poly mixed = from_triangles(qptest::make_icosphere(2));
  for (int i = 0; i < 3; ++i) {
    const int v = static_cast<int>(mixed.positions.size());
    mixed.positions.emplace_back(3 + i, 0, 0);
    mixed.positions.emplace_back(3.5 + i, 0.5, 0);
    mixed.positions.emplace_back(3 + i, 0.5, 0.2);
    mixed.faces.push_back({v, v + 1, v + 2});
  }
  write_poly_obj(dir / "mixed.obj", mixed);
  std::vector<std::string> args2{"convert", (dir / "mixed.obj").string(), "-o", (dir / "mixed").string()};
  args2.insert(args2.end(), kConvertArgs.begin(), kConvertArgs.end());
  const Proc r2 = run_quadparam(args2);
  INFO("mixed: exit " << r2.exit_code << ", stderr: " << r2.err);
  CHECK(r2.exit_code == 0);
  fs::remove_all(dir);
}

TEST_CASE("the domain does not depend on the scale or position of the input", "[e2e][robustness]") {
  // Same shape at 1e-7 scale, unit scale, 1e6 scale and a 1e6 offset: every tolerance of the
  // pipeline is relative to the model, so the coarse mesh must come out about the same.
  const fs::path dir = qptest::temp_dir("robust-scale");
  const Poly shape = from_triangles(qptest::make_torus(48, 24));
  std::map<std::string, long long> coarse, quads;
  for (const auto& [name, scale, offset] : std::vector<std::tuple<std::string, double, Vec3>>{
           {"unit", 1.0, Vec3::Zero()}, {"1e-7", 1e-7, Vec3::Zero()}, {"1e6", 1e6, Vec3::Zero()},
           {"offset1e6", 1.0, Vec3(1e6, 1e6, -1e6)}}) {
    const fs::path in = dir / ("torus_" + name + ".obj");
    write_poly_obj(in, transformed(shape, scale, offset));
    const fs::path out = dir / ("out_" + name);
    const Proc r = run_quadparam({"domain", in.string(), "-o", out.string(), "--quiet"});
    INFO(name << ": exit " << r.exit_code << " " << r.err);
    REQUIRE(r.exit_code == 0);
    const std::string report = slurp(out / "report.json");
    auto number_after = [&](const std::string& key) {
      const auto at = report.find("\"" + key + "\"");
      REQUIRE(at != std::string::npos);
      return std::stoll(report.substr(report.find(':', at) + 1));
    };
    coarse[name] = number_after("coarse_faces");
    quads[name] = number_after("quads");
    std::printf("robustness: torus at %-10s coarse faces %lld, quads %lld\n", name.c_str(), coarse[name], quads[name]);
  }
  for (const auto& [name, n] : coarse) {
    INFO(name << ": " << n << " coarse faces vs " << coarse["unit"] << " at unit scale");
    CHECK(std::abs(static_cast<double>(n - coarse["unit"])) <= 0.25 * static_cast<double>(coarse["unit"]) + 2);
  }
  fs::remove_all(dir);
}

TEST_CASE("a failing run leaves an existing output folder exactly as it was", "[e2e][robustness]") {
  const fs::path dir = qptest::temp_dir("robust-failkeep");
  // Every face degenerate: valid syntax, nothing to parameterize.
  spit(dir / "flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 0 0\nf 1 2 3\nf 1 4 2\nf 2 3 1\n");
  // A broken file.
  spit(dir / "broken.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  const fs::path outdir = dir / "out";
  fs::create_directories(outdir / "lod");
  spit(outdir / "report.json", "{\"user\": true}\n");
  spit(outdir / "asset.glb", "not really a glb");
  spit(outdir / "lod" / "LOD0.glb", "keep");
  spit(outdir / "notes.txt", "keep me");
  const auto before = snapshot(outdir);
  for (const char* in : {"flat.obj", "broken.obj"}) {
    for (const char* cmd : {"convert", "domain"}) {
      std::vector<std::string> args{cmd, (dir / in).string(), "-o", outdir.string(), "--force", "--quiet"};
      const Proc r = run_quadparam(args);
      INFO(cmd << " " << in << ": exit " << r.exit_code << " stderr " << r.err);
      CHECK(r.term_signal == 0);
      CHECK((r.exit_code == 2 || r.exit_code == 3));
      CHECK(snapshot(outdir) == before);
    }
  }
  fs::remove_all(dir);
}

TEST_CASE("the input is never opened for writing and a read-only input converts", "[e2e][robustness]") {
  const fs::path dir = qptest::temp_dir("robust-readonly");
  const fs::path in = dir / "in";
  fs::create_directories(in);
  for (const char* f : {"spot.obj", "spot.mtl", "spot_texture.png"})
    fs::copy_file(qptest::samples_dir() / "spot_textured" / f, in / f);
  std::vector<std::string> names{"spot.obj", "spot.mtl", "spot_texture.png"};
  std::map<std::string, std::string> content;
  std::map<std::string, struct stat> stats;
  for (const auto& n : names) {
    fs::permissions(in / n, fs::perms::owner_read | fs::perms::group_read | fs::perms::others_read);
    content[n] = slurp(in / n);
    ::stat((in / n).c_str(), &stats[n]);
  }
  fs::permissions(in, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read | fs::perms::group_exec |
                          fs::perms::others_read | fs::perms::others_exec);
  // inotify: IN_CLOSE_WRITE fires when a file that was opened for writing is closed, IN_MODIFY on
  // any write, IN_ATTRIB on chmod/utime; on the folder, anything created, moved or deleted in it.
  const int ino = ::inotify_init1(IN_NONBLOCK);
  REQUIRE(ino >= 0);
  for (const auto& n : names)
    REQUIRE(::inotify_add_watch(ino, (in / n).c_str(),
                                IN_MODIFY | IN_CLOSE_WRITE | IN_ATTRIB | IN_MOVE_SELF | IN_DELETE_SELF) >= 0);
  REQUIRE(::inotify_add_watch(ino, in.c_str(), IN_CREATE | IN_DELETE | IN_MOVED_FROM | IN_MOVED_TO) >= 0);

  std::vector<std::string> args{"convert", (in / "spot.obj").string(), "-o", (dir / "out").string()};
  args.insert(args.end(), kConvertArgs.begin(), kConvertArgs.end());
  const Proc r = run_quadparam(args);
  INFO("exit " << r.exit_code << " stderr " << r.err);
  CHECK(r.exit_code == 0);
  CHECK(r.term_signal == 0);

  char buf[4096];
  std::vector<std::string> events;
  for (;;) {
    const ssize_t n = ::read(ino, buf, sizeof buf);
    if (n <= 0) break;
    for (ssize_t p = 0; p < n;) {
      const auto* ev = reinterpret_cast<const inotify_event*>(buf + p);
      events.push_back(std::string(ev->len ? ev->name : "(watched file)") + " mask " + std::to_string(ev->mask));
      p += static_cast<ssize_t>(sizeof(inotify_event) + ev->len);
    }
  }
  ::close(ino);
  INFO("inotify events on the input: " << events.size() << (events.empty() ? "" : " first: " + events.front()));
  CHECK(events.empty());
  for (const auto& n : names) {
    struct stat now {};
    ::stat((in / n).c_str(), &now);
    CHECK(slurp(in / n) == content[n]);
    CHECK(now.st_mtim.tv_sec == stats[n].st_mtim.tv_sec);
    CHECK(now.st_mtim.tv_nsec == stats[n].st_mtim.tv_nsec);
  }
  fs::permissions(in, fs::perms::owner_all);
  fs::remove_all(dir);
}

TEST_CASE("an output folder on the input's folder never replaces an input file", "[e2e][robustness]") {
  const fs::path dir = qptest::temp_dir("robust-clash");
  const std::string cube_obj = [] {
    const fs::path tmp = qptest::temp_dir("cube");
    qptest::write_obj(tmp / "c.obj", qptest::make_cube_grid(3));
    std::string s = slurp(tmp / "c.obj");
    fs::remove_all(tmp);
    return s;
  }();

  SECTION("mesh named like an output, -o its folder, with --force") {
    for (const char* name : {"coarse.obj", "domain.obj", "level0.obj", "level2.obj"}) {
      for (const char* cmd : {"convert", "domain"}) {
        const fs::path d = dir / (std::string(cmd) + "-" + name);
        fs::create_directories(d);
        spit(d / name, cube_obj);
        const auto before = snapshot(d);
        const Proc r = run_quadparam({cmd, (d / name).string(), "-o", d.string(), "--force", "--quiet"});
        INFO(cmd << " " << name << ": exit " << r.exit_code << " " << r.err);
        const bool clashes = std::string(cmd) == "convert" || std::string(name) == "coarse.obj" ||
                             std::string(name) == "domain.obj";
        if (clashes) {
          CHECK(r.exit_code == 1);
          CHECK(snapshot(d) == before);
        } else {
          CHECK(r.term_signal == 0);
          CHECK(slurp(d / name) == cube_obj);
        }
      }
    }
  }
  SECTION("-o reaching the input's folder through a symlink or dot-dot") {
    const fs::path d = dir / "real";
    fs::create_directories(d / "sub");
    spit(d / "domain.obj", cube_obj);
    fs::create_directory_symlink(d, dir / "link");
    const auto before = snapshot(d);
    for (const fs::path& o : {dir / "link", d / "sub" / "..", d / "."}) {
      const Proc r = run_quadparam({"convert", (d / "domain.obj").string(), "-o", o.string(), "--force", "--quiet"});
      INFO("-o " << o << ": exit " << r.exit_code << " " << r.err);
      CHECK(r.exit_code == 1);
      CHECK(snapshot(d) == before);
    }
  }
  SECTION("a features file named like an output") {
    const fs::path d = dir / "features";
    fs::create_directories(d);
    spit(d / "cube.obj", cube_obj);
    spit(d / "report.json", "# no edges\n");
    const auto before = snapshot(d);
    const Proc r = run_quadparam({"convert", (d / "cube.obj").string(), "--features", (d / "report.json").string(), "-o",
                                  d.string(), "--force", "--quiet"});
    INFO("exit " << r.exit_code << " " << r.err);
    CHECK(r.exit_code == 1);
    CHECK(snapshot(d) == before);
  }
  SECTION("a texture named like an output (atlas_color.png) is an input too") {
    const fs::path d = dir / "texture";
    fs::create_directories(d);
    std::string obj = slurp(qptest::samples_dir() / "spot_textured" / "spot.obj");
    spit(d / "spot.obj", obj);
    spit(d / "spot.mtl", "newmtl spot\nKd 1 1 1\nmap_Kd atlas_color.png\n");
    fs::copy_file(qptest::samples_dir() / "spot_textured" / "spot_texture.png", d / "atlas_color.png");
    const std::string texture = slurp(d / "atlas_color.png");
    const Proc r = run_quadparam({"convert", (d / "spot.obj").string(), "-o", d.string(), "--force", "--atlas-size",
                                  "256", "--levels", "2", "--quiet"});
    INFO("exit " << r.exit_code << " " << r.err);
    CHECK(r.term_signal == 0);
    CHECK((slurp(d / "atlas_color.png") == texture));
    CHECK(slurp(d / "spot.obj") == obj);
    // The texture in a sub-folder, -o that sub-folder: still an input file.
    fs::create_directories(d / "tex");
    fs::rename(d / "atlas_color.png", d / "tex" / "atlas_color.png");
    spit(d / "spot.mtl", "newmtl spot\nKd 1 1 1\nmap_Kd tex/atlas_color.png\n");
    const Proc r2 = run_quadparam({"convert", (d / "spot.obj").string(), "-o", (d / "tex").string(), "--force",
                                   "--atlas-size", "256", "--levels", "2", "--quiet"});
    INFO("texture in a sub-folder: exit " << r2.exit_code << " " << r2.err);
    CHECK(r2.term_signal == 0);
    CHECK((slurp(d / "tex" / "atlas_color.png") == texture)); // (no binary dump)
  }
  SECTION("a glTF buffer named like an output (asset.bin) is an input too") {
    const fs::path d = dir / "gltf";
    fs::create_directories(d);
    // A cube as glTF with its buffer in asset.bin.
    std::string bin;
    const float v[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    const std::uint16_t idx[36] = {0, 3, 2, 0, 2, 1, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                                   1, 2, 6, 1, 6, 5, 2, 3, 7, 2, 7, 6, 3, 0, 4, 3, 4, 7};
    bin.append(reinterpret_cast<const char*>(v), sizeof v);
    bin.append(reinterpret_cast<const char*>(idx), sizeof idx);
    spit(d / "asset.bin", bin);
    spit(d / "cube.gltf",
         "{\"asset\":{\"version\":\"2.0\"},\"scene\":0,\"scenes\":[{\"nodes\":[0]}],\"nodes\":[{\"mesh\":0}],"
         "\"meshes\":[{\"primitives\":[{\"attributes\":{\"POSITION\":0},\"indices\":1}]}],"
         "\"buffers\":[{\"uri\":\"asset.bin\",\"byteLength\":168}],"
         "\"bufferViews\":[{\"buffer\":0,\"byteOffset\":0,\"byteLength\":96},{\"buffer\":0,\"byteOffset\":96,\"byteLength\":72}],"
         "\"accessors\":[{\"bufferView\":0,\"componentType\":5126,\"count\":8,\"type\":\"VEC3\",\"min\":[0,0,0],\"max\":[1,1,1]},"
         "{\"bufferView\":1,\"componentType\":5123,\"count\":36,\"type\":\"SCALAR\"}]}");
    const Proc r = run_quadparam({"convert", (d / "cube.gltf").string(), "-o", d.string(), "--force", "--formats", "gltf",
                                  "--atlas-size", "256", "--levels", "2", "--quiet"});
    INFO("exit " << r.exit_code << " " << r.err);
    CHECK(r.term_signal == 0);
    CHECK((slurp(d / "asset.bin") == bin));
    // The buffer in a sub-folder ("data/asset.bin"), -o that sub-folder: still an input file.
    fs::create_directories(d / "data");
    fs::rename(d / "asset.bin", d / "data" / "asset.bin");
    std::string gltf = slurp(d / "cube.gltf");
    gltf.replace(gltf.find("\"asset.bin\""), 11, "\"data/asset.bin\"");
    spit(d / "cube.gltf", gltf);
    const Proc r2 = run_quadparam({"convert", (d / "cube.gltf").string(), "-o", (d / "data").string(), "--force",
                                   "--formats", "gltf", "--atlas-size", "256", "--levels", "2", "--quiet"});
    INFO("buffer in a sub-folder: exit " << r2.exit_code << " " << r2.err);
    CHECK(r2.term_signal == 0);
    CHECK((slurp(d / "data" / "asset.bin") == bin)); // (no binary dump)
  }
  fs::remove_all(dir);
}

TEST_CASE("SIGINT and SIGTERM during a run leave no partial files and exit non-zero", "[e2e][robustness][signal]") {
  const fs::path dir = qptest::temp_dir("robust-signal");
  const fs::path input = dir / "sphere.obj";
  const Poly sphere = uv_sphere(400, 251); // 400 * 250 * 2 - 800 = 199,200 triangles
  REQUIRE(sphere.faces.size() > 190000);
  write_poly_obj(input, sphere);
  const std::vector<std::string> extra{"--atlas-size", "512", "--levels", "3", "--quiet"};

  // The uninterrupted run: how long a run takes, so the signals below land early, midway and late.
  const fs::path ref_out = dir / "ref";
  std::vector<std::string> ref_args{"convert", input.string(), "-o", ref_out.string()};
  ref_args.insert(ref_args.end(), extra.begin(), extra.end());
  SpawnOptions ref_opt;
  ref_opt.timeout_s = kSanitized ? 1800 : 600;
  const Proc ref = run_quadparam(ref_args, ref_opt);
  INFO("uninterrupted run: exit " << ref.exit_code << " in " << ref.seconds << " s, " << ref.max_rss_mb
                                  << " MB; stderr " << ref.err);
  REQUIRE(ref.term_signal == 0);
  REQUIRE((ref.exit_code == 0 || ref.exit_code == 3));
  const double T = ref.seconds;
  std::printf("robustness: 199k-triangle sphere converts in %.2f s (exit %d, %ld MB)\n", T, ref.exit_code, ref.max_rss_mb);

  struct Case {
    int sig;
    double at_s;           //!< seconds after the start (or after the input was opened)
    bool existing_outdir;  //!< OUTDIR holds user files, run with --force
    bool when_loading;     //!< wait until the run holds its input open
    bool handled;          //!< the interrupt handler must have run (exit 128 + signal)
  };
  const std::vector<Case> cases{
      {SIGINT, 0.0, false, true, true},         // while reading the input
      {SIGTERM, 0.0, true, true, true},
      {SIGTERM, 0.5 * T, false, false, true},   // midway
      {SIGINT, 0.5 * T, true, false, true},
      {SIGINT, 0.9 * T, true, false, true},     // late: while exporting
      {SIGTERM, 0.9 * T, false, false, true},
      {SIGINT, 0.02, false, false, false},      // at start-up, maybe before main: any death, nothing written
  };
  int k = 0;
  for (const Case& c : cases) {
    const fs::path outdir = dir / ("out" + std::to_string(k++));
    auto prepare = [&] {
      fs::remove_all(outdir);
      if (c.existing_outdir) {
        fs::create_directories(outdir);
        spit(outdir / "report.json", "{\"previous\": 1}\n");
        spit(outdir / "mine.txt", "user file");
      }
    };
    prepare();
    const auto before = snapshot(outdir);
    std::vector<std::string> args{"convert", input.string(), "-o", outdir.string(), "--force"};
    args.insert(args.end(), extra.begin(), extra.end());
    // Interrupt; if the run beat the signal (finished first), try again with the signal earlier.
    Proc r;
    double at = c.at_s;
    for (int attempt = 0; attempt < 6; ++attempt, at *= 0.5) {
      SpawnOptions opt;
      opt.timeout_s = ref_opt.timeout_s;
      opt.signal = c.sig;
      opt.signal_after_s = at;
      if (c.when_loading) opt.signal_when_open = fs::canonical(input);
      prepare();
      r = run_quadparam(args, opt);
      if (r.exit_code != 0 || r.term_signal != 0) break;
    }
    INFO("signal " << c.sig << " after " << at << " s" << (c.when_loading ? " while loading" : "") << " (run takes "
                   << T << " s), existing outdir " << c.existing_outdir << ": exit " << r.exit_code
                   << " term signal " << r.term_signal << " stderr " << r.err);
    std::printf("robustness: signal %d after %.3f s%s: exit %d, term signal %d\n", c.sig, at,
                c.when_loading ? " (input open)" : "", r.exit_code, r.term_signal);
    REQUIRE(r.signal_sent);
    CHECK_FALSE(r.timed_out);
    CHECK((r.exit_code != 0 || r.term_signal != 0)); // never reported as success
    if (c.handled) {
      CHECK(r.term_signal == 0); // handled: cleaned up and exited, not killed
      CHECK(r.exit_code == 128 + c.sig);
    } else {
      CHECK((r.term_signal == c.sig || r.exit_code == 128 + c.sig));
    }
    CHECK(snapshot(outdir) == before); // absent, or exactly as before
    CHECK_FALSE(has_staging_leftover(outdir));
    fs::remove_all(outdir);
  }
  fs::remove_all(dir);
}

TEST_CASE("the committed fuzz corpus never crashes a reader", "[e2e][robustness]") {
  // tests/fuzz/corpus/<target>/: seeds and every crash the fuzzers found (regressions). Each file
  // goes through `quadparam info` under its target's extension: exit 0 or 2, never a signal.
  const fs::path corpus = qptest::samples_dir().parent_path() / "tests" / "fuzz" / "corpus";
  REQUIRE(fs::is_directory(corpus));
  const std::map<std::string, std::string> ext{{"obj", ".obj"}, {"ply", ".ply"}, {"off", ".off"},
                                               {"stl", ".stl"}, {"gltf", ".gltf"}, {"glb", ".glb"}};
  const fs::path dir = qptest::temp_dir("robust-corpus");
  int n = 0;
  for (const auto& [target, e] : ext) {
    if (!fs::is_directory(corpus / target)) continue;
    for (const auto& f : fs::directory_iterator(corpus / target)) {
      const fs::path in = dir / ("case" + e);
      fs::copy_file(f.path(), in, fs::copy_options::overwrite_existing);
      SpawnOptions opt;
      opt.timeout_s = 60;
      const Proc r = run_quadparam({"info", in.string()}, opt);
      INFO(f.path() << ": exit " << r.exit_code << " signal " << r.term_signal << " " << r.err);
      CHECK(r.term_signal == 0);
      CHECK_FALSE(r.timed_out);
      CHECK((r.exit_code == 0 || r.exit_code == 2));
      CHECK(r.max_rss_mb < kRssLimitMb);
      ++n;
    }
  }
  CHECK(n > 0);
  fs::remove_all(dir);
}
