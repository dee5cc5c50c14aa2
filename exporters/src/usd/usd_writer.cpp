// USD writer: a text layer (usda 1.0) with a catmullClark base mesh and a `lod` variant set of
// polygonal levels, UsdPreviewSurface materials, and its usdz package. Follows DESIGN.md "USD
// layout", the UsdGeomMesh schema (subdivisionScheme, creases / corners with sharpness 10 =
// SHARPNESS_INFINITE, faceVarying indexed primvars), the UsdPreviewSurface specification
// (UsdUVTexture scale / bias for normal maps, sourceColorSpace, UsdPrimvarReader_float2) and the
// usdz specification (usdz_archive.cpp). The hierarchy's subdivision settings match
// src/internal/subdivision.cpp: boundaries edge-only, face-varying data linear everywhere.
#include "quadparam/export/usd_writer.h"

#include "quadparam/export/version.h"
#include "usdz_archive.h"

#include <algorithm>
#include <charconv>
#include <fstream>
#include <limits>
#include <map>
#include <stdexcept>

#include <tbb/parallel_for.h>

namespace quadparam {

namespace {

// The mesh data of one USD Mesh opinion (base or a variant), already in the output frame.
struct UsdMeshData {
  std::vector<Vec3f> points;
  std::vector<int> face_vertex_counts;
  std::vector<int> face_vertex_indices;
  std::vector<Vec2f> st;              // st values (USD convention)
  std::vector<int> st_indices;        // one per face vertex
  std::vector<Vec3f> normals;         // per point ("vertex") or per normal index ("faceVarying")
  std::vector<int> normal_indices;    // empty: vertex interpolation
  std::vector<int> crease_indices;
  std::vector<int> crease_lengths;
  std::vector<int> corner_indices;
};

Vec2f to_st(const Vec2f& uv) { return Vec2f(uv.x(), 1.0f - uv.y()); }

// Deduplicated st values + indices, values in first-appearance order.
void set_indexed_st(UsdMeshData& m, const std::vector<Vec2f>& corner_st) {
  std::map<std::pair<float, float>, int> index;
  m.st_indices.reserve(corner_st.size());
  for (const Vec2f& v : corner_st) {
    auto [it, inserted] = index.emplace(std::make_pair(v.x(), v.y()), static_cast<int>(m.st.size()));
    if (inserted) m.st.push_back(v);
    m.st_indices.push_back(it->second);
  }
}

UsdMeshData base_mesh_data(const AssetContent& c) {
  UsdMeshData m;
  const PolyMesh& b = c.base;
  m.points.reserve(b.positions.size());
  for (const Vec3& p : b.positions) m.points.push_back(to_y_up(p, c.up_axis).cast<float>());
  for (int f = 0; f < b.n_faces(); ++f) m.face_vertex_counts.push_back(b.face_size(f));
  m.face_vertex_indices = b.face_vertices;
  const std::vector<Vec2f> uvs = c.base_uvs.empty() ? face_varying_uvs(b, c.levels[0]) : c.base_uvs;
  std::vector<Vec2f> corner_st(uvs.size());
  std::transform(uvs.begin(), uvs.end(), corner_st.begin(), to_st);
  set_indexed_st(m, corner_st);
  for (const auto& e : b.sharp_edges) {
    m.crease_indices.push_back(e[0]);
    m.crease_indices.push_back(e[1]);
    m.crease_lengths.push_back(2);
  }
  m.corner_indices = b.sharp_vertices;
  return m;
}

UsdMeshData level_mesh_data(const LevelMesh& level, UpAxis up) {
  UsdMeshData m;
  const std::size_t n = level.n_vertices();
  // Weld the chart-split vertices back to control vertices.
  std::vector<int> source(n);
  int n_points = 0;
  for (std::size_t i = 0; i < n; ++i) {
    source[i] = level.vertex_source.empty() ? static_cast<int>(i) : level.vertex_source[i];
    n_points = std::max(n_points, source[i] + 1);
  }
  m.points.assign(n_points, Vec3f::Zero());
  std::vector<char> seen(n_points, 0);
  std::vector<Vec3f> point_normals(n_points, Vec3f::Zero());
  bool normals_agree = true;
  for (std::size_t i = 0; i < n; ++i) {
    const int s = source[i];
    const Vec3f nrm = to_y_up(level.normals[i], up).normalized();
    if (!seen[s]) {
      seen[s] = 1;
      m.points[s] = to_y_up(level.positions[i], up);
      point_normals[s] = nrm;
    } else if ((point_normals[s] - nrm).squaredNorm() > 1e-12f) {
      normals_agree = false;
    }
  }
  const std::size_t n_corners = level.indices.size();
  m.face_vertex_counts.assign(n_corners / 3, 3);
  m.face_vertex_indices.resize(n_corners);
  for (std::size_t i = 0; i < n_corners; ++i) m.face_vertex_indices[i] = source[level.indices[i]];
  m.st.resize(n);
  for (std::size_t i = 0; i < n; ++i) m.st[i] = to_st(level.uvs[i]);
  m.st_indices.assign(level.indices.begin(), level.indices.end());
  if (normals_agree) {
    m.normals = std::move(point_normals);
  } else {
    m.normals.resize(n);
    for (std::size_t i = 0; i < n; ++i) m.normals[i] = to_y_up(level.normals[i], up).normalized();
    m.normal_indices = m.st_indices;
  }
  return m;
}

// usda text with shortest round-trip numbers. Long arrays are formatted in chunks on both cores and
// joined in order: the same bytes as one pass.
class UsdaText {
public:
  std::string& str() { return out_; }

