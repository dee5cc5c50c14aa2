// Reader for user constraint edges (§5 "Constraints": feature curves along edges of the input).
#include "quadparam/mesh/read_features.h"

#include "quadparam/mesh/topology.h"

#include <algorithm>
#include <charconv>
#include <filesystem>
#include <fstream>
#include <unordered_set>

namespace quadparam {

namespace {

bool parse_index(const char*& p, const char* end, long long& value) {
  while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
  if (p == end) return false;
  auto [next, ec] = std::from_chars(p, end, value);
  if (ec != std::errc() || next == p) return false;
  p = next;
  return true;
}

} // namespace

FeatureEdges read_feature_edges(const std::string& path, const TriangleMesh& mesh) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(path, "no such file");
  if (!fs::is_regular_file(path, ec)) throw InputError(path, "not a regular file");
  const auto size = fs::file_size(path, ec);
  if (ec) throw InputError(path, "cannot read the file size");
  if (size > (1ull << 30)) throw InputError(path, "feature file larger than 1 GiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "cannot open for reading");
  std::string text(static_cast<std::size_t>(size), '\0');
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::size_t>(in.gcount()) != size) throw InputError(path, "short read");

  // Mesh edges for the membership check.
  std::unordered_set<unsigned long long> mesh_edges;
  mesh_edges.reserve(mesh.triangles.size() * 3);
  auto key = [](int a, int b) {
    return (static_cast<unsigned long long>(std::min(a, b)) << 32) | static_cast<unsigned>(std::max(a, b));
  };
  for (const auto& t : mesh.triangles)
    for (int i = 0; i < 3; ++i) mesh_edges.insert(key(t[i], t[(i + 1) % 3]));

  FeatureEdges result;
  const long long n_file = static_cast<long long>(mesh.file_vertex_to_vertex.size());
  std::size_t line_no = 0, pos = 0;
  while (pos < text.size()) {
    std::size_t eol = text.find('\n', pos);
    if (eol == std::string::npos) eol = text.size();
    ++line_no;
    std::string_view line(text.data() + pos, eol - pos);
    pos = eol + 1;
    if (const auto hash = line.find('#'); hash != std::string_view::npos) line = line.substr(0, hash);
    const char* p = line.data();
    const char* end = line.data() + line.size();
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
    if (p == end) continue;
    long long a = 0, b = 0;
    if (!parse_index(p, end, a) || !parse_index(p, end, b))
      throw InputError(path, "line " + std::to_string(line_no) + ": expected two vertex indices \"i j\"");
    while (p < end && (*p == ' ' || *p == '\t' || *p == '\r')) ++p;
    if (p != end) throw InputError(path, "line " + std::to_string(line_no) + ": unexpected text after \"i j\"");
    if (a < 0 || b < 0 || a >= n_file || b >= n_file)
      throw InputError(path, "line " + std::to_string(line_no) + ": vertex index out of range (the input has " +
                                 std::to_string(n_file) + " vertices)");
    if (a == b)
      throw InputError(path, "line " + std::to_string(line_no) + ": vertex " + std::to_string(a) + " paired with itself");
    const int va = mesh.file_vertex_to_vertex[static_cast<std::size_t>(a)];
    const int vb = mesh.file_vertex_to_vertex[static_cast<std::size_t>(b)];
    if (va < 0 || vb < 0 || va == vb) {
      ++result.dropped;
      continue;
    }
    if (!mesh_edges.count(key(va, vb)))
      throw InputError(path, "line " + std::to_string(line_no) + ": vertices " + std::to_string(a) + " and " +
                                 std::to_string(b) + " are not joined by an edge of the mesh");
    result.edges.push_back({std::min(va, vb), std::max(va, vb)});
  }
  std::sort(result.edges.begin(), result.edges.end());
  result.edges.erase(std::unique(result.edges.begin(), result.edges.end()), result.edges.end());
  return result;
}

} // namespace quadparam
