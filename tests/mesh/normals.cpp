// Vertex normals stored in the input (TriangleMesh::normals): OBJ vn, PLY nx/ny/nz, glTF NORMAL
// written procedurally by the tests and read back by load_mesh(); their path through validate_mesh()
// (welding, splits, removal of unreferenced vertices, reorientation) and the replacement of zero or
// non-finite normals by geometric ones.
#include "quadparam/mesh/load.h"
#include "quadparam/mesh/validate.h"

#include "mesh_files.h"
#include "test_common.h"

#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string_view>

using namespace quadparam;
namespace fs = std::filesystem;

namespace {

bool has_repair(const std::vector<std::string>& repairs, const std::string& needle) {
  for (const std::string& s : repairs)
    if (s.find(needle) != std::string::npos) return true;
  return false;
}

double angle_deg(const Vec3& a, const Vec3& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / M_PI;
}

//! A smooth field of unit vectors tilted away from the radial direction u of a unit sphere by up to
//! ~25 degrees (a known, non-geometric normal field).
Vec3 tilted(const Vec3& p) {
  const Vec3 u = p.normalized();
  const Vec3 w(std::sin(3 * u.y()), std::sin(3 * u.z() + 1), std::sin(3 * u.x() + 2));
  return (u + 0.3 * (w - u * u.dot(w))).normalized();
}

std::string num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

//! The loaded normal of every file vertex equals the expected one (a unit vector) within tol_deg.
void check_file_normals(const LoadResult& r, const std::vector<Vec3>& expected, double tol_deg) {
  REQUIRE(r.mesh.has_normals());
  REQUIRE(r.mesh.normals.size() == r.mesh.positions.size());
  REQUIRE(r.mesh.file_vertex_to_vertex.size() == expected.size());
  double worst = 0;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const int v = r.mesh.file_vertex_to_vertex[i];
    REQUIRE(v >= 0);
    const Vec3 n = r.mesh.normals[v].cast<double>();
    REQUIRE(std::abs(n.norm() - 1) < 1e-5);
    worst = std::max(worst, angle_deg(n, expected[i]));
  }
  INFO("worst angle " << worst);
  CHECK(worst < tol_deg);
}

//! Appends the parts (piecewise: GCC 12 reports -Wrestrict false positives for chains of
//! "literal" + std::string temporaries).
void append(std::string& out, std::initializer_list<std::string_view> parts) {
  for (std::string_view p : parts) out += p;
}

template <class T>
void put(std::string& out, T v, bool big_endian) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian) std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}

} // namespace

TEST_CASE("OBJ: vn normals through v//vn, v/vt/vn and negative indices, normalized", "[mesh][load][normals]") {
  const fs::path dir = qptest::temp_dir("normals_obj");
  const TriangleMesh sphere = qptest::make_icosphere(2);
  const std::size_t nv = sphere.n_vertices();
  std::vector<Vec3> expected;
  for (const Vec3& p : sphere.positions) expected.push_back(tilted(p));
  // vn written in reverse vertex order and with lengths 1..3 (normalized on reading).
  std::string v_lines, vn_lines, vt_lines;
  for (const Vec3& p : sphere.positions) v_lines += "v " + num(p.x()) + " " + num(p.y()) + " " + num(p.z()) + "\n";
  for (std::size_t k = 0; k < nv; ++k) {
    const std::size_t i = nv - 1 - k;
    const Vec3 n = expected[i] * (1.0 + i % 3);
    vn_lines += "vn " + num(n.x()) + " " + num(n.y()) + " " + num(n.z()) + "\n";
  }
  for (std::size_t i = 0; i < nv; ++i) vt_lines += "vt " + num(0.5 + 0.4 * sphere.positions[i].x()) + " 0.5\n";
  std::string f_slash, f_full;
  for (const auto& t : sphere.triangles) {
    f_slash += "f";
    f_full += "f";
    for (int v : t) {
      const std::size_t vn = nv - static_cast<std::size_t>(v); // 1-based index of vertex v's normal
      append(f_slash, {" ", std::to_string(v + 1), "//", std::to_string(vn)});
      // negative (relative) indices for all three
      const std::string rel = std::to_string(v - static_cast<long long>(nv));
      append(f_full, {" ", rel, "/", rel, "/", std::to_string(static_cast<long long>(vn) - 1 - static_cast<long long>(nv))});
    }
    f_slash += "\n";
    f_full += "\n";
  }
  qptest::write_text(dir / "slash.obj", v_lines + vn_lines + f_slash);
  qptest::write_text(dir / "full.obj", v_lines + vt_lines + vn_lines + f_full);
  for (const char* name : {"slash.obj", "full.obj"}) {
    INFO(name);
    const LoadResult r = load_mesh((dir / name).string());
    CHECK(r.mesh.n_vertices() == nv);
    check_file_normals(r, expected, 1e-3);
    CHECK_FALSE(has_repair(r.report.repairs, "normal"));
  }
  // Without vn: no normals.
  qptest::write_obj(dir / "plain.obj", sphere);
  CHECK_FALSE(load_mesh((dir / "plain.obj").string()).mesh.has_normals());
}

