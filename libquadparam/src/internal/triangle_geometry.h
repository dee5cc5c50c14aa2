#pragma once
// Point-triangle and polygon geometry shared by the library's stages (not installed).
#include "quadparam/mesh/types.h"

#include <cmath>
#include <span>
#include <vector>

namespace quadparam::internal {

// Newell's normal of the closed polygon pos[poly[0]], pos[poly[1]], ...: twice its vector area,
// not normalized (zero for a polygon without area).
inline Vec3 newell_normal(const std::vector<Vec3>& pos, std::span<const int> poly) {
  Vec3 n = Vec3::Zero();
  for (std::size_t i = 0; i < poly.size(); ++i) n += pos[poly[i]].cross(pos[poly[(i + 1) % poly.size()]]);
  return n;
}

// Whether the segment a-b crosses triangle (q0, q1, q2), in double precision: its ends lie strictly
// on opposite sides of the triangle's plane (beyond 1e-9 of the segment's length) and the crossing
// point lies inside the triangle or on its border. A segment grazing a (nearly) coplanar triangle
// does not cross it; a degenerate triangle is never crossed.
inline bool segment_crosses_triangle(const Vec3& a, const Vec3& b, const Vec3& q0, const Vec3& q1, const Vec3& q2) {
  const Vec3 n = (q1 - q0).cross(q2 - q0);
  const double nn = n.norm();
  if (!(nn > 0)) return false;
  const double da = n.dot(a - q0) / nn, db = n.dot(b - q0) / nn;
  const double tol = 1e-9 * (b - a).norm();
  if (!((da > tol && db < -tol) || (da < -tol && db > tol))) return false;
  const Vec3 x = a + (da / (da - db)) * (b - a);
  const double w0 = n.dot((q1 - x).cross(q2 - x)), w1 = n.dot((q2 - x).cross(q0 - x)), w2 = n.dot((q0 - x).cross(q1 - x));
  return w0 >= 0 && w1 >= 0 && w2 >= 0;
}

// Closest point on triangle (a, b, c) to p (Ericson, Real-Time Collision Detection 5.1.5); returns
// the point and the barycentrics of b and c.
inline Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c, double& u, double& v) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) { u = 0; v = 0; return a; }
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) { u = 1; v = 0; return b; }
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) {
    const double w = d1 / (d1 - d3);
    u = w; v = 0; return a + w * ab;
  }
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) { u = 0; v = 1; return c; }
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) {
    const double w = d2 / (d2 - d6);
    u = 0; v = w; return a + w * ac;
  }
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
    const double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
    u = 1 - w; v = w; return b + w * (c - b);
  }
  const double denom = 1.0 / (va + vb + vc);
  u = vb * denom;
  v = vc * denom;
  return a + ab * u + ac * v;
}

//! Closest point on triangle (a, b, c) to p.
inline Vec3 closest_on_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  double u, v;
  return closest_on_triangle(p, a, b, c, u, v);
}

//! Squared distance from p to triangle (a, b, c).
inline double point_triangle_d2(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return (p - closest_on_triangle(p, a, b, c)).squaredNorm();
}

// Orthonormal t1, t2 with (t1, t2, n) right-handed, for a unit n: t1 is the coordinate axis least
// aligned with n (x, then y, then z) made orthogonal to it.
inline void tangent_frame(const Vec3& n, Vec3& t1, Vec3& t2) {
  const Vec3 axis = std::abs(n.x()) < 0.6 ? Vec3::UnitX() : (std::abs(n.y()) < 0.6 ? Vec3::UnitY() : Vec3::UnitZ());
  t1 = (axis - n * n.dot(axis)).normalized();
  t2 = n.cross(t1);
}

} // namespace quadparam::internal
