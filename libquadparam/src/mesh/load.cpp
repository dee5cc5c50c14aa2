// Mesh loading entry point: dispatch on the extension. Minimal OBJ reader, to be replaced by the
// bounded readers of the mesh phase.
#include "quadparam/mesh/load.h"

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace quadparam {

LoadResult load_mesh(const std::string& path, const LoadOptions& options) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path, "no such file");
  if (fs::is_directory(path, ec)) throw InputError(path, "is a directory, not a mesh file");
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext != ".obj") throw InputError(path, "unsupported file extension '" + ext + "'");
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open for reading");
  LoadResult r;
  r.report.file = path;
  r.report.format = "obj";
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string tag;
    ls >> tag;
    if (tag == "v") {
      Vec3 p;
      ls >> p.x() >> p.y() >> p.z();
      r.mesh.positions.push_back(p);
    } else if (tag == "f") {
      std::vector<int> idx;
      std::string tok;
      while (ls >> tok) idx.push_back(std::stoi(tok.substr(0, tok.find('/'))) - 1);
      ++r.report.file_faces;
      for (std::size_t i = 2; i < idx.size(); ++i) r.mesh.triangles.push_back({idx[0], idx[i - 1], idx[i]});
    }
  }
  r.report.file_vertices = static_cast<long long>(r.mesh.positions.size());
  r.report.file_triangles = static_cast<long long>(r.mesh.triangles.size());
  for (std::size_t i = 0; i < r.mesh.positions.size(); ++i) r.mesh.file_vertex_to_vertex.push_back(static_cast<int>(i));
  return r;
}

} // namespace quadparam