TEST_CASE("OBJ: a vertex with different vn on its corners takes the angle-weighted mean", "[mesh][load][normals]") {
  // A cube whose faces each carry their own face normal (a faceted export). Triangulated, a corner
  // vertex has 1 or 2 corners in each of its three faces, so a plain mean over corners would lean
  // towards some faces; weighting by the corner angles (90 degrees per face) gives the diagonal.
  const fs::path dir = qptest::temp_dir("normals_obj_corners");
  const TriangleMesh cube = qptest::make_cube_triangles();
  std::string v_lines;
  for (const Vec3& p : cube.positions) v_lines += "v " + num(p.x()) + " " + num(p.y()) + " " + num(p.z()) + "\n";
  const char* vn_lines = "vn 1 0 0\nvn -1 0 0\nvn 0 1 0\nvn 0 -1 0\nvn 0 0 1\nvn 0 0 -1\n";
  auto face_normal_index = [&](const std::array<int, 3>& t) {
    const Vec3 n = (cube.positions[t[1]] - cube.positions[t[0]]).cross(cube.positions[t[2]] - cube.positions[t[0]]);
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(n[k]) > std::abs(n[axis])) axis = k;
    return 2 * axis + (n[axis] > 0 ? 0 : 1) + 1;
  };
  std::string f_lines;
  bool unbalanced = false; // some vertex has an unequal number of corners in two of its faces
  std::vector<std::array<int, 6>> corners_per_face(cube.n_vertices(), std::array<int, 6>{});
  for (const auto& t : cube.triangles) {
    const int n = face_normal_index(t);
    f_lines += "f";
    for (int v : t) {
      append(f_lines, {" ", std::to_string(v + 1), "//", std::to_string(n)});
      ++corners_per_face[v][n - 1];
    }
    f_lines += "\n";
  }
  for (const auto& c : corners_per_face) {
    int lo = 99, hi = 0;
    for (int k : c)
      if (k > 0) lo = std::min(lo, k), hi = std::max(hi, k);
    unbalanced |= lo != hi;
  }
  REQUIRE(unbalanced); // the test means something only then
  qptest::write_text(dir / "faceted.obj", v_lines + vn_lines + f_lines);
  // The same cube as quads.
  const PolyMesh quads = qptest::make_quad_cube();
  std::string qv, qf;
  for (const Vec3& p : quads.positions) qv += "v " + num(p.x()) + " " + num(p.y()) + " " + num(p.z()) + "\n";
  for (int f = 0; f < quads.n_faces(); ++f) {
    const auto fv = quads.face(f);
    const Vec3 n = (quads.positions[fv[1]] - quads.positions[fv[0]]).cross(quads.positions[fv[2]] - quads.positions[fv[0]]);
    int axis = 0;
    for (int k = 1; k < 3; ++k)
      if (std::abs(n[k]) > std::abs(n[axis])) axis = k;
    const int ni = 2 * axis + (n[axis] > 0 ? 0 : 1) + 1;
    qf += "f";
    for (int v : fv) append(qf, {" ", std::to_string(v + 1), "//", std::to_string(ni)});
    qf += "\n";
  }
  qptest::write_text(dir / "quads.obj", qv + vn_lines + qf);
  for (const char* name : {"faceted.obj", "quads.obj"}) {
    INFO(name);
    const LoadResult r = load_mesh((dir / name).string());
    REQUIRE(r.mesh.has_normals());
    REQUIRE(r.mesh.n_vertices() == 8);
    for (std::size_t v = 0; v < 8; ++v) {
      const Vec3 diagonal = r.mesh.positions[v].normalized(); // corners at (+-0.5, +-0.5, +-0.5)
      CHECK(angle_deg(r.mesh.normals[v].cast<double>(), diagonal) < 1e-3);
    }
  }
}

