// Midpoint refinement of coarse inputs (mesh/refine.h).
#include "quadparam/mesh/refine.h"
#include "quadparam/mesh/topology.h"
#include "test_common.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace quadparam;

namespace {

// the point of triangle t at barycentric (u, v, 1 - u - v)
Vec3 at(const TriangleMesh& m, std::size_t t, double u, double v) {
  const auto& tri = m.triangles[t];
  return u * m.positions[tri[0]] + v * m.positions[tri[1]] + (1 - u - v) * m.positions[tri[2]];
}

} // namespace

TEST_CASE("refinement splits a coarse mesh into fours until it has enough triangles", "[mesh]") {
  const TriangleMesh torus = qptest::make_torus(12, 8); // 192 triangles
  RefineOptions o;
  o.min_triangles = 3000;
  const RefinedMesh r = refine_mesh(torus, o);
  CHECK(r.steps == 2);
  REQUIRE(r.mesh.n_triangles() == 192 * 16);
  // the input's vertices keep their indices and places; one new vertex per edge and step
  for (std::size_t v = 0; v < torus.n_vertices(); ++v) CHECK(r.mesh.positions[v] == torus.positions[v]);
  // closed: V - E + F stays 0 with E = 3F / 2, so V = F / 2
  CHECK(r.mesh.n_vertices() == r.mesh.n_triangles() / 2);
  // the same surface: each child of step two lies in the plane of its input triangle, and
  // the four children of one triangle cover a quarter of its area each
  for (std::size_t t = 0; t < torus.n_triangles(); ++t) {
    const Vec3 n = (torus.positions[torus.triangles[t][1]] - torus.positions[torus.triangles[t][0]])
                       .cross(torus.positions[torus.triangles[t][2]] - torus.positions[torus.triangles[t][0]]);
    double area = 0;
    for (std::size_t c = 16 * t; c < 16 * t + 16; ++c) {
      const auto& k = r.mesh.triangles[c];
      const Vec3 cn = (r.mesh.positions[k[1]] - r.mesh.positions[k[0]]).cross(r.mesh.positions[k[2]] - r.mesh.positions[k[0]]);
      CHECK(cn.normalized().dot(n.normalized()) == Approx(1.0).margin(1e-12)); // same side, same plane
      for (int i = 0; i < 3; ++i)
        CHECK(std::abs((r.mesh.positions[k[i]] - torus.positions[torus.triangles[t][0]]).dot(n.normalized())) < 1e-12);
      area += 0.5 * cn.norm();
    }
    CHECK(area == Approx(0.5 * n.norm()).epsilon(1e-12));
  }
  // the same topology
  const TopologySummary a = summarize_topology(torus, build_topology(torus));
  const TopologySummary b = summarize_topology(r.mesh, build_topology(r.mesh));
  CHECK(b.genus == a.genus);
  CHECK(b.components == a.components);
  CHECK(b.boundary_loops == a.boundary_loops);
  CHECK(b.non_manifold_edges == 0);
  CHECK(b.non_manifold_vertices == 0);
  // enough triangles already: nothing to do
  CHECK(refine_mesh(torus, RefineOptions{192, 6}).steps == 0);
  CHECK(refine_mesh(torus, RefineOptions{0, 6}).steps == 0);
  CHECK(refine_mesh(torus, RefineOptions{1 << 30, 1}).steps == 1);
}

