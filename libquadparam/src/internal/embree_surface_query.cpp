// Embree adapter: the only file that includes Embree. Implements SurfaceQuery (ray casts and closest
// points against the input scan) used by projection (§4.2), the metrics (§6) and baking (§6).
//
// The scene stores the mesh in single precision, translated to its bounding-box centre so that scans
// far from the origin keep their precision; every result is refined in double precision against the
// original triangles. Ties (equal distances) are broken by the smaller triangle index so results do
// not depend on the BVH or thread count.
#include "quadparam/mesh/surface_query.h"

#include "internal/triangle_geometry.h"

#include <embree3/rtcore.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

// Embree's device configuration. Fuzz builds fix the instruction set (every x86-64 CI machine has
// SSE4.2), so that the same inputs take the same paths on any machine (tools/run_fuzz.sh).
#ifndef QUADPARAM_EMBREE_CONFIG
#define QUADPARAM_EMBREE_CONFIG "verbose=0"
#endif

namespace quadparam {

namespace {

using internal::closest_on_triangle;


// Embree's ray and point-query checks: every coordinate finite and within 1.8e18 in single
// precision (FLT_LARGE in its sources; it asserts on anything else).
bool castable(const Vec3& v) {
  constexpr double limit = 1e18;
  return std::abs(v.x()) <= limit && std::abs(v.y()) <= limit && std::abs(v.z()) <= limit;
}

struct QueryState {
  const std::vector<Vec3>* positions;
  const std::vector<std::array<int, 3>>* triangles;
  Vec3 p;       // query point in mesh coordinates
  Vec3 centre;  // scene translation
  ClosestPoint best;
  long long visits = 0; // triangles the traversal handed to the callback
};

bool point_query_callback(RTCPointQueryFunctionArguments* args) {
  auto* st = static_cast<QueryState*>(args->userPtr);
  ++st->visits;
  const int t = static_cast<int>(args->primID);
  const auto& tri = (*st->triangles)[t];
  double u, v;
  const Vec3 q = closest_on_triangle(st->p, (*st->positions)[tri[0]], (*st->positions)[tri[1]],
                                     (*st->positions)[tri[2]], u, v);
  const double d = (q - st->p).norm();
  if (d < st->best.distance || (d == st->best.distance && t < st->best.triangle)) {
    st->best = {t, q, u, v, d};
    // Embree compares in float: keep a tiny margin so ties remain reachable.
    const float r = static_cast<float>(d) * (1.0f + 1e-6f) + 1e-30f;
    if (r < args->query->radius) {
      args->query->radius = r;
      return true;
    }
  }
  return false;
}

// intersect_all(): the context carries the callback; every candidate hit is reported and rejected,
// so that the traversal goes on to the next one.
struct CollectContext {
  RTCIntersectContext ctx; // first member: Embree passes &ctx back to the filter
  const std::function<void(std::size_t, int)>* on_hit;
};

void collect_filter(const RTCFilterFunctionNArguments* args) {
  const auto* cc = reinterpret_cast<const CollectContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    (*cc->on_hit)(RTCRayN_id(args->ray, args->N, i), static_cast<int>(RTCHitN_primID(args->hit, args->N, i)));
    args->valid[i] = 0;
  }
}

} // namespace

struct SurfaceQuery::Impl {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<Vec3> positions;
  std::vector<std::array<int, 3>> triangles;
  Vec3 centre = Vec3::Zero();
  double diagonal = 0; // of the mesh's bounding box at construction (closest_point_near's bounds)
  bool stream_supported = false; // Embree built with ray streams (rtcIntersect1M)
  RTCGeometry geometry = nullptr; // kept (not owned) for update_positions()
  bool refittable = false;