TEST_CASE("OBJ: partial or out-of-range normals are dropped, zero / NaN / malformed ones replaced", "[mesh][load][normals]") {
  const fs::path dir = qptest::temp_dir("normals_obj_bad");
  const std::string tet_v = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";
  // Only the corners of one face carry normals: vertex 4 has none, so none are kept.
  qptest::write_text(dir / "partial.obj", tet_v + "vn 0 0 -1\nf 1//1 3//1 2//1\nf 1 2 4\nf 2 3 4\nf 3 1 4\n");
  const LoadResult partial = load_mesh((dir / "partial.obj").string());
  CHECK_FALSE(partial.mesh.has_normals());
  CHECK(has_repair(partial.report.repairs, "vertex normals on only 3 of 4 vertices"));
  CHECK(partial.mesh.n_triangles() == 4);
  // A normal index beyond the vn list (or before its start) drops the normals, the file still loads.
  for (const std::string& ref : {std::string("9"), std::string("-5")}) {
    qptest::write_text(dir / "range.obj", tet_v + "vn 0 0 -1\nf 1//1 3//1 2//" + ref + "\nf 1 2 4\nf 2 3 4\nf 3 1 4\n");
    const LoadResult range = load_mesh((dir / "range.obj").string());
    INFO(ref);
    CHECK_FALSE(range.mesh.has_normals());
    CHECK(has_repair(range.report.repairs, "normal index out of range"));
    CHECK(range.mesh.n_triangles() == 4);
  }
  // Index 0 stays an error, as for the other OBJ indices.
  qptest::write_text(dir / "zero_index.obj", tet_v + "vn 0 0 -1\nf 1//0 3//1 2//1\nf 1 2 4\nf 2 3 4\nf 3 1 4\n");
  CHECK_THROWS_AS(load_mesh((dir / "zero_index.obj").string()), InputError);

  // Zero, NaN, infinite and malformed normals become the geometric vertex normal.
  const TriangleMesh sphere = qptest::make_icosphere(1);
  std::string text;
  for (const Vec3& p : sphere.positions) text += "v " + num(p.x()) + " " + num(p.y()) + " " + num(p.z()) + "\n";
  const std::size_t bad[4] = {2, 5, 7, 11};
  for (std::size_t i = 0; i < sphere.n_vertices(); ++i) {
    const Vec3 n = tilted(sphere.positions[i]);
    if (i == bad[0]) text += "vn 0 0 0\n";
    else if (i == bad[1]) text += "vn nan nan nan\n";
    else if (i == bad[2]) text += "vn 1 inf 0\n";
    else if (i == bad[3]) text += "vn 1 x 0\n";
    else text += "vn " + num(n.x()) + " " + num(n.y()) + " " + num(n.z()) + "\n";
  }
  for (const auto& t : sphere.triangles)
    text += "f " + std::to_string(t[0] + 1) + "//" + std::to_string(t[0] + 1) + " " + std::to_string(t[1] + 1) + "//" +
            std::to_string(t[1] + 1) + " " + std::to_string(t[2] + 1) + "//" + std::to_string(t[2] + 1) + "\n";
  qptest::write_text(dir / "invalid.obj", text);
  const LoadResult r = load_mesh((dir / "invalid.obj").string());
  REQUIRE(r.mesh.has_normals());
  CHECK(has_repair(r.report.repairs, "replaced 4 invalid vertex normals"));
  CHECK(has_repair(r.report.repairs, "1 malformed vn lines"));
  const std::vector<Vec3> geometric = vertex_normals(r.mesh);
  for (std::size_t i = 0; i < sphere.n_vertices(); ++i) {
    const int v = r.mesh.file_vertex_to_vertex[i];
    const bool is_bad = std::find(std::begin(bad), std::end(bad), i) != std::end(bad);
    const Vec3 n = r.mesh.normals[v].cast<double>();
    INFO("vertex " << i);
    REQUIRE(std::isfinite(n.norm()));
    if (is_bad) CHECK(angle_deg(n, geometric[v]) < 1e-4);
    else CHECK(angle_deg(n, tilted(sphere.positions[i])) < 1e-3);
  }
}