TEST_CASE("refinement interpolates colours, normals and texture coordinates and splits feature edges", "[mesh]") {
  TriangleMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(1, 1, 0.5)};
  m.triangles = {{0, 1, 2}, {1, 3, 2}};
  m.colors = {Vec3f(1, 0, 0), Vec3f(0, 1, 0), Vec3f(0, 0, 1), Vec3f(1, 1, 1)};
  m.normals = {Vec3f(0, 0, 1), Vec3f(1, 0, 0), Vec3f(0, 0, 1), Vec3f(0, 0, 1)};
  m.corner_uvs = {{Vec2f(0, 0), Vec2f(1, 0), Vec2f(0, 1)}, {Vec2f(0.5f, 0.5f), Vec2f(0.75f, 0.75f), Vec2f(0.5f, 1)}};
  m.triangle_texture = {0, -1};
  m.textures.resize(1);
  m.file_vertex_to_vertex = {0, 1, 2, 3, -1};
  const std::vector<std::array<int, 2>> features = {{1, 2}, {0, 3}}; // an edge, and a pair that is not one
  RefineOptions o;
  o.min_triangles = 9; // 2 -> 8 -> 32
  const RefinedMesh r = refine_mesh(m, o, features);
  REQUIRE(r.steps == 2);
  REQUIRE(r.mesh.n_triangles() == 32);
  CHECK(r.mesh.colors.size() == r.mesh.n_vertices());
  CHECK(r.mesh.normals.size() == r.mesh.n_vertices());
  CHECK(r.mesh.corner_uvs.size() == 32);
  CHECK(r.mesh.triangle_texture.size() == 32);
  CHECK(r.mesh.textures.size() == 1);
  CHECK(r.mesh.file_vertex_to_vertex == m.file_vertex_to_vertex);
  // every value is the input's linear interpolation at the point: find each refined vertex's
  // barycentric coordinates in its input triangle (children of t are 16t .. 16t + 15)
  for (std::size_t t = 0; t < 2; ++t)
    for (std::size_t c = 16 * t; c < 16 * t + 16; ++c) {
      CHECK(r.mesh.triangle_texture[c] == m.triangle_texture[t]);
      for (int i = 0; i < 3; ++i) {
        const int v = r.mesh.triangles[c][i];
        const auto& tri = m.triangles[t];
        const Vec3 p0 = m.positions[tri[0]], p1 = m.positions[tri[1]], p2 = m.positions[tri[2]];
        Eigen::Matrix<double, 3, 2> A;
        A << p0 - p2, p1 - p2;
        const Eigen::Vector2d uv = A.colPivHouseholderQr().solve(r.mesh.positions[v] - p2);
        CHECK((at(m, t, uv[0], uv[1]) - r.mesh.positions[v]).norm() < 1e-12);
        const Vec3f col = float(uv[0]) * m.colors[tri[0]] + float(uv[1]) * m.colors[tri[1]] +
                          float(1 - uv[0] - uv[1]) * m.colors[tri[2]];
        CHECK((col - r.mesh.colors[v]).norm() < 1e-5f);
        const Vec2f tex = float(uv[0]) * m.corner_uvs[t][0] + float(uv[1]) * m.corner_uvs[t][1] +
                          float(1 - uv[0] - uv[1]) * m.corner_uvs[t][2];
        CHECK((tex - r.mesh.corner_uvs[c][i]).norm() < 1e-5f);
        CHECK(r.mesh.normals[v].norm() == Approx(1.0f).margin(1e-5));
      }
    }
  // the shared edge (1, 2) became four edges of the refined mesh, end to end; (0, 3) stays
  REQUIRE(r.edges.size() == 5);
  CHECK(r.edges.front()[0] == 1);
  for (std::size_t k = 0; k + 1 < 4; ++k) CHECK(r.edges[k][1] == r.edges[k + 1][0]);
  CHECK(r.edges[3][1] == 2);
  CHECK(r.edges[4] == std::array<int, 2>{0, 3});
  for (std::size_t k = 0; k < 4; ++k) {
    bool is_edge = false;
    for (const auto& tri : r.mesh.triangles)
      for (int i = 0; i < 3; ++i)
        is_edge = is_edge || (tri[i] == r.edges[k][0] && tri[(i + 1) % 3] == r.edges[k][1]) ||
                  (tri[i] == r.edges[k][1] && tri[(i + 1) % 3] == r.edges[k][0]);
    CHECK(is_edge);
  }
}
