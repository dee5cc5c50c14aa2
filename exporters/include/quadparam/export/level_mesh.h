#pragma once
//! \file level_mesh.h
//! \brief One hierarchy level as a renderable triangle mesh: the shared contract between the atlas
//! (which assigns UVs), the baker (which bakes tangent-space normals against exactly this geometry and
//! these tangents) and the glTF / USD writers (which ship it).
//!
//! Geometry: the level's mesh as given to build_atlas() (the control mesh, or its surface points:
//! lod_chain.h says which, LevelMesh::geometry), each quad split into two triangles along its shorter
//! diagonal. Vertices are split where a control
//! vertex touches more than one chart, so every vertex has one UV.

#include "quadparam/mesh/types.h"

#include <cstdint>
#include <string>
#include <vector>

namespace quadparam {

//! A triangulated level with per-vertex attributes (glTF conventions: counter-clockwise triangles,
//! UV (0,0) at the top-left of the atlas, tangent.w = handedness so bitangent = cross(N, T) * w).
struct LevelMesh {
  int level = 0;                      //!< hierarchy level k (0 = coarsest) it was made from
  //! which points the vertices are: "control" (control points), "limit" (limit positions) or
  //! "fitted" (limit positions moved onto the input, offset against the chords' shrinkage); see
  //! lod_chain.h
  std::string geometry = "control";
  bool simplified = false;            //!< simplified from level `level` along its chart seams (lod_chain.h)
  std::vector<Vec3f> positions;       //!< model units, input frame
  std::vector<Vec3f> normals;         //!< unit, smooth across chart seams
  std::vector<Vec4f> tangents;        //!< unit xyz along +u, w = +-1
  std::vector<Vec2f> uvs;             //!< atlas coordinates in [0,1]
  std::vector<std::uint32_t> indices; //!< 3 per triangle
  std::vector<int> vertex_source;     //!< output vertex -> control vertex of the level
  std::vector<int> triangle_face;     //!< output triangle -> face of the level's control mesh
  std::vector<int> triangle_chart;    //!< output triangle -> chart of the atlas

  std::size_t n_vertices() const { return positions.size(); }
  std::size_t n_triangles() const { return indices.size() / 3; }
};

} // namespace quadparam