TEST_CASE("PLY: nx ny nz of any numeric type, ascii and binary", "[mesh][load][normals]") {
  const fs::path dir = qptest::temp_dir("normals_ply");
  const TriangleMesh sphere = qptest::make_icosphere(2);
  struct Kind {
    const char* type;
    double scale; // file value = scale * unit normal, rounded for integer types
    bool integer;
  };
  for (const Kind kind : {Kind{"float", 1.0, false}, Kind{"double", 3.0, false}, Kind{"short", 30000.0, true}, Kind{"char", 100.0, true},
                          Kind{"int", 1e6, true}}) {
    for (const char* names : {"n", "normal_"}) {
      for (const char* format : {"ascii", "binary_little_endian", "binary_big_endian"}) {
        const bool ascii = std::string(format) == "ascii", be = std::string(format) == "binary_big_endian";
        const std::string nx = std::string(names) == "n" ? "nx" : "normal_x", ny = std::string(names) == "n" ? "ny" : "normal_y",
                          nz = std::string(names) == "n" ? "nz" : "normal_z";
        std::string out = "ply\nformat " + std::string(format) + " 1.0\nelement vertex " + std::to_string(sphere.n_vertices()) +
                          "\nproperty float x\nproperty " + kind.type + " " + nx + "\nproperty float y\nproperty float z\nproperty " +
                          kind.type + " " + ny + "\nproperty " + kind.type + " " + nz + "\nelement face " +
                          std::to_string(sphere.n_triangles()) + "\nproperty list uchar int vertex_indices\nend_header\n";
        std::vector<Vec3> expected;
        for (const Vec3& p : sphere.positions) {
          Vec3 n = tilted(p) * kind.scale;
          if (kind.integer) n = n.array().round().matrix();
          expected.push_back(n.normalized());
          const double vals[6] = {p.x(), n.x(), p.y(), p.z(), n.y(), n.z()};
          const bool is_normal[6] = {false, true, false, false, true, true};
          for (int k = 0; k < 6; ++k) {
            if (ascii) {
              out += (kind.integer && is_normal[k] ? std::to_string(static_cast<long long>(vals[k])) : num(vals[k])) + (k < 5 ? " " : "\n");
            } else if (!is_normal[k] || std::string(kind.type) == "float") {
              put(out, static_cast<float>(vals[k]), be);
            } else if (std::string(kind.type) == "double") {
              put(out, vals[k], be);
            } else if (std::string(kind.type) == "short") {
              put(out, static_cast<std::int16_t>(vals[k]), be);
            } else if (std::string(kind.type) == "char") {
              put(out, static_cast<std::int8_t>(vals[k]), be);
            } else {
              put(out, static_cast<std::int32_t>(vals[k]), be);
            }
          }
        }
        for (const auto& t : sphere.triangles) {
          if (ascii) {
            out += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + "\n";
          } else {
            put(out, std::uint8_t(3), be);
            for (int v : t) put(out, static_cast<std::int32_t>(v), be);
          }
        }
        qptest::write_text(dir / "n.ply", out);
        INFO(kind.type << " " << names << " " << format);
        const LoadResult r = load_mesh((dir / "n.ply").string());
        check_file_normals(r, expected, 1e-3);
      }
    }
  }
  // Only two of the three components: not normals.
  qptest::write_text(dir / "two.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                                      "property float nx\nproperty float ny\nelement face 1\nproperty list uchar int vertex_indices\n"
                                      "end_header\n0 0 0 0 0\n1 0 0 0 0\n0 1 0 0 0\n3 0 1 2\n");
  CHECK_FALSE(load_mesh((dir / "two.ply").string()).mesh.has_normals());
}

