#pragma once
// Test-side reading of the usda layers quadparam writes (DESIGN.md "USD layout"), independent of the
// writer: braced blocks, the attribute / relationship opinions of one prim body, and the composed
// opinions of /root/mesh for a `lod` variant selection under USD's strength order (LIVRPS: the
// prim's local opinions, then the selected variant's, then the base domain's, which come through
// /root's reference: internal, to the class prim /base_domain, in asset.usda; to the package's
// base_domain.usda in asset.usdz). No USD library is available on
// Debian 12, so this reads only the constructs the layout uses.
#include <catch2/catch.hpp>

#include <cstddef>
#include <map>
#include <regex>
#include <string>

namespace qptest {

//! The text between the first `open` at or after `from` and its matching `close`; `end` (if
//! given) gets the position of that `close`.
inline std::string usda_enclosed(const std::string& text, std::size_t from, char open, char close,
                                 std::size_t* end = nullptr) {
  const std::size_t first = text.find(open, from);
  REQUIRE(first != std::string::npos);
  int depth = 0;
  for (std::size_t i = first; i < text.size(); ++i) {
    if (text[i] == open) ++depth;
    else if (text[i] == close && --depth == 0) {
      if (end) *end = i;
      return text.substr(first + 1, i - first - 1);
    }
  }
  FAIL("unbalanced " << open << close);
  return {};
}

//! A braced block `{ ... }` (a prim's body, a variant set) from `from` on.
inline std::string usda_block(const std::string& text, std::size_t from, std::size_t* end = nullptr) {
  return usda_enclosed(text, from, '{', '}', end);
}

//! A prim's metadata `( ... )` from `from` on.
inline std::string usda_metadata(const std::string& text, std::size_t from, std::size_t* end = nullptr) {
  return usda_enclosed(text, from, '(', ')', end);
}

//! Attribute and relationship opinions at the top level of a prim body: property name -> the text
//! after '=' (value and any trailing metadata). Nested prims and variant sets are not entered.
inline std::map<std::string, std::string> usda_opinions(const std::string& body) {
  static const std::regex head(R"(^\s*(?:uniform\s+|custom\s+)*(rel|[A-Za-z0-9_]+(?:\[\])?)\s+([A-Za-z0-9_:]+)\s*=)");
  std::map<std::string, std::string> out;
  std::size_t i = 0;
  while (i < body.size()) {
    const std::size_t start = i;
    int depth = 0;
    for (; i < body.size(); ++i) {
      const char c = body[i];
      if (c == '(' || c == '[' || c == '{') ++depth;
      else if (c == ')' || c == ']' || c == '}') --depth;
      else if (c == '\n' && depth == 0) break;
    }
    const std::string statement = body.substr(start, i - start);
    ++i;
    // Match the declaration on its first characters only: values run to megabytes.
    const std::string first = statement.substr(0, std::min<std::size_t>(statement.size(), 160));
    std::smatch m;
    if (std::regex_search(first, m, head)) out[m[2]] = statement.substr(static_cast<std::size_t>(m.length(0)));
  }
  return out;
}

//! Number of top-level elements of an array value `[a, (b, c), ...]` (tuples count once); -1 when
//! the value is not an array, 0 for `[]`.
inline long usda_array_length(const std::string& value) {
  const std::size_t open = value.find('[');
  if (open == std::string::npos || value.find_first_not_of(" ") != open) return -1;
  long count = 0;
  int depth = 0;
  bool any = false;
  for (std::size_t i = open; i < value.size(); ++i) {
    const char c = value[i];
    if (c == '[' || c == '(') ++depth;
    else if (c == ']' || c == ')') {
      if (--depth == 0) break;
    } else if (c == ',' && depth == 1) ++count;
    else if (depth >= 1 && c != ' ' && c != '\n') any = true;
  }
  return any ? count + 1 : 0;
}

//! The prim opinions of quadparam's layer that compose /root/mesh.
struct UsdRootMesh {
  std::string root_metadata;                                      //!< /root's ( ... )
  std::string mesh_metadata;                                      //!< /root/mesh's ( ... )
  std::map<std::string, std::string> local;                       //!< authored on /root/mesh itself
  std::map<std::string, std::map<std::string, std::string>> lod;  //!< variant name -> opinions
  std::map<std::string, std::string> base;                        //!< /base_domain/mesh (referenced)
  bool external_base = false; //!< the base domain from base_domain.usda (asset.usdz), not the class prim
};

//! base_layer: empty (asset.usda: the base domain is the class prim /base_domain of `layer`) or
//! asset.usdz's base_domain.usda (its defaultPrim /base_domain holds `def Mesh "mesh"`).
inline UsdRootMesh read_root_mesh(const std::string& layer, const std::string& base_layer = {}) {
  UsdRootMesh r;
  const std::size_t root_at = layer.find("def Xform \"root\"");
  REQUIRE(root_at != std::string::npos);
  std::size_t meta_end = 0;
  r.root_metadata = usda_metadata(layer, root_at, &meta_end);
  const std::string root = usda_block(layer, meta_end);
  const std::size_t mesh_at = root.find("def Mesh \"mesh\"");
  REQUIRE(mesh_at != std::string::npos);
  r.mesh_metadata = usda_metadata(root, mesh_at, &meta_end);
  const std::string mesh = usda_block(root, meta_end);
  r.local = usda_opinions(mesh);
  const std::size_t vset_at = mesh.find("variantSet \"lod\" = {");
  REQUIRE(vset_at != std::string::npos);
  const std::string variants = usda_block(mesh, vset_at);
  static const std::regex variant_head("\"(LOD[0-9]+)\" \\{");
  std::size_t at = 0;
  while ((at = variants.find("\"LOD", at)) != std::string::npos) {
    const std::string head = variants.substr(at, 32);
    std::smatch m;
    REQUIRE(std::regex_search(head, m, variant_head));
    REQUIRE(m.position(0) == 0);
    std::size_t body_end = 0;
    r.lod[m[1]] = usda_opinions(usda_block(variants, at, &body_end));
    at = body_end + 1;
  }
  if (!base_layer.empty()) {
    r.external_base = true;
    REQUIRE(layer.find("\nclass \"base_domain\"") == std::string::npos);
    REQUIRE(base_layer.find("defaultPrim = \"base_domain\"") != std::string::npos);
    const std::size_t prim_at = base_layer.find("\ndef Xform \"base_domain\"");
    REQUIRE(prim_at != std::string::npos);
    const std::string prim = usda_block(base_layer, prim_at);
    const std::size_t def_at = prim.find("def Mesh \"mesh\"");
    REQUIRE(def_at != std::string::npos);
    usda_metadata(prim, def_at, &meta_end);
    r.base = usda_opinions(usda_block(prim, meta_end));
    return r;
  }
  const std::size_t class_at = layer.find("\nclass \"base_domain\"");
  REQUIRE(class_at != std::string::npos);
  const std::string cls = usda_block(layer, class_at);
  const std::size_t over_at = cls.find("over \"mesh\"");
  REQUIRE(over_at != std::string::npos);
  r.base = usda_opinions(usda_block(cls, over_at));
  return r;
}

//! /root/mesh's composed opinions with `lod = selection` ("" = no variant): local over the
//! variant over the referenced base domain.
inline std::map<std::string, std::string> compose_root_mesh(const UsdRootMesh& r, const std::string& selection) {
  REQUIRE(r.root_metadata.find(r.external_base ? "prepend references = @./base_domain.usda@"
                                                : "prepend references = </base_domain>") != std::string::npos);
  std::map<std::string, std::string> out = r.base;
  if (!selection.empty()) {
    REQUIRE(r.lod.count(selection) == 1);
    for (const auto& [k, v] : r.lod.at(selection)) out[k] = v;
  }
  for (const auto& [k, v] : r.local) out[k] = v;
  return out;
}

} // namespace qptest
