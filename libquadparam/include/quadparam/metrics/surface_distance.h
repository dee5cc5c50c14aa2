#pragma once
//! \file surface_distance.h
//! \brief Distances between a control mesh and the input, as Metro measures them (§6, Cignoni et al.
//! [11]): Hausdorff, mean and RMS distance both ways; volume ratio; flipped faces.
//! \cite boier-martin-2004
//!
//! Sampling: each surface gets `samples` area-weighted random points (seeded std::mt19937_64, one
//! triangle by area, uniform barycentrics by the square-root rule) plus all its vertices used by a
//! face; every point's unsigned distance to the other surface is its closest-point distance
//! (Embree). Polygons are triangulated as fans (0, i, i+1). Distances are fractions of the input's
//! bounding-box diagonal. Deterministic at any thread count (per-point writes, sums in index order).

#include "quadparam/mesh/poly_mesh.h"
#include "quadparam/mesh/surface_query.h"
#include "quadparam/mesh/triangle_mesh.h"

#include <cstdint>
#include <limits>

namespace quadparam {

//! Options of measure_surface_distance().
struct SurfaceDistanceOptions {
  int samples = 200000;      //!< area-weighted samples per surface (vertices come on top), >= 0
  std::uint64_t seed = 0;    //!< sampling seed
  bool count_flips = true;   //!< compute SurfaceDistance::flipped_faces
  LogCallback log;           //!< may be empty
};

//! One direction of the distance (points of one surface to the other surface).
struct DirectedDistance {
  double max = 0;      //!< largest distance (fraction of the diagonal)
  double mean = 0;     //!< mean distance
  double rms = 0;      //!< root mean square distance
  long long points = 0; //!< samples + vertices measured
};

//! Distances between a mesh and the input.
struct SurfaceDistance {
  double bbox_diagonal = 0;        //!< the input's bounding-box diagonal (model units)
  DirectedDistance input_to_mesh;  //!< input points to the mesh
  DirectedDistance mesh_to_input;  //!< mesh points to the input
  double hausdorff = 0;            //!< max of both directions' max
  double mean = 0;                 //!< the larger of both directions' means
  double rms = 0;                  //!< the larger of both directions' RMS
  //! Volume of the mesh over the input's (signed volumes, divergence theorem); NaN unless both are
  //! closed (no boundary edges) and the input's volume is non-zero.
  double volume_ratio = std::numeric_limits<double>::quiet_NaN();
  //! Faces whose vector-area normal points against the input's normal at the closest input point
  //! to the face centroid: against both the interpolated vertex normal and the triangle's normal
  //! there (dot products < 0; both, so that sharp creases do not count); -1 when not counted.
  int flipped_faces = -1;
};

//! Measures mesh against input. \param input_query a SurfaceQuery built on input
//! \pre mesh indices in range; options.samples >= 0
//! \throw std::invalid_argument if input or mesh has no faces or samples < 0
SurfaceDistance measure_surface_distance(const TriangleMesh& input, const SurfaceQuery& input_query,
                                         const PolyMesh& mesh, const SurfaceDistanceOptions& options = {});

//! Signed volume enclosed by a triangle mesh (divergence theorem; meaningful when closed).
double signed_volume(const TriangleMesh& mesh);

//! Fan triangulation (0, i, i+1) of a polygon mesh, positions shared.
TriangleMesh triangulate(const PolyMesh& mesh);

} // namespace quadparam
