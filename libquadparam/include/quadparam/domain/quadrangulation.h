#pragma once
//! \file quadrangulation.h
//! \brief Quadrangulation of the coarse mesh along face diagonals (§4.1): each 2k-gon becomes k-1
//! quads, each (2k+1)-gon k-1 quads and one triangle, no Steiner points.

#include "quadparam/mesh/poly_mesh.h"

#include <vector>

namespace quadparam {

//! Options of quadrangulate().
struct QuadrangulationOptions {
  //! Weight of the valence term against the shape number when choosing the next quad: a diagonal
  //! endpoint whose valence moves towards regular (4 inside, 2 on a boundary) lowers the cost by
  //! this much per step, one moving away raises it. 0 = shape number only (the paper's rule).
  double valence_weight = 0.5;
  //! Admissible pieces: every corner's interior angle (orientation from the polygon's normal, so
  //! reflex corners count as > 180 degrees) lies in [min, 180 - min] degrees, and the diagonal runs
  //! inside the polygon. A nearly flat or reflex corner of a piece gives quads of almost zero area
  //! in M_H0 (its Catmull-Clark face point lies on or beyond the piece's border). 0 = off (the
  //! plain rule, as the paper). At the polygon's sharp vertices (bends of feature curves) the
  //! angle is measured in the polygon's plane: a rim that bends round a rounded edge turns in 3D
  //! where the face itself runs straight on.
  double min_corner_angle_deg = 12;
  //! Admissible pieces also lie within this angle of their polygon (Newell normals): a piece
  //! standing across its polygon (four corners along one bent side of a region that wraps round
  //! a rounded edge) has its M_H0 points projected onto the wrong side and folds. 0 = no test.
  double max_piece_tilt_deg = 80;
};

//! Result of quadrangulate().
struct Quadrangulation {
  PolyMesh mesh;                //!< same vertices and tags as the input, faces split by diagonals
  std::vector<int> face_parent; //!< face of mesh -> face of the coarse mesh it splits
  int quads = 0;                //!< quads produced
  int triangles = 0;            //!< triangles: one per odd face, more where flat or reflex corners need them
  int other = 0;                //!< faces left unsplit (every diagonal already an edge; rare)
  int diagonals = 0;            //!< diagonals inserted
  int irregular_vertices = 0;   //!< vertices of the result with irregular valence
  //! Empty, or (after subdivide_chords(), domain/chord_subdivision.h) one entry per vertex of mesh:
  //! the edge of the coarse mesh (CoarseMesh::edges) the vertex lies on inside, -1 for the coarse
  //! mesh's own vertices and for vertices inside its faces
  std::vector<int> vertex_coarse_edge;
  //! with vertex_coarse_edge: the vertex's arc-length fraction along that edge's input path
  std::vector<double> vertex_edge_t;
  int subdivided_chords = 0;    //!< chords split by subdivide_chords()
};

//! Splits every face greedily: repeatedly cut off the admissible quad (4 consecutive corners) of
//! lowest shape number (DESIGN.md) plus the valence term, until a quad or triangle remains (§4.1).
//! When the rule gets stuck (no admissible cut, or an inadmissible last piece), the whole face is
//! split at once into quads and triangles along inside diagonals, fewest inadmissible corners
//! first, then fewest triangles, then lowest summed shape number; so a face may give more than one
//! triangle (a quad with a flat corner gives two). Faces are processed in index order, valences
//! updated as diagonals are added. A diagonal that already is an edge of the mesh is never used
//! (it would make the mesh non-manifold).
Quadrangulation quadrangulate(const PolyMesh& coarse, const QuadrangulationOptions& options = {});

//! Shape number of a quad (p0, p1, p2, p3): the mean over its corners of (|a|^2 + |b|^2) / (2 |a x b|)
//! with a, b the edges leaving the corner; 1 for a square. Degenerate corners count as 1e6.
double quad_shape_number(const Vec3& p0, const Vec3& p1, const Vec3& p2, const Vec3& p3);

} // namespace quadparam