  void line(int indent, std::string_view text) {
    out_.append(static_cast<std::size_t>(indent) * 4, ' ');
    out_.append(text);
    out_.push_back('\n');
  }
  void number(double v) { append_number(out_, v); }
  void number(float v) { append_number(out_, v); }
  // `<type> <name> = (x, y, ...)`, the first n components of v.
  template <class V> void tuple_value(int indent, std::string_view decl, const V& v, int n) {
    out_.append(static_cast<std::size_t>(indent) * 4, ' ');
    out_.append(decl);
    out_.append(" = ");
    append_tuple(out_, v, n);
    out_.push_back('\n');
  }
  // `<type>[] <name> = [...]`, optionally followed by metadata lines.
  void int_array(int indent, std::string_view decl, const std::vector<int>& values) {
    begin(indent, decl);
    list(values.size(), [&](std::string& s, std::size_t i) { append_number(s, values[i]); });
    out_.append("]\n");
  }
  void float_array(int indent, std::string_view decl, std::size_t count, float value) {
    begin(indent, decl);
    list(count, [&](std::string& s, std::size_t) { append_number(s, value); });
    out_.append("]\n");
  }
  // Array items are written without spaces ("[(x,y,z),...]") and, with digits > 0, to that many
  // significant digits (unit normals and st coordinates: 5 and 6 digits are below a 2 x 10^-5
  // radian / 0.002-texel step at 2048 texels); digits = 0: shortest round trip.
  template <class V>
  void tuple_array(int indent, std::string_view decl, const std::vector<V>& values, int n,
                   std::string_view interpolation = {}, int digits = 0) {
    begin(indent, decl);
    list(values.size(), [&](std::string& s, std::size_t i) { append_compact_tuple(s, values[i], n, digits); });
    out_.push_back(']');
    if (!interpolation.empty()) {
      out_.append(" (\n");
      line(indent + 1, std::string("interpolation = \"") + std::string(interpolation) + "\"");
      line(indent, ")");
    } else {
      out_.push_back('\n');
    }
  }

private:
  static void append_number(std::string& s, double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    s.append(buf, r.ptr);
  }
  static void append_number(std::string& s, float v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    s.append(buf, r.ptr);
  }
  static void append_number(std::string& s, int v) {
    char buf[16];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    s.append(buf, r.ptr);
  }
  static void append_digits(std::string& s, float v, int digits) {
    char buf[32];
    const auto r = digits > 0 ? std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, digits)
                              : std::to_chars(buf, buf + sizeof buf, v);
    s.append(buf, r.ptr);
  }
  template <class T> static void append_compact_tuple(std::string& s, const T& v, int n, int digits) {
    s.push_back('(');
    for (int c = 0; c < n; ++c) {
      if (c) s.push_back(',');
      append_digits(s, static_cast<float>(v[c]), digits);
    }
    s.push_back(')');
  }
  template <class T> static void append_tuple(std::string& s, const T& v, int n) {
    s.push_back('(');
    for (int c = 0; c < n; ++c) {
      if (c) s.append(", ");
      append_number(s, v[c]);
    }
    s.push_back(')');
  }
  // Items 0..n-1 separated by ", " (item(s, i) appends item i to s): short lists in place, long
  // ones in chunks of `chunk` items formatted in parallel, then appended in order.
  template <class Item> void list(std::size_t n, Item&& item) {
    constexpr std::size_t chunk = 16384;
    auto run = [&](std::string& s, std::size_t begin, std::size_t end) {
      for (std::size_t i = begin; i < end; ++i) {
        if (i) s.push_back(',');
        item(s, i);
      }
    };
    if (n <= 2 * chunk) {
      run(out_, 0, n);
      return;
    }
    std::vector<std::string> parts((n + chunk - 1) / chunk);
    tbb::parallel_for(std::size_t{0}, parts.size(), [&](std::size_t c) {
      run(parts[c], c * chunk, std::min(n, (c + 1) * chunk));
    });
    for (const std::string& part : parts) out_.append(part);
  }
  void begin(int indent, std::string_view decl) {
    out_.append(static_cast<std::size_t>(indent) * 4, ' ');
    out_.append(decl);
    out_.append(" = [");
  }
  std::string out_;
};

void write_extent(UsdaText& t, int indent, const std::vector<Vec3f>& points) {
  Vec3f lo = Vec3f::Constant(std::numeric_limits<float>::max());
  Vec3f hi = Vec3f::Constant(std::numeric_limits<float>::lowest());
  for (const Vec3f& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  if (points.empty()) lo = hi = Vec3f::Zero();
  t.tuple_array(indent, "float3[] extent", std::vector<Vec3f>{lo, hi}, 3);
}

// The attributes of one Mesh opinion, in a fixed order.
// `under`: the base opinions a variant composes over (nullptr for the base itself); a normals
// attribute the base authors and the variant does not is blocked, so that it cannot pair the base's
// normals with the variant's points.
void write_mesh_attributes(UsdaText& t, int indent, const UsdMeshData& m, bool subdivision, bool clear_creases,
                           const std::string& material, const UsdMeshData* under) {
  if (subdivision) {
    if (!m.corner_indices.empty()) {
      t.int_array(indent, "int[] cornerIndices", m.corner_indices);
      t.float_array(indent, "float[] cornerSharpnesses", m.corner_indices.size(), 10.0f);
    }
    if (!m.crease_lengths.empty()) {
      t.int_array(indent, "int[] creaseIndices", m.crease_indices);
      t.int_array(indent, "int[] creaseLengths", m.crease_lengths);
      t.float_array(indent, "float[] creaseSharpnesses", m.crease_lengths.size(), 10.0f);
    }
  } else if (clear_creases) {
    t.line(indent, "int[] cornerIndices = []");
    t.line(indent, "float[] cornerSharpnesses = []");
    t.line(indent, "int[] creaseIndices = []");
    t.line(indent, "int[] creaseLengths = []");
    t.line(indent, "float[] creaseSharpnesses = []");
  }
  write_extent(t, indent, m.points);
  t.int_array(indent, "int[] faceVertexCounts", m.face_vertex_counts);
  t.int_array(indent, "int[] faceVertexIndices", m.face_vertex_indices);
  if (subdivision) {
    t.line(indent, "uniform token faceVaryingLinearInterpolation = \"all\"");
    t.line(indent, "uniform token interpolateBoundary = \"edgeOnly\"");
  }
  t.line(indent, "rel material:binding = <" + material + ">");
  if (!m.normals.empty()) {
    if (m.normal_indices.empty()) {
      t.tuple_array(indent, "normal3f[] normals", m.normals, 3, "vertex", 5);
    } else {
      t.tuple_array(indent, "normal3f[] primvars:normals", m.normals, 3, "faceVarying", 5);
      t.int_array(indent, "int[] primvars:normals:indices", m.normal_indices);
    }
  }
  if (under != nullptr && !under->normals.empty()) {
    const bool base_face_varying = !under->normal_indices.empty();
    const bool face_varying = !m.normal_indices.empty();
    if (m.normals.empty() || base_face_varying != face_varying) {
      if (base_face_varying) {
        t.line(indent, "normal3f[] primvars:normals = None");
        t.line(indent, "int[] primvars:normals:indices = None");
      } else {
        t.line(indent, "normal3f[] normals = None");
      }
    }
  }
  t.line(indent, "uniform token orientation = \"rightHanded\"");
  t.tuple_array(indent, "point3f[] points", m.points, 3);
  t.tuple_array(indent, "texCoord2f[] primvars:st", m.st, 2, "faceVarying", 6);
  t.int_array(indent, "int[] primvars:st:indices", m.st_indices);
  t.line(indent, std::string("uniform token subdivisionScheme = \"") + (subdivision ? "catmullClark" : "none") + "\"");
}

std::string texture_path(const std::string& name) { return "./textures/" + name; }

void write_material(UsdaText& t, int indent, const AssetContent& c, const std::string& name, int normal_level) {
  const std::string path = "/root/materials/" + name;
  t.line(indent, "def Material \"" + name + "\"");
  t.line(indent, "{");
  const int in = indent + 1;
  t.line(in, "token outputs:surface.connect = <" + path + "/surface.outputs:surface>");
  t.line(in, "");
  t.line(in, "def Shader \"surface\"");
  t.line(in, "{");
  t.line(in + 1, "uniform token info:id = \"UsdPreviewSurface\"");
  t.line(in + 1, "color3f inputs:diffuseColor.connect = <" + path + "/color_texture.outputs:rgb>");
  t.line(in + 1, "float inputs:metallic = 0");
  if (normal_level >= 0) t.line(in + 1, "normal3f inputs:normal.connect = <" + path + "/normal_texture.outputs:rgb>");
  t.str().append(static_cast<std::size_t>(in + 1) * 4, ' ');
  t.str().append("float inputs:roughness = ");
  t.number(c.roughness);
  t.str().push_back('\n');
  t.line(in + 1, "int inputs:useSpecularWorkflow = 0");
  t.line(in + 1, "token outputs:surface");
  t.line(in, "}");
  t.line(in, "");
  t.line(in, "def Shader \"st_reader\"");
  t.line(in, "{");
  t.line(in + 1, "uniform token info:id = \"UsdPrimvarReader_float2\"");
  t.line(in + 1, "string inputs:varname = \"st\"");
  t.line(in + 1, "float2 outputs:result");
  t.line(in, "}");
  auto texture = [&](const std::string& shader, const std::string& file, bool is_normal) {
    t.line(in, "");
    t.line(in, "def Shader \"" + shader + "\"");
    t.line(in, "{");
    t.line(in + 1, "uniform token info:id = \"UsdUVTexture\"");
    if (is_normal) {
      t.line(in + 1, "float4 inputs:bias = (-1, -1, -1, 0)");
    }
    t.line(in + 1, "asset inputs:file = @" + texture_path(file) + "@");
    if (is_normal) t.line(in + 1, "float4 inputs:scale = (2, 2, 2, 1)");
    t.line(in + 1, std::string("token inputs:sourceColorSpace = \"") + (is_normal ? "raw" : "sRGB") + "\"");
    t.line(in + 1, "float2 inputs:st.connect = <" + path + "/st_reader.outputs:result>");
    t.line(in + 1, "token inputs:wrapS = \"clamp\"");
    t.line(in + 1, "token inputs:wrapT = \"clamp\"");
    t.line(in + 1, "float3 outputs:rgb");
    t.line(in, "}");
  };
  texture("color_texture", color_texture_name(c.color.mime_type), false);
  if (normal_level >= 0) texture("normal_texture", normal_texture_name(normal_level), true);
  t.line(indent, "}");
}

void write_bytes(const std::filesystem::path& path, const void* data, std::size_t size) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (out) out.write(static_cast<const char*>(data), static_cast<std::streamsize>(size));
  if (!out) throw ProcessingError("cannot write " + path.string());
}

} // namespace

