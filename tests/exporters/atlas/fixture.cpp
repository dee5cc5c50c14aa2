#include "fixture.h"

#include "test_common.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <tuple>

using namespace quadparam;

namespace qpfix {

namespace {
struct FaceAxes {
  int a, s, u, v;
};
// 0:+X 1:-X 2:+Y 3:-Y 4:+Z 5:-Z, with e_u x e_v = outward normal.
const FaceAxes kFaces[6] = {{0, 1, 1, 2}, {0, -1, 2, 1}, {1, 1, 2, 0}, {1, -1, 0, 2}, {2, 1, 0, 1}, {2, -1, 1, 0}};
} // namespace

PolyMesh make_quad_cube_grid(int n, double size) {
  PolyMesh m;
  std::map<std::tuple<int, int, int>, int> index;
  const double h = size / 2;
  auto vertex = [&](const int (&c)[3]) {
    const auto key = std::make_tuple(c[0], c[1], c[2]);
    auto it = index.find(key);
    if (it != index.end()) return it->second;
    m.positions.emplace_back(h * c[0] / n, h * c[1] / n, h * c[2] / n);
    const int id = static_cast<int>(m.positions.size()) - 1;
    index.emplace(key, id);
    return id;
  };
  for (const FaceAxes& f : kFaces)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        int ids[4];
        const int di[4] = {0, 1, 1, 0}, dj[4] = {0, 0, 1, 1};
        for (int k = 0; k < 4; ++k) {
          int c[3] = {0, 0, 0};
          c[f.a] = f.s * n;
          c[f.u] = 2 * (i + di[k]) - n;
          c[f.v] = 2 * (j + dj[k]) - n;
          ids[k] = vertex(c);
        }
        m.add_face({ids[0], ids[1], ids[2], ids[3]});
      }
  return m;
}

int cube_grid_face(const Vec3& p, int n) {
  int a = 0;
  for (int k = 1; k < 3; ++k)
    if (std::abs(p[k]) > std::abs(p[a])) a = k;
  const int s = p[a] >= 0 ? 1 : -1;
  for (int f = 0; f < 6; ++f) {
    if (kFaces[f].a != a || kFaces[f].s != s) continue;
    const double u = p[kFaces[f].u] / std::abs(p[a]), v = p[kFaces[f].v] / std::abs(p[a]);
    const int i = std::clamp(static_cast<int>(std::floor((u + 1) / 2 * n)), 0, n - 1);
    const int j = std::clamp(static_cast<int>(std::floor((v + 1) / 2 * n)), 0, n - 1);
    return f * n * n + j * n + i;
  }
  return -1;
}

PolyMesh midpoint_subdivide(const PolyMesh& mesh, std::vector<int>& parent,
                            const std::function<Vec3(const Vec3&)>& project) {
  PolyMesh out;
  out.positions = mesh.positions;
  std::map<std::pair<int, int>, int> mid;
  auto edge_point = [&](int a, int b) {
    const auto key = std::minmax(a, b);
    auto it = mid.find(key);
    if (it != mid.end()) return it->second;
    out.positions.push_back(project(0.5 * (mesh.positions[a] + mesh.positions[b])));
    const int id = static_cast<int>(out.positions.size()) - 1;
    mid.emplace(key, id);
    return id;
  };
  parent.clear();
  for (int f = 0; f < mesh.n_faces(); ++f) {
    const auto v = mesh.face(f);
    Vec3 c = Vec3::Zero();
    for (int x : v) c += mesh.positions[x];
    out.positions.push_back(project(c / 4));
    const int cc = static_cast<int>(out.positions.size()) - 1;
    const int m01 = edge_point(v[0], v[1]), m12 = edge_point(v[1], v[2]), m23 = edge_point(v[2], v[3]),
              m30 = edge_point(v[3], v[0]);
    out.add_face({v[0], m01, cc, m30});
    out.add_face({m01, v[1], m12, cc});
    out.add_face({cc, m12, v[2], m23});
    out.add_face({m30, cc, m23, v[3]});
    for (int k = 0; k < 4; ++k) parent.push_back(f);
  }
  return out;
}

Hierarchy make_hierarchy(const PolyMesh& base, int levels, const std::function<Vec3(const Vec3&)>& project) {
  Hierarchy h;
  h.levels.push_back(base);
  h.face_base.emplace_back(base.n_faces());
  for (int f = 0; f < base.n_faces(); ++f) h.face_base[0][f] = f;
  h.face_parent.emplace_back();
  h.details.emplace_back();
  for (int k = 1; k < levels; ++k) {
    std::vector<int> parent;
    h.levels.push_back(midpoint_subdivide(h.levels.back(), parent, project));
    std::vector<int> fb(parent.size());
    for (std::size_t f = 0; f < parent.size(); ++f) fb[f] = h.face_base[k - 1][parent[f]];
    h.face_base.push_back(fb);
    h.face_parent.push_back(parent);
    h.details.emplace_back(h.levels.back().positions.size(), Vec3::Zero());
  }
  return h;
}

