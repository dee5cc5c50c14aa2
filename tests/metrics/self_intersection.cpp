// Self-intersection count of polygon meshes: clean closed meshes give 0, crossings mark exactly the
// faces involved.
#include "quadparam/metrics/self_intersection.h"
#include "test_common.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace quadparam;

namespace {

PolyMesh to_poly(const TriangleMesh& m) {
  PolyMesh p;
  p.positions = m.positions;
  for (const auto& t : m.triangles) p.add_face({t[0], t[1], t[2]});
  return p;
}

// A unit square in the plane z = 0 and a unit square standing in the plane x = 0.5 that crosses it.
PolyMesh crossing_squares(double stand_z0) {
  PolyMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0),
                 Vec3(0.5, 0.25, stand_z0), Vec3(0.5, 0.75, stand_z0), Vec3(0.5, 0.75, stand_z0 + 1),
                 Vec3(0.5, 0.25, stand_z0 + 1)};
  m.add_face({0, 1, 2, 3});
  m.add_face({4, 5, 6, 7});
  return m;
}

} // namespace

TEST_CASE("self-intersections: clean closed meshes have none", "[metrics]") {
  CHECK(count_self_intersections(qptest::make_quad_cube()).faces == 0);
  const SelfIntersections s = count_self_intersections(to_poly(qptest::make_icosphere(3)));
  CHECK(s.faces == 0);
  CHECK(s.edges_tested == 1280 * 3 / 2); // each edge of the closed sphere once
  CHECK(count_self_intersections(to_poly(qptest::make_torus(24, 12))).faces == 0);
  CHECK(count_self_intersections(PolyMesh{}).faces == 0);
}

TEST_CASE("self-intersections: two crossing squares are both counted, apart they are not", "[metrics]") {
  CHECK(count_self_intersections(crossing_squares(-0.5)).faces == 2);
  CHECK(count_self_intersections(crossing_squares(0.1)).faces == 0);  // standing above the floor
}

TEST_CASE("self-intersections: a sphere pushed through itself marks only the crossing faces", "[metrics]") {
  // Two icospheres overlapping as one mesh: the faces of each inside the other's surface band cross.
  TriangleMesh a = qptest::make_icosphere(2);
  const TriangleMesh b = qptest::make_icosphere(2);
  const int n = static_cast<int>(a.positions.size());
  for (const Vec3& p : b.positions) a.positions.push_back(p + Vec3(1.2, 0, 0));
  for (const auto& t : b.triangles) a.triangles.push_back({t[0] + n, t[1] + n, t[2] + n});
  const PolyMesh m = to_poly(a);
  const SelfIntersections s = count_self_intersections(m);
  // Reference: a face with a vertex well inside the other sphere's polyhedron (distance < 0.95 from
  // its centre, below its inradius) and one outside its circumsphere (> 1) crosses its surface.
  long long straddling = 0, marked = 0, straddling_marked = 0;
  REQUIRE(s.intersecting.size() == static_cast<std::size_t>(m.n_faces()));
  for (int f = 0; f < m.n_faces(); ++f) {
    const Vec3 c = f < static_cast<int>(b.triangles.size()) ? Vec3(1.2, 0, 0) : Vec3(0, 0, 0);
    int in = 0, outside = 0;
    for (int v : m.face(f)) {
      const double d = (m.positions[v] - c).norm();
      in += d < 0.95;
      outside += d > 1.0;
    }
    if (in > 0 && outside > 0) ++straddling;
    if (in > 0 && outside > 0 && s.intersecting[f]) ++straddling_marked;
    marked += s.intersecting[f];
  }
  CHECK(marked == s.faces);
  CHECK(straddling_marked == straddling); // the flags name the crossing faces
  CHECK(straddling > 0);
  CHECK(s.faces >= straddling);
  CHECK(s.faces < m.n_faces() / 2);
}