TEST_CASE("glTF / GLB: NORMAL under node transforms (inverse transpose), all primitives or none", "[mesh][load][normals]") {
  const fs::path dir = qptest::temp_dir("normals_gltf");
  const TriangleMesh sphere = qptest::make_icosphere(2);
  const std::size_t nv = sphere.n_vertices();
  // The unit sphere's own normals (radial): under a non-uniform scale the correct normals are those
  // of the ellipsoid, which the inverse transpose gives (the matrix itself would not).
  std::vector<float> radial;
  for (const Vec3& p : sphere.positions)
    for (int k = 0; k < 3; ++k) radial.push_back(static_cast<float>(p.normalized()[k]));
  qptest::GltfBuilder b;
  const int mesh = b.add_mesh(sphere);
  const int nview = b.add_view(radial.data(), radial.size() * 4);
  b.doc["meshes"][mesh]["primitives"][0]["attributes"]["NORMAL"] = b.add_accessor(nview, 5126, static_cast<long long>(nv), "VEC3");
  const Eigen::Quaterniond q = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()));
  const int n0 = b.add_node({{"mesh", mesh},
                             {"translation", {5.0, 0.0, 0.0}},
                             {"rotation", {q.x(), q.y(), q.z(), q.w()}},
                             {"scale", {2.0, 1.0, 0.5}}});
  // Mirrored and sheared instance (column-major matrix).
  const int n1 = b.add_node({{"mesh", mesh}, {"matrix", {-1.5, 0, 0, 0, 0.4, 1, 0, 0, 0, 0, 0.8, 0, -5, 0, 0, 1}}});
  b.set_scene({n0, n1});
  Eigen::Matrix3d m0 = q.toRotationMatrix() * Vec3(2.0, 1.0, 0.5).asDiagonal();
  Eigen::Matrix3d m1;
  m1 << -1.5, 0.4, 0, 0, 1, 0, 0, 0, 0.8;
  std::vector<Vec3> expected;
  for (const Eigen::Matrix3d& m : {m0, m1})
    for (const Vec3& p : sphere.positions) expected.push_back((m.inverse().transpose() * p.normalized()).normalized());

  auto check = [&](const LoadResult& r) {
    check_file_normals(r, expected, 1e-3);
    // They are the transformed ellipsoids' outward normals: close to the geometric ones.
    const std::vector<Vec3> geometric = vertex_normals(r.mesh);
    double worst = 0;
    for (std::size_t v = 0; v < r.mesh.n_vertices(); ++v) worst = std::max(worst, angle_deg(r.mesh.normals[v].cast<double>(), geometric[v]));
    INFO("worst angle to the geometric normals " << worst);
    CHECK(worst < 5);
    CHECK_FALSE(has_repair(r.report.repairs, "negated"));
  };
  b.write_glb(dir / "n.glb");
  check(load_mesh((dir / "n.glb").string()));
  b.write_gltf(dir / "n.gltf", "n.bin");
  check(load_mesh((dir / "n.gltf").string()));

  // KHR_mesh_quantization: normalized byte normals.
  {
    qptest::GltfBuilder qb = b;
    std::vector<std::int8_t> bytes; // 3 bytes + 1 padding byte per vertex (stride 4)
    std::vector<Vec3> quantized, qexpected;
    for (const Vec3& p : sphere.positions) {
      const Vec3 n127 = (p.normalized() * 127).array().round().matrix();
      bytes.insert(bytes.end(), {std::int8_t(n127.x()), std::int8_t(n127.y()), std::int8_t(n127.z()), 0});
      quantized.push_back(n127 / 127.0);
    }
    for (const Eigen::Matrix3d& m : {m0, m1})
      for (const Vec3& n : quantized) qexpected.push_back((m.inverse().transpose() * n).normalized());
    const int bv = qb.add_view(bytes.data(), bytes.size(), 4);
    qb.doc["meshes"][mesh]["primitives"][0]["attributes"]["NORMAL"] = qb.add_accessor(bv, 5120, static_cast<long long>(nv), "VEC3", 0, true);
    qb.doc["extensionsUsed"] = {"KHR_mesh_quantization"};
    qb.doc["extensionsRequired"] = {"KHR_mesh_quantization"};
    qb.write_glb(dir / "q.glb");
    check_file_normals(load_mesh((dir / "q.glb").string()), qexpected, 1e-3);
    // Without the extension, integer normals are not allowed.
    qb.doc.erase("extensionsUsed");
    qb.doc.erase("extensionsRequired");
    qb.write_glb(dir / "q_noext.glb");
    CHECK_THROWS_AS(load_mesh((dir / "q_noext.glb").string()), InputError);
  }

  // A NORMAL accessor whose count differs from POSITION is an error, as for the other attributes.
  {
    qptest::GltfBuilder bad = b;
    bad.doc["accessors"][bad.doc["meshes"][mesh]["primitives"][0]["attributes"]["NORMAL"].get<int>()]["count"] = nv - 1;
    bad.write_glb(dir / "count.glb");
    CHECK_THROWS_AS(load_mesh((dir / "count.glb").string()), InputError);
  }

  // A second mesh without NORMAL: the normals of the first are not kept either.
  {
    qptest::GltfBuilder two = b;
    const TriangleMesh cube = qptest::make_cube_triangles();
    const int plain = two.add_mesh(cube);
    two.set_scene({n0, n1, two.add_node({{"mesh", plain}, {"translation", {0.0, 9.0, 0.0}}})});
    two.write_glb(dir / "two.glb");
    const LoadResult r = load_mesh((dir / "two.glb").string());
    CHECK_FALSE(r.mesh.has_normals());
    CHECK(has_repair(r.report.repairs, "vertex normals on only " + std::to_string(2 * nv) + " of " + std::to_string(2 * nv + 8)));
  }
}