Vec3 sphere_color(const Vec3& d) {
  return Vec3(0.5 + 0.4 * std::sin(2.0 * d.x() + 0.5), 0.5 + 0.4 * std::cos(1.5 * d.y() - 0.3),
              0.5 + 0.4 * std::sin(1.7 * d.z() + 1.1 * d.x()));
}

Scene make_sphere_scene(int n, int levels, int input_subdivisions, double r) {
  Scene s;
  s.input = qptest::make_icosphere(input_subdivisions, r);
  for (const Vec3& p : s.input.positions) s.input.colors.push_back(sphere_color(p.normalized()).cast<float>());
  auto project = [r](const Vec3& p) { return Vec3(p.normalized() * r); };
  PolyMesh base = make_quad_cube_grid(n, 2.0);
  for (Vec3& p : base.positions) p = project(p);
  s.domain.base = base;
  s.domain.coarse = base;
  for (int f = 0; f < base.n_faces(); ++f) s.domain.base_face_region.push_back(f);
  for (const auto& t : s.input.triangles) {
    const Vec3 c = (s.input.positions[t[0]] + s.input.positions[t[1]] + s.input.positions[t[2]]) / 3;
    const int f = cube_grid_face(c, n);
    s.domain.triangle_base_face.push_back(f);
    s.domain.triangle_region.push_back(f);
  }
  s.hierarchy = make_hierarchy(base, levels, project);
  return s;
}

Vec3f cube_face_color(int axis, int sign) {
  const float palette[6][3] = {{200, 30, 30}, {30, 200, 30}, {30, 30, 200}, {220, 200, 40}, {40, 210, 220}, {210, 60, 200}};
  const int f = 2 * axis + (sign > 0 ? 0 : 1);
  return Vec3f(palette[f][0], palette[f][1], palette[f][2]) / 255.0f;
}

Scene make_cube_scene(int levels, int m, bool textured) {
  Scene s;
  TriangleMesh& in = s.input;
  const double h = 0.5;
  if (textured) {
    Image tex;
    tex.width = 6;
    tex.height = 1;
    tex.source = "cube palette";
    for (int f = 0; f < 6; ++f) {
      const Vec3f c = cube_face_color(kFaces[f].a, kFaces[f].s) * 255.0f;
      for (int k = 0; k < 3; ++k) tex.rgba.push_back(static_cast<std::uint8_t>(std::lround(c[k])));
      tex.rgba.push_back(255);
    }
    in.textures.push_back(tex);
  }
  for (int f = 0; f < 6; ++f) {
    const FaceAxes& a = kFaces[f];
    const int first = static_cast<int>(in.positions.size());
    for (int j = 0; j <= m; ++j)
      for (int i = 0; i <= m; ++i) {
        Vec3 p = Vec3::Zero();
        p[a.a] = a.s * h;
        p[a.u] = -h + 2 * h * i / m;
        p[a.v] = -h + 2 * h * j / m;
        in.positions.push_back(p);
        if (!textured) in.colors.push_back(cube_face_color(a.a, a.s));
      }
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        const int v00 = first + j * (m + 1) + i, v10 = v00 + 1, v01 = v00 + m + 1, v11 = v01 + 1;
        in.triangles.push_back({v00, v10, v11});
        in.triangles.push_back({v00, v11, v01});
        for (int k = 0; k < 2; ++k) {
          s.domain.triangle_base_face.push_back(f);
          s.domain.triangle_region.push_back(f);
          if (textured) {
            const Vec2f uv((f + 0.5f) / 6.0f, 0.5f);
            in.corner_uvs.push_back({uv, uv, uv});
            in.triangle_texture.push_back(0);
          }
        }
      }
  }
  PolyMesh base = make_quad_cube_grid(1, 1.0);
  s.domain.base = base;
  s.domain.coarse = base;
  for (int f = 0; f < base.n_faces(); ++f) s.domain.base_face_region.push_back(f);
  s.hierarchy = make_hierarchy(base, levels, [](const Vec3& p) { return p; });
  return s;
}

Scene make_region_cube_scene(int levels) {
  Scene s = make_cube_scene(levels, 4, false);
  const quadparam::PolyMesh base = make_quad_cube_grid(2, 1.0);
  s.domain.base = base;
  s.domain.coarse = base;
  s.domain.base_face_region.clear();
  for (int f = 0; f < base.n_faces(); ++f) {
    quadparam::Vec3 c = quadparam::Vec3::Zero();
    for (int v : base.face(f)) c += base.positions[v];
    int axis = 0;
    c.cwiseAbs().maxCoeff(&axis);
    s.domain.base_face_region.push_back(2 * axis + (c[axis] > 0 ? 1 : 0));
  }
  s.domain.triangle_base_face.clear();
  for (const auto& t : s.input.triangles)
    s.domain.triangle_base_face.push_back(
        cube_grid_face((s.input.positions[t[0]] + s.input.positions[t[1]] + s.input.positions[t[2]]) / 3.0, 2));
  s.hierarchy = make_hierarchy(base, levels, [](const quadparam::Vec3& p) { return p; });
  return s;
}

} // namespace qpfix