TEST_CASE("self-intersections: bad indices are refused", "[metrics]") {
  PolyMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0)};
  m.add_face({0, 1, 5});
  CHECK_THROWS_AS(count_self_intersections(m), std::invalid_argument);
}

TEST_CASE("self-intersections: coplanar overlaps are not crossings, whatever the BVH", "[metrics]") {
  // Two unit squares overlapping in one plane (each edge of one lies in the other's plane), and a
  // finely triangulated flat grid: nothing pierces anything.
  PolyMesh flat;
  flat.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0),
                    Vec3(0.5, 0.5, 0), Vec3(1.5, 0.5, 0), Vec3(1.5, 1.5, 0), Vec3(0.5, 1.5, 0)};
  flat.add_face({0, 1, 2, 3});
  flat.add_face({4, 5, 6, 7});
  CHECK(count_self_intersections(flat).faces == 0);
  // The same pair with the second square tilted out of the plane by 30 degrees about y = 0.9:
  // now its side edges pierce the first square at (0.5, 0.9) and the first square's edge x = 1
  // pierces it.
  PolyMesh tilted = flat;
  const double c = std::cos(0.5236), s = std::sin(0.5236);
  for (int v = 4; v < 8; ++v) {
    const Vec3 p = tilted.positions[v];
    tilted.positions[v] = Vec3(p.x(), 0.9 + (p.y() - 0.9) * c, -(p.y() - 0.9) * s);
  }
  CHECK(count_self_intersections(tilted).faces == 2);
}

namespace {

// Two icospheres of radius 1, their centres `gap` apart along x, as one triangle mesh.
TriangleMesh two_spheres(double gap) {
  TriangleMesh a = qptest::make_icosphere(3);
  const TriangleMesh b = qptest::make_icosphere(3);
  const int n = static_cast<int>(a.positions.size());
  for (const Vec3& p : b.positions) a.positions.push_back(p + Vec3(gap, 0, 0));
  for (const auto& t : b.triangles) a.triangles.push_back({t[0] + n, t[1] + n, t[2] + n});
  return a;
}

} // namespace

TEST_CASE("self-intersections inherited from an input that crosses itself are told apart", "[metrics]") {
  const TriangleMesh overlapping = two_spheres(1.0), apart = two_spheres(3.0);
  const SelfIntersections input_crossing = count_self_intersections(overlapping);
  REQUIRE(input_crossing.intersecting.size() == overlapping.triangles.size());
  REQUIRE(input_crossing.faces > 0);
  CHECK(count_self_intersections(apart).faces == 0);
  // a fit as faithful as can be (the input itself, as polygons): every crossing is the input's
  const PolyMesh fit = to_poly(overlapping);
  const SelfIntersections found = count_self_intersections(fit);
  CHECK(found.faces == input_crossing.faces);
  const InheritedIntersections same = inherited_intersections(fit, found, overlapping, input_crossing);
  CHECK(same.faces == found.faces);
  CHECK(same.input_triangles == input_crossing.faces);
  // the same crossing fitted to an input whose spheres lie apart: none is the input's
  const SelfIntersections apart_crossing = count_self_intersections(apart);
  const InheritedIntersections none = inherited_intersections(fit, found, apart, apart_crossing);
  CHECK(none.faces == 0);
  CHECK(none.input_triangles == 0);
  // and a crossing far from where the input crosses itself is not excused: the same input moved
  // two diameters along y (it crosses itself as much, elsewhere)
  TriangleMesh moved = overlapping;
  for (Vec3& p : moved.positions) p += Vec3(0, 4, 0);
  const InheritedIntersections far = inherited_intersections(fit, found, moved, count_self_intersections(moved));
  CHECK(far.input_triangles == input_crossing.faces);
  CHECK(far.faces == 0);
  CHECK_THROWS_AS(inherited_intersections(fit, SelfIntersections{}, overlapping, input_crossing), std::invalid_argument);
}