namespace {

void write_stage_metadata(UsdaText& t, const AssetContent& content, const std::string& default_prim,
                          const std::string& doc) {
  t.line(0, "#usda 1.0");
  t.line(0, "(");
  t.line(1, "defaultPrim = \"" + default_prim + "\"");
  t.line(1, "doc = \"" + doc + "\"");
  t.str().append("    metersPerUnit = ");
  t.number(content.unit_scale);
  t.str().push_back('\n');
  t.line(1, "upAxis = \"Y\"");
  t.line(0, ")");
  t.line(0, "");
}

// The base domain's mesh data (level 0 where the content has no base domain).
UsdMeshData base_domain_data(const AssetContent& content) {
  return content.base.n_faces() > 0 ? base_mesh_data(content) : level_mesh_data(content.levels[0], content.up_axis);
}

// The root layer in two parts around /root's reference line, which differs between asset.usda
// (internal reference to the class prim /base_domain, appended by usda_layer()) and the usdz
// (asset-path reference to its base_domain.usda): each part is formatted once for both files.
struct RootLayer {
  std::string head; //!< stage metadata and /root's opening up to its references
  std::string rest; //!< the rest of /root: the mesh with its lod variant set, the materials
};

RootLayer make_root_layer(const AssetContent& content) {
  validate_asset_content(content);
  const int L = static_cast<int>(content.levels.size());
  const bool has_base = content.base.n_faces() > 0;
  const UsdMeshData base = base_domain_data(content);
  const bool base_has_creases = has_base && (!base.crease_lengths.empty() || !base.corner_indices.empty());

  RootLayer out;
  UsdaText h;
  write_stage_metadata(h, content, "root",
                       std::string("quadparam ") + export_version() +
                           ": Catmull-Clark quad base domain with polygonal levels of detail in variant set lod");
  // Composition (LIVRPS): a prim's local opinions are stronger than its variants', so opinions the
  // lod variants must override cannot be authored on /root/mesh itself. The base domain is a prim
  // /base_domain that /root references (weaker than the variant set authored on /root/mesh): the
  // class prim of asset.usda, the defaultPrim of the usdz's base_domain.usda. With no variant
  // selected /root/mesh composes to the base domain, with LOD{i} selected the variant's points,
  // topology, st, creases, normals and binding win. The base's binding targets
  // /base_domain/materials/base, inside the referenced prim, so the reference maps it to
  // /root/materials/base.
  h.line(0, "def Xform \"root\" (");
  h.line(1, "kind = \"component\"");
  out.head = std::move(h.str());

  UsdaText t;
  std::size_t estimate = 1 << 16;
  for (const LevelMesh& m : content.levels) estimate += m.n_vertices() * 120 + m.indices.size() * 16;
  t.str().reserve(estimate);
  t.line(0, ")");
  t.line(0, "{");
  if (content.origin != Vec3::Zero()) {
    // the points are relative to AssetContent::origin: /root puts them back (Y-up, input units)
    t.tuple_value(1, "double3 xformOp:translate", to_y_up(content.origin, content.up_axis), 3);
    t.line(1, "uniform token[] xformOpOrder = [\"xformOp:translate\"]");
    t.line(0, "");
  }
  t.line(1, "def Mesh \"mesh\" (");
  t.line(2, "prepend apiSchemas = [\"MaterialBindingAPI\"]");
  t.line(2, "variants = {");
  t.line(3, "string lod = \"LOD0\"");
  t.line(2, "}");
  t.line(2, "prepend variantSets = \"lod\"");
  t.line(1, ")");
  t.line(1, "{");
  t.line(2, "variantSet \"lod\" = {");
  for (int k = L - 1; k >= 0; --k) { // LOD0 (the finest) first
    const UsdMeshData level = level_mesh_data(content.levels[k], content.up_axis);
    const std::string lod = "LOD" + std::to_string(lod_index(content, k));
    t.line(3, "\"" + lod + "\" {");
    write_mesh_attributes(t, 4, level, false, base_has_creases, "/root/materials/" + lod, &base);
    t.line(3, "}");
  }
  t.line(2, "}");
  t.line(1, "}");
  t.line(0, "");
  t.line(1, "def Scope \"materials\"");
  t.line(1, "{");
  write_material(t, 2, content, "base", -1);
  for (int k = L - 1; k >= 0; --k) {
    t.line(2, "");
    write_material(t, 2, content, "LOD" + std::to_string(lod_index(content, k)), lod_index(content, k));
  }
  t.line(1, "}");
  t.line(0, "}");
  out.rest = std::move(t.str());
  return out;
}

// The doc string of the prim holding the base domain (the class prim of asset.usda, the defaultPrim
// of the usdz's base_domain.usda).
constexpr const char* kBaseDomainDoc =
    "The quad base domain of /root/mesh, referenced by /root so that the lod variants override it";

// asset.usda: the root layer with the base domain as the class prim /base_domain.
std::string usda_layer(const AssetContent& content, const RootLayer& root) {
  UsdaText t;
  t.str().reserve(root.head.size() + root.rest.size() + (1 << 12) + content.base.n_vertices() * 120 +
                  content.base.face_vertices.size() * 16);
  t.str().append(root.head);
  t.line(1, "prepend references = </base_domain>");
  t.str().append(root.rest);
  t.line(0, "");
  t.line(0, "class \"base_domain\" (");
  t.line(1, std::string("doc = \"") + kBaseDomainDoc + "\"");
  t.line(0, ")");
  t.line(0, "{");
  t.line(1, "over \"mesh\"");
  t.line(1, "{");
  write_mesh_attributes(t, 2, base_domain_data(content), content.base.n_faces() > 0, false,
                        "/base_domain/materials/base", nullptr);
  t.line(1, "}");
  t.line(0, "}");
  return std::move(t.str());
}

// The usdz's root layer: /root references base_domain.usda by asset path.
std::string usdz_root_layer(const RootLayer& root) {
  UsdaText t;
  t.str().reserve(root.head.size() + root.rest.size() + 64);
  t.str().append(root.head);
  t.line(1, "prepend references = @./base_domain.usda@");
  t.str().append(root.rest);
  return std::move(t.str());
}

// The usdz's second layer: the base domain as /base_domain/mesh, the prim that /root references
// (its defaultPrim). The binding's target lies inside the referenced prim, which the reference maps
// to /root/materials/base.
std::string make_base_layer(const AssetContent& content) {
  UsdaText t;
  t.str().reserve((1 << 12) + content.base.n_vertices() * 120 + content.base.face_vertices.size() * 16);
  write_stage_metadata(t, content, "base_domain",
                       kBaseDomainDoc);
  t.line(0, "def Xform \"base_domain\"");
  t.line(0, "{");
  t.line(1, "def Mesh \"mesh\" (");
  t.line(2, "prepend apiSchemas = [\"MaterialBindingAPI\"]");
  t.line(1, ")");
  t.line(1, "{");
  write_mesh_attributes(t, 2, base_domain_data(content), content.base.n_faces() > 0, false,
                        "/base_domain/materials/base", nullptr);
  t.line(1, "}");
  t.line(0, "}");
  return std::move(t.str());
}

} // namespace

