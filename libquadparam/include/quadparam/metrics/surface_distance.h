#pragma once
//! \file surface_distance.h
//! \brief Distances between a control mesh and the input, as Metro measures them (§6, Cignoni et al.
//! [11]): Hausdorff, mean and RMS distance both ways; volume ratio; flipped faces.
//! \cite boier-martin-2004
//!
//! Sampling: each surface gets `samples` area-weighted random points (one triangle by area, uniform
//! barycentrics by the square-root rule) plus all its vertices used by a triangle, in index order;
//! every point's unsigned distance to the other surface is its closest-point distance (Embree).
//! Polygons are triangulated as fans (0, i, i+1). Distances are fractions of the input's
//! bounding-box diagonal. Deterministic at any thread count (sampling is sequential; per-point
//! writes, sums in index order).
//!
//! The random points are numpy's, bit for bit: those that ../shared/eval/meshdist.py draws with
//! numpy.random.default_rng(seed + 1) (PCG64 seeded through SeedSequence), the input first, then
//! the mesh, each with choice(len(T), n, p=area/area.sum()), n values r1, n values r2 and the point
//! V0 (1 - sqrt r1) + V1 sqrt r1 (1 - r2) + V2 sqrt r1 r2. So this measure and an independent
//! one that reads the same triangles (the input file; the mesh as written to OBJ) can be compared
//! sample for sample: they differ by their closest-point arithmetic only (and by the vertex points
//! where a reader duplicates vertices, e.g. per (v, vt) pair, which repeats positions).
//! The triangles sampled are input.triangles as given (for a file read by load_mesh: the file's
//! faces fanned (0, i, i+1) in file order, unless validation repaired them) and the mesh's faces
//! fanned in face order.

#include "quadparam/mesh/poly_mesh.h"
#include "quadparam/mesh/surface_query.h"
#include "quadparam/mesh/triangle_mesh.h"

#include <cstdint>
#include <limits>
#include <vector>

namespace quadparam {

//! Options of measure_surface_distance().
struct SurfaceDistanceOptions {
  int samples = 200000;      //!< area-weighted samples per surface (vertices come on top), >= 0
  //! Sampling seed: the points are those of numpy.random.default_rng(seed + 1), so the default 0
  //! draws what meshdist.py (default_rng(1)) draws. quadparam convert passes its --seed here.
  std::uint64_t seed = 0;
  //! When > 0, the mesh's positions are measured as read back from this many significant digits
  //! (std::to_chars general format, the bytes of printf's %.<digits>g): 9 is how write_obj stores
  //! them, so that the distances and the flipped faces are those of the mesh written to OBJ (the
  //! volume ratio uses the mesh as given). 0: as given. At most 17.
  int mesh_digits = 9;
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
  //! Faces of which a fan triangle (v0, vi, vi+1) points against the input: its normal against the
  //! normal of the input triangle closest to its centroid, or of one tied with it where the closest
  //! point lies on an input edge or vertex (dot product < 0; triangles of zero area not judged), the
  //! way a polygon mesh as written is split by its readers; -1 when not counted.
  int flipped_faces = -1;
  //! per face of the mesh: 1 where it is one of flipped_faces (empty when not counted)
  std::vector<std::uint8_t> flipped;
};

//! Measures mesh against input. \param input_query a SurfaceQuery built on input
//! \pre mesh indices in range; options.samples >= 0
//! \throw std::invalid_argument if input or mesh has no faces, samples < 0 or mesh_digits outside [0, 17]
SurfaceDistance measure_surface_distance(const TriangleMesh& input, const SurfaceQuery& input_query,
                                         const PolyMesh& mesh, const SurfaceDistanceOptions& options = {});

//! The points measure_surface_distance() measures, in its order (input points, then mesh points).
struct SurfaceSamples {
  std::vector<Vec3> input; //!< options.samples area-weighted points of the input, then its vertices
  std::vector<Vec3> mesh;  //!< the same for the mesh (fan-triangulated, rounded per mesh_digits)
};

//! The random points (and vertices) measure_surface_distance() would measure, same seed semantics.
//! A surface of zero total area gets no random points (and draws no random numbers).
//! \throw std::invalid_argument if samples < 0, mesh_digits outside [0, 17] or a face index is out of range
SurfaceSamples surface_distance_samples(const TriangleMesh& input, const PolyMesh& mesh,
                                        const SurfaceDistanceOptions& options = {});

//! Signed volume enclosed by a triangle mesh (divergence theorem; meaningful when closed).
double signed_volume(const TriangleMesh& mesh);

//! Fan triangulation (0, i, i+1) of a polygon mesh, positions shared.
TriangleMesh triangulate(const PolyMesh& mesh);

} // namespace quadparam