  ~Impl() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }

  RayHit refine(int t, const Vec3& o, const Vec3& d) const {
    // Moller-Trumbore in double precision on the hit triangle.
    const auto& tri = triangles[t];
    const Vec3 &a = positions[tri[0]], &b = positions[tri[1]], &c = positions[tri[2]];
    const Vec3 e1 = b - a, e2 = c - a;
    const Vec3 pv = d.cross(e2);
    const double det = e1.dot(pv);
    RayHit h;
    h.triangle = t;
    if (std::abs(det) < 1e-300) return h;
    const Vec3 tv = o - a;
    const Vec3 qv = tv.cross(e1);
    h.u = std::clamp(tv.dot(pv) / det, 0.0, 1.0);
    h.v = std::clamp(d.dot(qv) / det, 0.0, 1.0 - h.u);
    h.t = e2.dot(qv) / det;
    return h;
  }

  bool fill(RTCRayHit& rh, const Ray& ray) const { return fill(rh, ray.origin, ray.dir, ray.tnear, ray.tfar); }

  //! Fills rh for Embree; a ray Embree cannot take (an origin or direction that is not finite or
  //! beyond its single-precision range once translated, which Embree asserts on) becomes an
  //! inactive ray (tnear > tfar) that hits nothing. Returns whether the ray is cast.
  bool fill(RTCRayHit& rh, const Vec3& origin, const Vec3& dir, double tnear, double tfar) const {
    const Vec3 o = origin - centre;
    if (!castable(o) || !castable(dir)) {
      fill_inactive(rh);
      return false;
    }
    rh.ray.org_x = static_cast<float>(o.x());
    rh.ray.org_y = static_cast<float>(o.y());
    rh.ray.org_z = static_cast<float>(o.z());
    rh.ray.dir_x = static_cast<float>(dir.x());
    rh.ray.dir_y = static_cast<float>(dir.y());
    rh.ray.dir_z = static_cast<float>(dir.z());
    rh.ray.tnear = static_cast<float>(std::max(0.0, tnear));
    rh.ray.tfar = std::isfinite(tfar) ? static_cast<float>(tfar) : std::numeric_limits<float>::infinity();
    rh.ray.time = 0;
    rh.ray.mask = 0xFFFFFFFFu;
    rh.ray.id = 0;
    rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    return true;
  }

  static void fill_inactive(RTCRayHit& rh) {
    rh.ray.org_x = rh.ray.org_y = rh.ray.org_z = 0;
    rh.ray.dir_x = 1, rh.ray.dir_y = rh.ray.dir_z = 0;
    rh.ray.tnear = 1, rh.ray.tfar = 0, rh.ray.time = 0;
    rh.ray.mask = 0xFFFFFFFFu, rh.ray.id = 0, rh.ray.flags = 0;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  }

  RayHit cast(const Vec3& origin, const Vec3& dir, double tnear, double tfar) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    RTCRayHit rh;
    if (!fill(rh, origin, dir, tnear, tfar)) return {};
    rtcIntersect1(scene, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return {};
    return refine(static_cast<int>(rh.hit.primID), origin, dir);
  }

  //! closest_point(); visits (when given) receives the number of triangles the traversal visited.
  ClosestPoint closest(const Vec3& p, double max_distance, long long* visits) const {
    if (triangles.empty()) return {};
    QueryState st{&positions, &triangles, p, centre, {}};
    RTCPointQuery q;
    const Vec3 o = p - centre;
    if (!castable(o)) return {}; // not finite, or beyond single precision's range: nothing is near
    q.x = static_cast<float>(o.x());
    q.y = static_cast<float>(o.y());
    q.z = static_cast<float>(o.z());
    q.time = 0;
    q.radius = std::isfinite(max_distance) ? static_cast<float>(max_distance) * (1.0f + 1e-6f)
                                           : std::numeric_limits<float>::infinity();
    RTCPointQueryContext ctx;
    rtcInitPointQueryContext(&ctx);
    rtcPointQuery(scene, &q, &ctx, point_query_callback, &st);
    if (visits) *visits = st.visits;
    if (st.best.found() && st.best.distance > max_distance) return {};
    return st.best;
  }
};

