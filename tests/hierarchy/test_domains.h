#pragma once
// Test domains for the hierarchy stage, built here until (and besides) the domain stage:
// analytic ones (a quad cube on a sphere, a quad cylinder with boundary curves) and a stand-in for
// real scans (decimate the input, one Catmull-Clark step, boundary edges as constraint curves).
#include "quadparam/domain/domain.h"
#include "quadparam/mesh/triangle_mesh.h"

namespace qptest {

//! The quad cube with its vertices pushed onto the sphere of the given radius (6 quads, closed).
quadparam::Domain sphere_cube_domain(double radius = 1.0);

//! A quad cylinder, nq quads around and one along, over make_open_cylinder(nu, nv, r, h); the
//! boundary edges are constraint edges with their input polylines (nu must be a multiple of nq).
quadparam::Domain cylinder_domain(int nq, int nu, double r = 0.5, double h = 1.0);

//! Stand-in domain for a scan: the input decimated (OpenMesh, quadrics) to about target_vertices,
//! one Catmull-Clark step (all quads), boundary edges as constraint edges with curves that follow
//! the input boundary. Vertices of the decimated mesh are input vertices.
quadparam::Domain decimated_domain(const quadparam::TriangleMesh& input, int target_vertices);

} // namespace qptest