std::string make_usda(const AssetContent& content) { return usda_layer(content, make_root_layer(content)); }

std::string make_usdz_root_layer(const AssetContent& content) { return usdz_root_layer(make_root_layer(content)); }

std::string make_usdz_base_layer(const AssetContent& content) {
  validate_asset_content(content);
  return make_base_layer(content);
}

namespace {
// The usdz files: the root layer first, the base domain's layer, then the textures under textures/
// (spans into the layers and `content`).
std::vector<internal::ZipEntry> usdz_entries(const AssetContent& content, const std::string& layer,
                                             const std::string& base_layer) {
  std::vector<internal::ZipEntry> entries;
  entries.push_back({"asset.usda", {reinterpret_cast<const std::uint8_t*>(layer.data()), layer.size()}});
  entries.push_back({"base_domain.usda", {reinterpret_cast<const std::uint8_t*>(base_layer.data()), base_layer.size()}});
  entries.push_back({"textures/" + color_texture_name(content.color.mime_type), content.color.bytes});
  for (std::size_t k = 0; k < content.normal_maps.size(); ++k)
    entries.push_back({"textures/" + normal_texture_name(lod_index(content, static_cast<int>(k))), content.normal_maps[k].bytes});
  return entries;
}
} // namespace

std::vector<std::uint8_t> make_usdz(const AssetContent& content) {
  const std::string layer = make_usdz_root_layer(content);
  const std::string base_layer = make_base_layer(content);
  return internal::make_usdz_archive(usdz_entries(content, layer, base_layer));
}