// ---- validation ------------------------------------------------------------------------------

TEST_CASE("validation: welded vertices take the angle-weighted mean of their normals", "[mesh][validate][normals]") {
  // Triangle soup of a cube (4 quads per side), every corner with its face's normal.
  const TriangleMesh cube = qptest::make_cube_grid(2);
  TriangleMesh soup;
  for (const auto& t : cube.triangles) {
    const Vec3 fn = (cube.positions[t[1]] - cube.positions[t[0]]).cross(cube.positions[t[2]] - cube.positions[t[0]]).normalized();
    std::array<int, 3> n;
    for (int k = 0; k < 3; ++k) {
      n[k] = static_cast<int>(soup.positions.size());
      soup.positions.push_back(cube.positions[t[k]]);
      soup.normals.push_back(fn.cast<float>() * (1.0f + k)); // not unit length
    }
    soup.triangles.push_back(n);
  }
  const ValidateResult r = validate_mesh(soup, "soup");
  REQUIRE(r.mesh.n_vertices() == cube.n_vertices());
  REQUIRE(r.mesh.normals.size() == r.mesh.n_vertices());
  for (std::size_t v = 0; v < r.mesh.n_vertices(); ++v) {
    // Expected: the sum of the unit normals of the cube faces the vertex lies on (corner: 3 faces,
    // edge: 2, face interior: 1), each face contributing the same total angle (90 or 180 degrees, or 360).
    const Vec3 p = r.mesh.positions[v];
    Vec3 e = Vec3::Zero();
    for (int k = 0; k < 3; ++k)
      if (std::abs(std::abs(p[k]) - 0.5) < 1e-9) e[k] = p[k] > 0 ? 1 : -1;
    INFO("vertex at " << p.transpose());
    CHECK(angle_deg(r.mesh.normals[v].cast<double>(), e) < 1e-3);
    CHECK(std::abs(r.mesh.normals[v].norm() - 1.0f) < 1e-6f);
  }
  // Soup vertices map to welded ones whose position they share.
  for (std::size_t i = 0; i < soup.n_vertices(); ++i)
    CHECK((r.mesh.positions[r.mesh.file_vertex_to_vertex[i]] - soup.positions[i]).norm() < 1e-12);
}

