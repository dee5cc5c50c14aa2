// Rectangle packing for the atlas (seed §6: "pack the near-square charts into an atlas"): a MaxRects
// packer (Jylanki, "A Thousand Ways to Pack the Bin", 2010: best short side fit, free-rectangle
// splitting and pruning, 90-degree rotation per rectangle), with stb_rect_pack's skyline best-fit
// packer (every rectangle landscape, then portrait) as a second attempt. The only file that includes
// stb_rect_pack.
#include "quadparam/export/pack.h"

#define STB_RECT_PACK_IMPLEMENTATION
#define STBRP_STATIC
#include <stb/stb_rect_pack.h>

#include <algorithm>
#include <stdexcept>

namespace quadparam {

namespace {

// One packing attempt with a fixed orientation per rectangle.
bool pack_oriented(std::span<const PackRect> rects, int width, int height, bool landscape,
                   bool allow_rotation, PackResult& result) {
  std::vector<stbrp_rect> r(rects.size());
  std::vector<char> turned(rects.size(), 0);
  for (std::size_t i = 0; i < rects.size(); ++i) {
    int w = rects[i].width, h = rects[i].height;
    if (allow_rotation && (landscape ? h > w : w > h)) {
      std::swap(w, h);
      turned[i] = 1;
    }
    r[i].id = static_cast<int>(i);
    r[i].w = w;
    r[i].h = h;
    r[i].x = r[i].y = 0;
    r[i].was_packed = 0;
  }
  std::vector<stbrp_node> nodes(static_cast<std::size_t>(width) + 2);
  stbrp_context ctx;
  stbrp_init_target(&ctx, width, height, nodes.data(), static_cast<int>(nodes.size()));
  stbrp_setup_heuristic(&ctx, STBRP_HEURISTIC_Skyline_BF_sortHeight);
  const int ok = stbrp_pack_rects(&ctx, r.data(), static_cast<int>(r.size()));
  if (!ok) return false;
  result.placements.assign(rects.size(), {});
  result.used_width = result.used_height = 0;
  for (const stbrp_rect& q : r) {
    PackPlacement& p = result.placements[static_cast<std::size_t>(q.id)];
    p.x = q.x;
    p.y = q.y;
    p.rotated = turned[static_cast<std::size_t>(q.id)] != 0;
    result.used_width = std::max(result.used_width, q.x + q.w);
    result.used_height = std::max(result.used_height, q.y + q.h);
  }
  result.success = true;
  return true;
}

struct FreeRect {
  int x, y, w, h;
};

bool contains(const FreeRect& a, const FreeRect& b) { // a contains b
  return b.x >= a.x && b.y >= a.y && b.x + b.w <= a.x + a.w && b.y + b.h <= a.y + a.h;
}

bool pack_maxrects(std::span<const PackRect> rects, int width, int height, bool allow_rotation, PackResult& result) {
  std::vector<int> order(rects.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    const int ma = std::max(rects[a].width, rects[a].height), mb = std::max(rects[b].width, rects[b].height);
    if (ma != mb) return ma > mb;
    const int na = std::min(rects[a].width, rects[a].height), nb = std::min(rects[b].width, rects[b].height);
    if (na != nb) return na > nb;
    return a < b;
  });
  std::vector<FreeRect> free{{0, 0, width, height}}, fresh, kept;
  result.placements.assign(rects.size(), {});
  result.used_width = result.used_height = 0;
  for (int id : order) {
    long long best_short = -1, best_long = -1;
    int bx = 0, by = 0, bw = 0, bh = 0;
    bool brot = false;
    for (const FreeRect& f : free)
      for (int rot = 0; rot < (allow_rotation ? 2 : 1); ++rot) {
        const int w = rot ? rects[id].height : rects[id].width, h = rot ? rects[id].width : rects[id].height;
        if (w > f.w || h > f.h) continue;
        const long long sh = std::min(f.w - w, f.h - h), lo = std::max(f.w - w, f.h - h);
        const bool better = best_short < 0 || sh < best_short || (sh == best_short && lo < best_long) ||
                            (sh == best_short && lo == best_long && (f.y < by || (f.y == by && f.x < bx)));
        if (better) {
          best_short = sh;
          best_long = lo;
          bx = f.x; by = f.y; bw = w; bh = h;
          brot = rot != 0;
        }
      }
    if (best_short < 0) return false;
    result.placements[id] = {bx, by, brot};
    result.used_width = std::max(result.used_width, bx + bw);
    result.used_height = std::max(result.used_height, by + bh);
    // Split every free rectangle the placed one intersects.
    const FreeRect p{bx, by, bw, bh};
    fresh.clear();
    kept.clear();
    for (const FreeRect& f : free) {
      if (p.x >= f.x + f.w || p.x + p.w <= f.x || p.y >= f.y + f.h || p.y + p.h <= f.y) {
        kept.push_back(f);
        continue;
      }
      if (p.x > f.x) fresh.push_back({f.x, f.y, p.x - f.x, f.h});
      if (p.x + p.w < f.x + f.w) fresh.push_back({p.x + p.w, f.y, f.x + f.w - (p.x + p.w), f.h});
      if (p.y > f.y) fresh.push_back({f.x, f.y, f.w, p.y - f.y});
      if (p.y + p.h < f.y + f.h) fresh.push_back({f.x, p.y + p.h, f.w, f.y + f.h - (p.y + p.h)});
    }
    // Prune: drop new rectangles inside others, and old ones inside new ones.
    std::vector<char> drop_fresh(fresh.size(), 0);
    for (std::size_t i = 0; i < fresh.size(); ++i) {
      for (std::size_t j = 0; j < fresh.size() && !drop_fresh[i]; ++j)
        if (i != j && !drop_fresh[j] && contains(fresh[j], fresh[i]) && (!contains(fresh[i], fresh[j]) || j < i))
          drop_fresh[i] = 1;
      for (std::size_t j = 0; j < kept.size() && !drop_fresh[i]; ++j)
        if (contains(kept[j], fresh[i])) drop_fresh[i] = 1;
    }
    free.clear();
    for (const FreeRect& k : kept) {
      bool inside = false;
      for (std::size_t i = 0; i < fresh.size() && !inside; ++i)
        if (!drop_fresh[i] && contains(fresh[i], k)) inside = true;
      if (!inside) free.push_back(k);
    }
    for (std::size_t i = 0; i < fresh.size(); ++i)
      if (!drop_fresh[i]) free.push_back(fresh[i]);
  }
  result.success = true;
  return true;
}

} // namespace

PackResult pack_rectangles(std::span<const PackRect> rects, int width, int height, const PackOptions& options) {
  if (width <= 0 || height <= 0) throw std::invalid_argument("pack_rectangles: bin size must be positive");
  for (const PackRect& r : rects)
    if (r.width <= 0 || r.height <= 0) throw std::invalid_argument("pack_rectangles: rectangle size must be positive");
  PackResult result;
  if (rects.empty()) {
    result.success = true;
    return result;
  }
  if (pack_maxrects(rects, width, height, options.allow_rotation, result)) return result;
  if (pack_oriented(rects, width, height, true, options.allow_rotation, result)) return result;
  if (options.allow_rotation && pack_oriented(rects, width, height, false, true, result)) return result;
  result = PackResult{};
  return result;
}

} // namespace quadparam