AssetFiles write_usd_assets(const AssetContent& content, const std::filesystem::path& directory,
                            const UsdOptions& options) {
  validate_asset_content(content);
  std::filesystem::create_directories(directory);
  AssetFiles result;
  auto written = [&](const std::string& name, std::size_t bytes) {
    result.files.push_back(name);
    log_message(options.log, LogLevel::info, "USD: wrote " + name + " (" + std::to_string(bytes) + " bytes)");
  };
  if (!options.write_usdz && !options.write_usda) return result;
  const RootLayer root = make_root_layer(content); // formatted once for both files
  if (options.write_usdz) {
    const std::string layer = usdz_root_layer(root);
    const std::string base_layer = make_base_layer(content);
    const std::filesystem::path path = directory / "asset.usdz";
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    internal::write_usdz_archive(usdz_entries(content, layer, base_layer), [&](const std::uint8_t* data, std::size_t size) {
      if (out) out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    });
    out.close();
    if (!out) throw ProcessingError("cannot write " + path.string());
    written("asset.usdz", std::filesystem::file_size(path));
  }
  if (options.write_usda) {
    const std::string layer = usda_layer(content, root);
    write_bytes(directory / "asset.usda", layer.data(), layer.size());
    written("asset.usda", layer.size());
    for (const std::string& name : write_texture_files(content, directory / "textures"))
      written("textures/" + name, std::filesystem::file_size(directory / "textures" / name));
  }
  return result;
}

} // namespace quadparam
