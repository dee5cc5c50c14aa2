#pragma once
//! \file surface_query.h
//! \brief Ray casts and closest-point queries against a triangle mesh (the input scan). Built once
//! per input and shared by projection (§4.2), the metrics (§6) and baking. Thread-safe for queries.
//! Precision: the scene is single precision (Embree), so a mesh far from (0, 0, 0) relative to its
//! size (a georeferenced scan at 4e6 has steps of 0.25 units) should be translated near the origin
//! first; `quadparam` does so for inputs whose centre lies more than 4 diagonals away (README).

#include "quadparam/mesh/triangle_mesh.h"

#include <cstddef>
#include <functional>
#include <limits>
#include <memory>
#include <span>

namespace quadparam {

//! Result of a ray cast. u, v are the barycentric weights of the triangle's second and third vertex.
struct RayHit {
  int triangle = -1;   //!< -1: no hit
  double t = 0;        //!< distance along the (unit) direction
  double u = 0, v = 0; //!< barycentrics of vertices 1 and 2
  bool hit() const { return triangle >= 0; }
};

//! A ray for batched casts. dir need not be unit; t is measured in units of |dir|.
struct Ray {
  Vec3 origin = Vec3::Zero();
  Vec3 dir = Vec3::UnitZ();
  double tnear = 0;
  double tfar = std::numeric_limits<double>::infinity();
};

//! Result of a closest-point query.
struct ClosestPoint {
  int triangle = -1;    //!< -1: nothing within the radius
  Vec3 point = Vec3::Zero();
  double u = 0, v = 0;  //!< barycentrics of vertices 1 and 2 of triangle
  double distance = std::numeric_limits<double>::infinity();
  bool found() const { return triangle >= 0; }
};

//! Acceleration structure over a triangle mesh. The mesh is copied (single precision inside; query
//! results are refined in double precision against the stored triangles).
class SurfaceQuery {
public:
  //! How much effort goes into the acceleration structure: `high` for the input, queried millions
  //! of times; `fast` (a quicker build, slower queries) for short-lived scenes over a level;
  //! `refittable` like fast, and its vertices can later move (update_positions()).
  enum class Build { high, fast, refittable };
  explicit SurfaceQuery(const TriangleMesh& mesh, Build build = Build::high);
  ~SurfaceQuery();
  SurfaceQuery(SurfaceQuery&&) noexcept;
  SurfaceQuery& operator=(SurfaceQuery&&) noexcept;
  SurfaceQuery(const SurfaceQuery&) = delete;
  SurfaceQuery& operator=(const SurfaceQuery&) = delete;

  //! Moves the vertices (same count, same triangles) and refits the structure to them: queries
  //! then answer for the moved mesh exactly as a new SurfaceQuery would (ties aside).
  //! \pre built with Build::refittable, positions.size() equal to the mesh's vertex count
  //! \throw std::invalid_argument otherwise
  void update_positions(std::span<const Vec3> positions);
  //! Nearest hit of the ray origin + t dir, t in [tnear, tfar]. Every ray query misses for an origin
  //! or direction with a coordinate that is not finite or beyond 1e18 (from the mesh's centre), and
  //! closest_point() finds nothing for such a point: the scene is single precision.
  RayHit intersect(const Vec3& origin, const Vec3& dir, double tnear = 0,
                   double tfar = std::numeric_limits<double>::infinity()) const;
  //! Casts many rays (in parallel when the batch is large). hits.size() must equal rays.size().
  void intersect(std::span<const Ray> rays, std::span<RayHit> hits) const;
  //! Every triangle each ray crosses with t in [tnear, tfar], in no particular order (a triangle
  //! may be reported more than once): on_hit(ray index, triangle). Runs in parallel: on_hit must
  //! be safe to call from several threads at once.
  void intersect_all(std::span<const Ray> rays, const std::function<void(std::size_t, int)>& on_hit) const;
  //! Closest point on the surface within max_distance of p.
  ClosestPoint closest_point(const Vec3& p,
                             double max_distance = std::numeric_limits<double>::infinity()) const;
  //! The same point as closest_point(p), found faster for points near the surface: the query is
  //! first bounded by 0.02 %, then 0.2 % and 2 % of the mesh's bounding-box diagonal (a bounded
  //! query visits far fewer BVH nodes, and a point it finds is the global closest one, ties broken
  //! the same way), then unbounded. searched: a distance within which the caller already found
  //! nothing (a bounded closest_point() that missed); bounds not above it are skipped.
  ClosestPoint closest_point_near(const Vec3& p, double searched = 0) const;
  //! Mean number of triangles an unbounded closest_point() query visits, over the given points: a
  //! few dozen on a surface, a large share of all triangles where they overlap like a polygon soup
  //! (triangles far larger than their spacing), where every query costs time linear in the mesh.
  double mean_closest_point_visits(std::span<const Vec3> points) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

} // namespace quadparam
