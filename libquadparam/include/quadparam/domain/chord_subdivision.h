#pragma once
//! \file chord_subdivision.h
//! \brief Elongated quads of the quadrangulated coarse mesh (§4.1) split along their chords: a
//! chord is a loop or strip of quads joined at opposite edges; subdividing all its edges into n
//! pieces splits every quad on it into n, with no T-junction. An extension of the paper: regions
//! that pass R1-R3 may be long strips (the wall of a cylinder or a pipe), whose quads keep the
//! strip's aspect in M_H0.

#include "quadparam/domain/coarse_mesh.h"
#include "quadparam/domain/quadrangulation.h"

namespace quadparam {

//! Options of subdivide_chords().
struct ChordSubdivisionOptions {
  //! A chord is subdivided where one of its quads is at least this many times as long along the
  //! chord's edges as across them (mean lengths of the two opposite pairs), into the number of
  //! pieces n that brings its quads closest to square (least sum over them of |log(aspect / n)|).
  //! 0 = off.
  double min_ratio = 1.75;
  int max_pieces = 16; //!< most pieces a chord's edges are split into
};

//! Subdivides the chords of quads.mesh (vertices: those of coarse.mesh, then the new ones) whose
//! quads are elongated. A chord that reaches a face other than a quad is left whole. New vertices
//! on an edge of M_B lie on its input path at fractions i/n of its arc length (recorded in
//! Quadrangulation::vertex_coarse_edge / vertex_edge_t); those on diagonals and inside quads are
//! interpolated (the base mesh projects them onto the input). Deterministic.
//! \param mesh the input the coarse mesh's edge paths index
Quadrangulation subdivide_chords(const TriangleMesh& mesh, const CoarseMesh& coarse, const Quadrangulation& quads,
                                 const ChordSubdivisionOptions& options = {});

} // namespace quadparam