SurfaceQuery::SurfaceQuery(const TriangleMesh& mesh, Build build) : impl_(std::make_unique<Impl>()) {
  Impl& im = *impl_;
  im.positions = mesh.positions;
  im.triangles = mesh.triangles;
  const auto box = bounding_box(mesh.positions);
  im.centre = 0.5 * (box[0] + box[1]);
  im.diagonal = mesh.positions.empty() ? 0.0 : (box[1] - box[0]).norm();
  im.device = rtcNewDevice(QUADPARAM_EMBREE_CONFIG);
  if (!im.device) throw ProcessingError("Embree: cannot create a device");
  im.stream_supported = rtcGetDeviceProperty(im.device, RTC_DEVICE_PROPERTY_RAY_STREAM_SUPPORTED) != 0;
  im.scene = rtcNewScene(im.device);
  rtcSetSceneBuildQuality(im.scene, build == Build::high ? RTC_BUILD_QUALITY_HIGH : RTC_BUILD_QUALITY_LOW);
  im.refittable = build == Build::refittable;
  // The context filter serves intersect_all() only (rtcInitIntersectContext leaves it null).
  const int flags = RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION |
                    (im.refittable ? RTC_SCENE_FLAG_DYNAMIC : 0);
  rtcSetSceneFlags(im.scene, RTCSceneFlags(flags));
  RTCGeometry geom = rtcNewGeometry(im.device, RTC_GEOMETRY_TYPE_TRIANGLE);
  if (build == Build::fast) rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_LOW);
  if (build == Build::refittable) rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_REFIT);
  auto* vb = static_cast<float*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                         3 * sizeof(float), std::max<std::size_t>(1, mesh.positions.size())));
  auto* ib = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                            3 * sizeof(unsigned), std::max<std::size_t>(1, mesh.triangles.size())));
  if (!vb || !ib) {
    rtcReleaseGeometry(geom);
    throw ProcessingError("Embree: cannot allocate geometry buffers");
  }
  for (std::size_t i = 0; i < mesh.positions.size(); ++i)
    for (int k = 0; k < 3; ++k) vb[3 * i + k] = static_cast<float>(mesh.positions[i][k] - im.centre[k]);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k) ib[3 * t + k] = static_cast<unsigned>(mesh.triangles[t][k]);
  if (mesh.triangles.empty()) { // a single degenerate triangle keeps Embree happy; never reported
    vb[0] = vb[1] = vb[2] = 0;
    ib[0] = ib[1] = ib[2] = 0;
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(im.scene, geom);
  rtcReleaseGeometry(geom); // the scene holds it
  im.geometry = geom;
  rtcCommitScene(im.scene);
}

void SurfaceQuery::update_positions(std::span<const Vec3> positions) {
  Impl& im = *impl_;
  if (!im.refittable) throw std::invalid_argument("SurfaceQuery::update_positions: not built refittable");
  if (positions.size() != im.positions.size())
    throw std::invalid_argument("SurfaceQuery::update_positions: vertex count differs");
  if (positions.empty()) return;
  im.positions.assign(positions.begin(), positions.end());
  auto* vb = static_cast<float*>(rtcGetGeometryBufferData(im.geometry, RTC_BUFFER_TYPE_VERTEX, 0));
  for (std::size_t i = 0; i < positions.size(); ++i)
    for (int k = 0; k < 3; ++k) vb[3 * i + k] = static_cast<float>(positions[i][k] - im.centre[k]);
  rtcUpdateGeometryBuffer(im.geometry, RTC_BUFFER_TYPE_VERTEX, 0);
  rtcCommitGeometry(im.geometry);
  rtcCommitScene(im.scene);
}

SurfaceQuery::~SurfaceQuery() = default;
SurfaceQuery::SurfaceQuery(SurfaceQuery&&) noexcept = default;
SurfaceQuery& SurfaceQuery::operator=(SurfaceQuery&&) noexcept = default;

