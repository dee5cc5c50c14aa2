#pragma once
//! \file base_mesh.h
//! \brief The all-quad base domain M_H0 (§4.1): one Catmull-Clark step of the quadrangulated coarse
//! mesh, vertices placed on the input, constraint curves split along with the sharp edges (§5).

#include "quadparam/domain/coarse_mesh.h"
#include "quadparam/domain/domain.h"
#include "quadparam/domain/quadrangulation.h"
#include "quadparam/mesh/surface_query.h"

#include <vector>

namespace quadparam {

//! Options of build_base_mesh().
struct BaseMeshOptions {
  //! Project face points and diagonal edge points onto the input (SurfaceQuery::closest_point).
  //! Coarse corners stay on their input vertices; edge points of region borders are placed at the
  //! arc-length middle of the border curve (on the input, and on the curve for constraints).
  bool project = true;
};

//! Result of build_base_mesh().
struct BaseMesh {
  PolyMesh mesh;                         //!< M_H0, all quads, sharp tags from the constraints
  std::vector<int> face_coarse_face;     //!< face of M_H0 -> face of M_B (= region)
  std::vector<ConstraintCurve> curves;   //!< one per sharp edge of M_H0: the input curve it follows
  std::vector<int> triangle_base_face;   //!< input triangle -> face of M_H0 (nearest in its region)
};

//! One Catmull-Clark step (OpenSubdiv, through the private adapter) of the quadrangulation, then
//! vertex placement on the input.
//! \param triangle_region input triangle -> face of coarse.mesh
//! \throw ProcessingError if the subdivision rejects the topology
BaseMesh build_base_mesh(const TriangleMesh& mesh, const SurfaceQuery& surface, const CoarseMesh& coarse,
                         const Quadrangulation& quads, const std::vector<int>& triangle_region,
                         const BaseMeshOptions& options = {});

} // namespace quadparam
