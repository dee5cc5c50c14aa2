#pragma once
//! \file build_domain.h
//! \brief The quad parameterization domain, steps 1-5 of §2.2: normal clustering, shape test,
//! region sampling and spatial clustering, cleanup, constraints, coarse mesh M_B, quadrangulation
//! and the all-quad base domain M_H0.

#include "quadparam/domain/base_mesh.h"
#include "quadparam/domain/chord_subdivision.h"
#include "quadparam/domain/coarse_mesh.h"
#include "quadparam/domain/domain.h"
#include "quadparam/domain/quadrangulation.h"
#include "quadparam/domain/valence_two.h"
#include "quadparam/mesh/refine.h"
#include "quadparam/mesh/surface_query.h"
#include "quadparam/segment/cleanup.h"
#include "quadparam/segment/constraints.h"
#include "quadparam/segment/normal_clustering.h"
#include "quadparam/segment/region_sampling.h"
#include "quadparam/segment/shape_test.h"
#include "quadparam/segment/spatial_clustering.h"

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

namespace quadparam {

//! Options of build_domain(): one struct per stage plus the CLI-level choices (DESIGN.md).
struct DomainOptions {
  NormalClusteringOptions normal;   //!< §3.1 smoothing and Alg. 1 on normals
  ShapeTestOptions shape;           //!< R1-R3 (§6); also used by the cleanup
  RegionSamplingOptions sampling;   //!< Alg. 2 (§3.2); seed and target are set from below
  SpatialClusteringOptions spatial; //!< Alg. 1 on barycentres (§3.2); also used by the cleanup
  CleanupOptions cleanup;           //!< §3.3 (its shape/sampling/spatial members are replaced by the above)
  CoarseMeshOptions coarse;         //!< §3.4
  QuadrangulationOptions quadrangulation; //!< §4.1
  ChordSubdivisionOptions chords;   //!< elongated quads of the quadrangulation split along their chords
  BaseMeshOptions base;             //!< §4.1 subdivision step and placement
  ValenceTwoOptions valence_two;    //!< interior vertices of M_H0 in two quads only, removed
  //! --target-patches: aim for about this many coarse faces; 0 = automatic (Alg. 2's N0, §3.2).
  int target_patches = 0;
  //! Without target_patches: where the cleanup's splits leave more regions than this, neighbours
  //! whose union passes R1-R3 are merged back down to it (CleanupOptions::merge_passing); merging
  //! every such pair would leave large many-sided polygons with poor quads. 0 = no merging.
  int max_auto_patches = 300;
  //! --feature-angle: interior edges sharper than this (degrees) are constraints; 0 = off.
  double feature_angle_deg = 0;
  //! --features: constraint edges as pairs of vertex indices of the mesh passed in.
  std::vector<std::array<int, 2>> feature_edges;
  //! --extract-faces: run stages 1-6 on a copy decimated (quadric error, decimation.h) to about this
  //! many faces and map the result onto the full input (§6); the base mesh M_H0 is placed on, the
  //! hierarchy fitted to, the full input. 0 = automatic: only above auto_extract_above.
  long long extract_faces = 0;
  //! Automatic extraction threshold (input triangles): every input above it is extracted on a copy
  //! of auto_extract_faces, so that the regions, the coarse mesh and their cost depend on the
  //! surface, not on how finely it is triangulated (the segmentation's sample counts, smoothing
  //! passes and boundary tolerances count faces and edge lengths). Measured (domain only, 2 loaded
  //! cores): armadillo split twice (1.38M) on itself 547 coarse faces, max shape number 30.5, the
  //! domain 59-139 s; on a copy of 100,000: 300 faces, 4.59 (the scan itself: 300, 4.91), 12.6 s.
  //! igea_large split once (1.07M) stays on itself: on a copy of 150,000 a region of the copy got no
  //! input triangle (the map of regions onto the input, by nearest triangle, is not yet bounded by
  //! the mapped borders). The scans and the corpus (at most 268,686 faces) are on themselves.
  long long auto_extract_above = 1200000;
  long long auto_extract_faces = 100000;  //!< automatic extraction size
  std::uint64_t seed = 0;           //!< random stream of Alg. 2's uniform samples
  //! Refuse (ProcessingError) an input on which a closest-point query visits more than this many
  //! triangles on average (SurfaceQuery::mean_closest_point_visits over 512 triangle centres): the
  //! test scans give 4-12; triangles that overlap like a polygon soup (noise of several edge
  //! lengths: 620 on a 22,000-face head) make every query of the domain, hierarchy and bake cost
  //! time linear in the mesh, minutes for that head, hours for a million faces. 0 = no check.
  double max_query_visits = 256;
  //! Refuse (ProcessingError) a triangle soup: an input of which more than this share of the
  //! triangles lie in parts of one or two triangles (triangles that share no edge with a third),
  //! eight such parts at least (a lone triangle or quad is a disk, and gets a domain).
  //! Such a part is no surface of its own, and triangles that cross each other (a soup's usually
  //! do) make the finest level cut itself wherever they do (soup_triangles.stl of the corpus: 100
  //! lone triangles, 31,704 self-intersecting faces). 0 = no check.
  double max_lone_triangle_share = 0.5;
  LogCallback log;                  //!< progress and warnings
};

//! Builds the domain of a validated mesh (manifold, consistently oriented; components, boundaries
//! and any genus allowed). Deterministic for a given seed at any thread count.
//! \throw ProcessingError if no valid domain can be built (e.g. the mesh has no triangles), the
//! triangles overlap beyond DomainOptions::max_query_visits or are a soup of lone triangles
//! (DomainOptions::max_lone_triangle_share)
//! \throw InputError if a feature edge is not an edge of the mesh
Domain build_domain(const TriangleMesh& mesh, const DomainOptions& options = {});

//! The same with the caller's ray and closest-point queries over mesh (one Embree scene per input,
//! shared with the hierarchy, the metrics and the bake).
//! \pre surface was built over mesh.
Domain build_domain(const TriangleMesh& mesh, const SurfaceQuery& surface, const DomainOptions& options = {});

//! Shape number (DESIGN.md) above which a quad of M_H0 counts as degenerate for
//! prefer_refined_domain().
inline constexpr double kDegenerateShapeNumber = 8;

//! For a low-polygon input that refine_mesh() (mesh/refine.h) split into a copy: whether to keep the
//! domain built on the copy (refined) rather than the one built on the input (own). The copy is kept
//! unless its M_H0 has a quad of shape number above both kDegenerateShapeNumber and own's worst.
//! Measured on low-polygon models (a 192-triangle torus, box unions, prisms, eight.obj) the copy
//! fits far better (Hausdorff distance 9 % -> 0.13 %, 0.75 % -> 0 with no flipped faces), also
//! where its worst quad is somewhat worse; pipe.obj's needle triangles (1 x 0.027) give the copy
//! slivers, a quad of shape number 34 (its own worst: 4.5).
bool prefer_refined_domain(const Domain& own, const Domain& refined);

//! The domain of a low-polygon input and of its split copy, the one prefer_refined_domain() keeps.
struct ChosenDomain {
  Domain domain;        //!< the kept domain
  bool refined_used = false; //!< domain was built on the split copy (the mesh every later stage uses)
  //! the split copy (steps 0: none was made); its mesh and edges are the kept mesh's when refined_used
  RefinedMesh refined;
  std::optional<SurfaceQuery> refined_surface; //!< the copy's queries, when refined_used
  //! the domain of the other mesh (the input's own when refined_used), where it was built
  std::optional<Domain> rejected;
};

//! Builds the domain of mesh and, where refined.steps > 0, of its split copy refined (made by
//! refine_mesh() from mesh and options.feature_edges, whose split edges are the copy's
//! constraints), and keeps the copy's unless prefer_refined_domain() says otherwise. Where one of
//! the two cannot be built (ProcessingError), the other is kept.
//! \pre surface was built over mesh
//! 	hrow ProcessingError if neither can be built (the error of mesh's own)
ChosenDomain build_domain_or_refined(const TriangleMesh& mesh, const SurfaceQuery& surface, RefinedMesh refined,
                                     const DomainOptions& options = {});

} // namespace quadparam
