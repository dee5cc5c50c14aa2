#pragma once
// `convert --previews`: PNG previews ray-traced on the CPU (the library's SurfaceQuery, Embree), all
// from one camera: the input, the coarsest LOD with and without its normal map, the finest LOD with
// its normal map, the domain's patches (regions of M_B in colours, region borders dark, M_H0's quad
// borders light: seed Fig. 1e-f), the shape-number map (each M_H0 quad's shape number on the input:
// seed Fig. 4) and a contact sheet of all six. Deterministic: one primary ray per pixel, no
// sampling, the same bytes at any thread count.
#include "quadparam/domain/domain.h"
#include "quadparam/export/level_mesh.h"
#include "quadparam/mesh/surface_query.h"
#include "quadparam/mesh/triangle_mesh.h"

#include <string>
#include <vector>

namespace qp_tool {

//! What the previews show (every pointer set; the meshes in the input frame).
struct PreviewScene {
  const quadparam::TriangleMesh* input = nullptr;       //!< the mesh the domain was built on
  const quadparam::SurfaceQuery* input_query = nullptr; //!< its ray-cast scene
  const quadparam::Domain* domain = nullptr;            //!< triangle_region / triangle_base_face of input
  const quadparam::LevelMesh* coarsest = nullptr;       //!< the LOD chain's coarsest LOD
  const quadparam::Image* coarsest_normal = nullptr;    //!< its tangent-space normal map (glTF convention)
  const quadparam::LevelMesh* finest = nullptr;         //!< LOD0
  const quadparam::Image* finest_normal = nullptr;      //!< its normal map
  bool z_up = false;                                    //!< the input's up axis is +Z (else +Y)
  int size = 512;                                       //!< width = height of each preview, pixels
};

//! A rendered preview.
struct Preview {
  std::string name; //!< file name under previews/, e.g. "input.png"
  quadparam::Image image;
};

//! Renders the previews; the last one is the contact sheet ("contact_sheet.png").
std::vector<Preview> render_previews(const PreviewScene& scene);

} // namespace qp_tool
