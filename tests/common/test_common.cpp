// Shared helpers for the tests.
#include "test_common.h"

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <sys/wait.h>
#include <unistd.h>

namespace fs = std::filesystem;
using quadparam::PolyMesh;
using quadparam::TriangleMesh;
using quadparam::Vec3;
using quadparam::Vec3f;

namespace qptest {

fs::path shared_data_dir() {
  const fs::path p = QUADPARAM_SHARED_DATA_DIR;
  std::error_code ec;
  return fs::is_directory(p, ec) ? p : fs::path();
}

fs::path shared_data(const std::string& name) { return shared_data_dir() / name; }

fs::path samples_dir() { return QUADPARAM_SAMPLES_DIR; }

fs::path quadparam_exe() { return QUADPARAM_EXE; }

fs::path temp_dir(const std::string& tag) {
  static std::mt19937_64 rng(static_cast<unsigned>(::getpid()));
  const fs::path base = fs::temp_directory_path() / "quadparam-tests";
  fs::create_directories(base);
  for (;;) {
    fs::path p = base / (tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(rng() % 1000000));
    std::error_code ec;
    if (fs::create_directory(p, ec)) return p;
  }
}

namespace {
int add_vertex(TriangleMesh& m, std::map<std::array<long long, 3>, int>& index, const Vec3& p) {
  const std::array<long long, 3> key{std::llround(p.x() * 1e9), std::llround(p.y() * 1e9), std::llround(p.z() * 1e9)};
  auto it = index.find(key);
  if (it != index.end()) return it->second;
  m.positions.push_back(p);
  index.emplace(key, static_cast<int>(m.positions.size()) - 1);
  return static_cast<int>(m.positions.size()) - 1;
}
void finish(TriangleMesh& m) {
  m.file_vertex_to_vertex.resize(m.positions.size());
  for (std::size_t i = 0; i < m.positions.size(); ++i) m.file_vertex_to_vertex[i] = static_cast<int>(i);
}
} // namespace

TriangleMesh make_cube_triangles(double s) { return make_cube_grid(1, s); }

TriangleMesh make_cube_grid(int n, double s) {
  TriangleMesh m;
  std::map<std::array<long long, 3>, int> index;
  // each face: origin corner, two axes with outward normal = a x b
  const std::array<std::array<Vec3, 3>, 6> faces{{
      {Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1)},  // +x: y, z
      {Vec3(0, 0, 0), Vec3(0, 0, 1), Vec3(0, 1, 0)},  // -x: z, y
      {Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(1, 0, 0)},  // +y: z, x
      {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 0, 1)},  // -y: x, z
      {Vec3(0, 0, 1), Vec3(1, 0, 0), Vec3(0, 1, 0)},  // +z: x, y
      {Vec3(0, 0, 0), Vec3(0, 1, 0), Vec3(1, 0, 0)},  // -z: y, x
  }};
  for (const auto& f : faces) {
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        auto P = [&](int a, int b) {
          return Vec3(s * (f[0] + f[1] * (double(a) / n) + f[2] * (double(b) / n)) - Vec3::Constant(s / 2));
        };
        const int v00 = add_vertex(m, index, P(i, j)), v10 = add_vertex(m, index, P(i + 1, j)),
                  v11 = add_vertex(m, index, P(i + 1, j + 1)), v01 = add_vertex(m, index, P(i, j + 1));
        m.triangles.push_back({v00, v10, v11});
        m.triangles.push_back({v00, v11, v01});
      }
  }
  finish(m);
  return m;
}

TriangleMesh make_tetrahedron() {
  TriangleMesh m;
  m.positions = {Vec3(1, 1, 1), Vec3(-1, -1, 1), Vec3(-1, 1, -1), Vec3(1, -1, -1)};
  m.triangles = {{0, 1, 3}, {0, 2, 1}, {0, 3, 2}, {1, 2, 3}};
  finish(m);
  return m;
}

TriangleMesh make_noisy_sphere() {
  TriangleMesh soup = make_icosphere(4);
  std::mt19937 rng(3);
  std::normal_distribution<double> g(0, 0.4);
  for (Vec3& p : soup.positions) p += Vec3(g(rng), g(rng), g(rng));
  return soup;
}

TriangleMesh make_fan_cylinder(int n) {
  TriangleMesh cyl;
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < n; ++i)
      cyl.positions.emplace_back(0.5 * std::cos(2 * M_PI * i / n), 0.5 * std::sin(2 * M_PI * i / n), k);
  cyl.positions.emplace_back(0, 0, 0);
  cyl.positions.emplace_back(0, 0, 1);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    cyl.triangles.push_back({i, j, n + j});
    cyl.triangles.push_back({i, n + j, n + i});
    cyl.triangles.push_back({2 * n, j, i});
    cyl.triangles.push_back({2 * n + 1, n + i, n + j});
  }
  return cyl;
}