TEST_CASE("validation: normals follow dropped, split and reoriented vertices", "[mesh][validate][normals]") {
  SECTION("unreferenced vertices and degenerate triangles") {
    TriangleMesh m = qptest::make_icosphere(1);
    for (const Vec3& p : m.positions) m.normals.push_back(tilted(p).cast<float>());
    // an unreferenced vertex at the front shifts every index by one
    m.positions.insert(m.positions.begin(), Vec3(9, 9, 9));
    m.normals.insert(m.normals.begin(), Vec3f(0, 0, 1));
    for (auto& t : m.triangles)
      for (int& v : t) ++v;
    m.triangles.push_back({1, 1, 2}); // degenerate
    const ValidateResult r = validate_mesh(m, "m");
    REQUIRE(r.mesh.n_vertices() == m.n_vertices() - 1);
    REQUIRE(r.mesh.normals.size() == r.mesh.n_vertices());
    for (std::size_t v = 0; v < r.mesh.n_vertices(); ++v) CHECK(angle_deg(r.mesh.normals[v].cast<double>(), tilted(r.mesh.positions[v])) < 1e-4);
  }
  SECTION("a bowtie vertex is split: both copies keep its normal") {
    TriangleMesh m;
    m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(-1, 0, 0), Vec3(-1, -1, 0)};
    m.triangles = {{0, 1, 2}, {0, 3, 4}};
    m.normals = {Vec3f(0.1f, 0.2f, 1), Vec3f(0, 0, 1), Vec3f(0, 0, 1), Vec3f(0, 0, 1), Vec3f(0, 0, 1)};
    ValidateOptions o;
    o.tiny_component_fraction = 0;
    const ValidateResult r = validate_mesh(m, "bowtie", o);
    REQUIRE(r.mesh.n_vertices() == 6);
    REQUIRE(r.mesh.normals.size() == 6);
    int copies = 0;
    for (std::size_t v = 0; v < 6; ++v)
      if (r.mesh.positions[v].norm() == 0) {
        ++copies;
        CHECK(angle_deg(r.mesh.normals[v].cast<double>(), Vec3(0.1, 0.2, 1)) < 1e-4);
      }
    CHECK(copies == 2);
  }
  SECTION("inverted winding with outward normals: triangles are flipped, normals kept") {
    TriangleMesh m = qptest::make_icosphere(1);
    for (auto& t : m.triangles) std::swap(t[1], t[2]);
    for (const Vec3& p : m.positions) m.normals.push_back(tilted(p).cast<float>());
    const ValidateResult r = validate_mesh(m, "inverted");
    CHECK(has_repair(r.repairs, "reoriented"));
    CHECK_FALSE(has_repair(r.repairs, "negated"));
    for (std::size_t v = 0; v < r.mesh.n_vertices(); ++v) CHECK(angle_deg(r.mesh.normals[v].cast<double>(), tilted(r.mesh.positions[v])) < 1e-4);
  }
  SECTION("normals pointing against a component's faces are negated, per component") {
    TriangleMesh a = qptest::make_icosphere(1), b = qptest::make_icosphere(1);
    TriangleMesh m = a;
    for (const Vec3& p : a.positions) m.normals.push_back(-tilted(p).cast<float>()); // inward
    const int off = static_cast<int>(m.positions.size());
    for (const Vec3& p : b.positions) {
      m.positions.push_back(p + Vec3(5, 0, 0));
      m.normals.push_back(tilted(p).cast<float>()); // outward
    }
    for (auto t : b.triangles) m.triangles.push_back({t[0] + off, t[1] + off, t[2] + off});
    const ValidateResult r = validate_mesh(m, "two");
    CHECK(has_repair(r.repairs, "negated the vertex normals of 1 component"));
    for (std::size_t v = 0; v < r.mesh.n_vertices(); ++v) {
      const Vec3 centre = r.mesh.positions[v].x() > 2.5 ? Vec3(5, 0, 0) : Vec3::Zero();
      CHECK(angle_deg(r.mesh.normals[v].cast<double>(), tilted(r.mesh.positions[v] - centre)) < 1e-4);
    }
  }
  SECTION("zero and non-finite normals become geometric; wrong sizes are caller errors") {
    TriangleMesh m = qptest::make_icosphere(1);
    for (const Vec3& p : m.positions) m.normals.push_back(tilted(p).cast<float>());
    m.normals[3] = Vec3f::Zero();
    m.normals[4] = Vec3f(std::numeric_limits<float>::quiet_NaN(), 0, 0);
    m.normals[5] = Vec3f(std::numeric_limits<float>::infinity(), 0, 0);
    const ValidateResult r = validate_mesh(m, "m");
    CHECK(has_repair(r.repairs, "replaced 3 invalid vertex normals"));
    const std::vector<Vec3> geometric = vertex_normals(r.mesh);
    for (std::size_t v = 0; v < r.mesh.n_vertices(); ++v) {
      const Vec3 expect = v >= 3 && v <= 5 ? geometric[v] : tilted(r.mesh.positions[v]);
      CHECK(angle_deg(r.mesh.normals[v].cast<double>(), expect) < 1e-4);
    }
    m.normals.pop_back();
    CHECK_THROWS_AS(validate_mesh(m, "m"), std::invalid_argument);
  }
}
