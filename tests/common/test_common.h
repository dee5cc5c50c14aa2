#pragma once
// Shared helpers for the Catch2 tests: data paths, procedural meshes, approximate compares.
#include "quadparam/mesh/poly_mesh.h"
#include "quadparam/mesh/triangle_mesh.h"

#include <filesystem>
#include <string>

namespace qptest {

//! ../shared/data beside the repository (set at configure time), or empty when it is absent.
std::filesystem::path shared_data_dir();
//! shared_data_dir() / name.
std::filesystem::path shared_data(const std::string& name);
//! The repository's samples/ folder.
std::filesystem::path samples_dir();
//! A fresh empty temporary folder for one test (removed at exit of the test process).
std::filesystem::path temp_dir(const std::string& tag);
//! Path of the built quadparam executable.
std::filesystem::path quadparam_exe();

// Procedural meshes (unit scale, counter-clockwise outward faces).
quadparam::TriangleMesh make_cube_triangles(double size = 1.0);   //!< 8 vertices, 12 triangles
quadparam::TriangleMesh make_cube_grid(int n, double size = 1.0); //!< n x n quads per side, triangulated, welded
quadparam::TriangleMesh make_tetrahedron();
quadparam::TriangleMesh make_icosphere(int subdivisions, double radius = 1.0);
quadparam::TriangleMesh make_torus(int nu, int nv, double R = 1.0, double r = 0.35);
//! Open cylinder (two boundary loops) of radius r and height h, nu around, nv along.
quadparam::TriangleMesh make_open_cylinder(int nu, int nv, double r = 0.5, double h = 1.0);
//! Flat grid in the xy plane, nx x ny quads triangulated, with per-vertex colours.
quadparam::TriangleMesh make_grid(int nx, int ny, double size = 1.0);
quadparam::PolyMesh make_quad_cube(double size = 1.0); //!< 6 quads
//! A polygon soup: make_icosphere(4) (5120 triangles, edges about 0.06) with every vertex moved by
//! Gaussian noise of sigma 0.4 (about six edge lengths), from a fixed seed.
quadparam::TriangleMesh make_noisy_sphere();
//! Closed cylinder (radius 0.5, height 1, axis z) whose caps are fans: n wall quads as two
//! triangles each, every cap triangle joins the cap's centre to one rim edge.
quadparam::TriangleMesh make_fan_cylinder(int n);
//! Closed cone: base circle of radius 1 at y = 0 as a fan round its centre, apex at (0, 2, 0),
//! n sides (each one triangle to the apex).
quadparam::TriangleMesh make_cone(int n);

//! Writes an OBJ (v, optional vertex colour, f) for CLI tests.
void write_obj(const std::filesystem::path& path, const quadparam::TriangleMesh& mesh);

//! Runs a shell command, returns its exit status (-signal if killed by a signal); output captured.
struct RunResult {
  int exit_code = 0;
  bool signaled = false;
  std::string out;  //!< stdout
  std::string err;  //!< stderr
};
RunResult run_command(const std::string& command, int timeout_seconds = 120);

} // namespace qptest