TriangleMesh make_cone(int n) {
  TriangleMesh cone;
  for (int i = 0; i < n; ++i) cone.positions.emplace_back(std::cos(2 * M_PI * i / n), 0, std::sin(2 * M_PI * i / n));
  cone.positions.emplace_back(0, 2, 0);
  cone.positions.emplace_back(0, 0, 0);
  for (int i = 0; i < n; ++i) {
    const int j = (i + 1) % n;
    cone.triangles.push_back({i, n, j});
    cone.triangles.push_back({n + 1, i, j});
  }
  return cone;
}

TriangleMesh make_icosphere(int subdivisions, double radius) {
  TriangleMesh m;
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  m.positions = {Vec3(-1, t, 0), Vec3(1, t, 0), Vec3(-1, -t, 0), Vec3(1, -t, 0), Vec3(0, -1, t), Vec3(0, 1, t),
                 Vec3(0, -1, -t), Vec3(0, 1, -t), Vec3(t, 0, -1), Vec3(t, 0, 1), Vec3(-t, 0, -1), Vec3(-t, 0, 1)};
  m.triangles = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
                 {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
                 {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (auto& p : m.positions) p.normalize();
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.positions.push_back((m.positions[a] + m.positions[b]).normalized());
      const int idx = static_cast<int>(m.positions.size()) - 1;
      mid.emplace(key, idx);
      return idx;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& tri : m.triangles) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    m.triangles = std::move(next);
  }
  for (auto& p : m.positions) p *= radius;
  finish(m);
  return m;
}

TriangleMesh make_torus(int nu, int nv, double R, double r) {
  TriangleMesh m;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2 * M_PI * i / nu, v = 2 * M_PI * j / nv;
      m.positions.emplace_back((R + r * std::cos(v)) * std::cos(u), (R + r * std::cos(v)) * std::sin(u), r * std::sin(v));
    }
  auto id = [&](int i, int j) { return ((i % nu) * nv) + (j % nv); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  finish(m);
  return m;
}

TriangleMesh make_open_cylinder(int nu, int nv, double r, double h) {
  TriangleMesh m;
  for (int j = 0; j <= nv; ++j)
    for (int i = 0; i < nu; ++i) {
      const double u = 2 * M_PI * i / nu;
      m.positions.emplace_back(r * std::cos(u), r * std::sin(u), h * j / nv - h / 2);
    }
  auto id = [&](int i, int j) { return j * nu + (i % nu); };
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nu; ++i) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  finish(m);
  return m;
}

TriangleMesh make_grid(int nx, int ny, double size) {
  TriangleMesh m;
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      m.positions.emplace_back(size * i / nx, size * j / ny, 0.0);
      m.colors.emplace_back(float(i) / nx, float(j) / ny, 0.5f);
    }
  auto id = [&](int i, int j) { return j * (nx + 1) + i; };
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
  finish(m);
  return m;
}

PolyMesh make_quad_cube(double s) {
  PolyMesh m;
  const double h = s / 2;
  m.positions = {Vec3(-h, -h, -h), Vec3(h, -h, -h), Vec3(h, h, -h), Vec3(-h, h, -h),
                 Vec3(-h, -h, h),  Vec3(h, -h, h),  Vec3(h, h, h),  Vec3(-h, h, h)};
  m.add_face({0, 3, 2, 1});
  m.add_face({4, 5, 6, 7});
  m.add_face({0, 1, 5, 4});
  m.add_face({1, 2, 6, 5});
  m.add_face({2, 3, 7, 6});
  m.add_face({3, 0, 4, 7});
  return m;
}

void write_obj(const fs::path& path, const TriangleMesh& mesh) {
  std::ofstream out(path);
  out.precision(17);
  for (std::size_t i = 0; i < mesh.positions.size(); ++i) {
    const Vec3& p = mesh.positions[i];
    out << "v " << p.x() << ' ' << p.y() << ' ' << p.z();
    if (mesh.has_colors()) out << ' ' << mesh.colors[i].x() << ' ' << mesh.colors[i].y() << ' ' << mesh.colors[i].z();
    out << '\n';
  }
  for (const auto& t : mesh.triangles) out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
}

RunResult run_command(const std::string& command, int timeout_seconds) {
  RunResult r;
  const fs::path dir = temp_dir("run");
  const std::string full = "timeout -s KILL " + std::to_string(timeout_seconds) + " sh -c '" + command +
                           "' > " + (dir / "out").string() + " 2> " + (dir / "err").string();
  const int status = std::system(full.c_str());
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  r.out = slurp(dir / "out");
  r.err = slurp(dir / "err");
  fs::remove_all(dir);
  if (WIFEXITED(status)) {
    r.exit_code = WEXITSTATUS(status);
    // sh reports a child killed by signal N as 128 + N
    if (r.exit_code > 128 && r.exit_code < 160) r.signaled = true;
  } else {
    r.signaled = true;
    r.exit_code = -1;
  }
  return r;
}

} // namespace qptest