RayHit SurfaceQuery::intersect(const Vec3& origin, const Vec3& dir, double tnear, double tfar) const {
  if (impl_->triangles.empty()) return {};
  return impl_->cast(origin, dir, tnear, tfar);
}

void SurfaceQuery::intersect(std::span<const Ray> rays, std::span<RayHit> hits) const {
  if (impl_->triangles.empty()) {
    std::fill(hits.begin(), hits.end(), RayHit{});
    return;
  }
  if (!impl_->stream_supported) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rays.size(), 256), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i)
        hits[i] = impl_->cast(rays[i].origin, rays[i].dir, rays[i].tnear, rays[i].tfar);
    });
    return;
  }
  // Stream API in blocks of 256 neighbouring rays, flagged coherent (bake rays of one chart are
  // parallel and adjacent); every hit is refined in double precision as in the single-ray path.
  constexpr std::size_t block = 256;
  tbb::parallel_for(std::size_t(0), (rays.size() + block - 1) / block, [&](std::size_t b) {
    const std::size_t begin = b * block, end = std::min(rays.size(), begin + block);
    RTCRayHit packet[block];
    for (std::size_t i = begin; i < end; ++i) impl_->fill(packet[i - begin], rays[i]);
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    rtcIntersect1M(impl_->scene, &ctx, packet, static_cast<unsigned>(end - begin), sizeof(RTCRayHit));
    for (std::size_t i = begin; i < end; ++i) {
      const RTCRayHit& rh = packet[i - begin];
      hits[i] = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID
                    ? RayHit{}
                    : impl_->refine(static_cast<int>(rh.hit.primID), rays[i].origin, rays[i].dir);
    }
  });
}

void SurfaceQuery::intersect_all(std::span<const Ray> rays, const std::function<void(std::size_t, int)>& on_hit) const {
  if (impl_->triangles.empty()) return;
  if (rays.size() > std::numeric_limits<unsigned>::max())
    throw std::invalid_argument("SurfaceQuery::intersect_all: too many rays in one call");
  constexpr std::size_t block = 256;
  tbb::parallel_for(std::size_t(0), (rays.size() + block - 1) / block, [&](std::size_t b) {
    const std::size_t begin = b * block, end = std::min(rays.size(), begin + block);
    CollectContext cc;
    rtcInitIntersectContext(&cc.ctx);
    cc.ctx.filter = collect_filter;
    cc.on_hit = &on_hit;
    for (std::size_t i = begin; i < end; ++i) {
      RTCRayHit rh;
      if (!impl_->fill(rh, rays[i])) continue;
      rh.ray.id = static_cast<unsigned>(i);
      rtcIntersect1(impl_->scene, &cc.ctx, &rh);
    }
  });
}

ClosestPoint SurfaceQuery::closest_point(const Vec3& p, double max_distance) const {
  return impl_->closest(p, max_distance, nullptr);
}

double SurfaceQuery::mean_closest_point_visits(std::span<const Vec3> points) const {
  if (points.empty()) return 0;
  std::vector<long long> visits(points.size(), 0);
  tbb::parallel_for(std::size_t(0), points.size(), [&](std::size_t i) {
    impl_->closest(points[i], std::numeric_limits<double>::infinity(), &visits[i]);
  });
  long long total = 0;
  for (long long v : visits) total += v;
  return static_cast<double>(total) / static_cast<double>(points.size());
}

ClosestPoint SurfaceQuery::closest_point_near(const Vec3& p, double searched) const {
  if (impl_->diagonal > 0 && std::isfinite(impl_->diagonal))
    for (const double bound : {0.0002, 0.002, 0.02}) {
      if (!(bound * impl_->diagonal > searched)) continue;
      const ClosestPoint c = closest_point(p, bound * impl_->diagonal);
      if (c.found()) return c;
    }
  return closest_point(p);
}

} // namespace quadparam
