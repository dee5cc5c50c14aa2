// The finest level as a least-squares fit of the input (§4.2 step 7, refined; see offset_balance.h).
// Boier-Martin, Rushmeier & Jin, SGP 2004, place the finest level's vertices on the scan; a flat
// face between vertices on a curved surface then lies inside it where the surface is convex and
// outside where it is concave, by about h^2 / 8R for an edge h at curvature radius R. Moving each
// vertex by the mean signed distance under its hat function centres that error: the volume, the RMS
// and, where the chords decide it, the largest distance come closer to the input's.
#include "hierarchy/offset_balance.h"

#include "hierarchy/diagonals.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

namespace quadparam::hierarchy_detail {

namespace {

// A measured point of the level: its offset from the input and the input triangle it is nearest.
struct Sample {
  Vec3 d = Vec3::Zero(); // sample - closest input point
  int triangle = -1;     // -1: no input point within the radius
};

// Index of the edge (a, b) in adj's neighbour lists: the entry of max(a, b) in min(a, b)'s list.
int edge_index(const PolyAdjacency& adj, int a, int b) {
  if (a > b) std::swap(a, b);
  const auto first = adj.neighbours.begin() + adj.neighbour_offsets[a];
  const auto last = adj.neighbours.begin() + adj.neighbour_offsets[a + 1];
  const auto it = std::lower_bound(first, last, b);
  return it != last && *it == b ? static_cast<int>(it - adj.neighbours.begin()) : -1;
}

// Puts back the moved vertices (p against m.positions) of every face that the moves fold (more fan
// triangles against the input than before[f]), until no face does; counts them in undone.
void undo_new_folds(const internal::FlipJudge& judge, const PolyMesh& m, const PolyAdjacency& adj,
                    const std::vector<int>& given, std::vector<Vec3>& p, int& undone) {
  const int nf = m.n_faces();
  const double min_area = internal::degenerate_area(m.positions);
  std::vector<int> measured;
  if (static_cast<int>(given.size()) != nf) {
    measured.assign(nf, 0);
    tbb::parallel_for(tbb::blocked_range<int>(0, nf, 512), [&](const tbb::blocked_range<int>& r) {
      for (int f = r.begin(); f != r.end(); ++f) measured[f] = best_fan_against(judge, m, m.positions, f, min_area);
    });
  }
  const std::vector<int>& before = measured.empty() ? given : measured;
  // faces around a vertex put back are judged again, until none folds more than before
  std::vector<char> check(nf, 1);
  for (bool again = true; again;) {
    std::vector<char> worse(nf, 0);
    tbb::parallel_for(tbb::blocked_range<int>(0, nf, 512), [&](const tbb::blocked_range<int>& r) {
      for (int f = r.begin(); f != r.end(); ++f)
        if (check[f]) worse[f] = best_fan_against(judge, m, p, f, min_area) > before[f];
    });
    std::fill(check.begin(), check.end(), 0);
    again = false;
    for (int f = 0; f < nf; ++f)
      if (worse[f])
        for (int v : m.face(f))
          if (p[v] != m.positions[v]) {
            p[v] = m.positions[v];
            ++undone;
            for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) check[adj.faces[k]] = 1;
            again = true;
          }
  }
}

} // namespace

OffsetBalance balance_offsets(const SurfaceQuery& surface, const std::vector<Vec3>& input_face_normals,
                              const internal::FlipJudge& judge, const PolyMesh& m, const PolyAdjacency& adj,
                              const std::function<bool(int)>& movable, int passes, double max_step,
                              const std::vector<int>& against_before) {
  OffsetBalance out;
  const int nv = m.n_vertices(), nf = m.n_faces();
  if (passes <= 0 || nv == 0) return out;
  std::vector<char> is_free(nv, 0);
  for (int v = 0; v < nv; ++v) is_free[v] = movable(v) ? 1 : 0;
  std::vector<Vec3> p = m.positions;
  const auto query = [&](const Vec3& s, double radius) {
    Sample r;
    const ClosestPoint c = surface.closest_point(s, radius);
    if (c.found()) {
      r.d = s - c.point;
      r.triangle = c.triangle;
    }
    return r;
  };
  std::vector<Sample> at_vertex(nv), at_edge(adj.neighbours.size()), at_centre(nf);
  std::vector<double> offset(nv, 0.0);
  for (int pass = 0; pass < passes; ++pass) {
    const std::vector<Vec3> areas = face_vector_areas(m, p);
    std::vector<Vec3> normal(nv, Vec3::Zero());
    std::vector<double> mean_edge(nv, 0.0);
    tbb::parallel_for(tbb::blocked_range<int>(0, nv, 1024), [&](const tbb::blocked_range<int>& r) {
      for (int v = r.begin(); v != r.end(); ++v) {
        const Vec3 n = vertex_area_normal(adj, areas, v);
        const double nn = n.norm();
        if (nn > 0) normal[v] = n / nn;
        double sum = 0, longest = 0;
        const int b = adj.neighbour_offsets[v], e = adj.neighbour_offsets[v + 1];
        for (int k = b; k < e; ++k) {
          const double len = (p[adj.neighbours[k]] - p[v]).norm();
          sum += len;
          longest = std::max(longest, len);
          const int u = adj.neighbours[k];
          if (v < u) at_edge[k] = query(0.5 * (p[v] + p[u]), len);
        }
        mean_edge[v] = e > b ? sum / (e - b) : 0.0;
        at_vertex[v] = is_free[v] ? query(p[v], longest) : Sample{};
      }
    });
    tbb::parallel_for(tbb::blocked_range<int>(0, nf, 1024), [&](const tbb::blocked_range<int>& r) {
      for (int f = r.begin(); f != r.end(); ++f) {
        const auto fv = m.face(f);
        Vec3 c = Vec3::Zero();
        double longest = 0;
        for (std::size_t i = 0; i < fv.size(); ++i) {
          c += p[fv[i]];
          longest = std::max(longest, (p[fv[(i + 1) % fv.size()]] - p[fv[i]]).norm());
        }
        at_centre[f] = query(c / static_cast<double>(fv.size()), longest);
      }
    });
    std::vector<long long> measured(nv, 0), skipped(nv, 0);
    tbb::parallel_for(tbb::blocked_range<int>(0, nv, 1024), [&](const tbb::blocked_range<int>& r) {
      for (int v = r.begin(); v != r.end(); ++v) {
        offset[v] = 0;
        if (!is_free[v] || normal[v].squaredNorm() == 0) continue;
        const Vec3& n = normal[v];
        double num = 0, den = 0, full = 0;
        const auto add = [&](const Sample& s, double w) {
          full += w;
          ++measured[v];
          if (s.triangle < 0 || input_face_normals[s.triangle].dot(n) <= 0) {
            ++skipped[v];
            return;
          }
          num += w * s.d.dot(n);
          den += w;
        };
        for (int k = adj.face_offsets[v]; k < adj.face_offsets[v + 1]; ++k) {
          const int f = adj.faces[k];
          const auto fv = m.face(f);
          const int sz = static_cast<int>(fv.size());
          int i = 0;
          while (i < sz && fv[i] != v) ++i;
          if (i == sz) continue;
          // Simpson's rule on the bilinear patch: corner 1, edge midpoints 4, centre 16 (of 36);
          // the hat function of corner v is 1, 1/2 and 1/4 there
          const double a = areas[f].norm() / 9.0;
          add(at_vertex[v], a);
          for (int u : {fv[(i + 1) % sz], fv[(i + sz - 1) % sz]}) {
            const int e = edge_index(adj, v, u);
            if (e >= 0) add(at_edge[e], 2 * a);
          }
          add(at_centre[f], 4 * a);
        }
        // the vertex's own place and most of its area measured: else its error is not known
        if (at_vertex[v].triangle < 0 || !(den >= 0.5 * full) || den <= 0) continue;
        const double limit = max_step * mean_edge[v];
        offset[v] = std::clamp(-num / den, -limit, limit);
      }
    });
    for (int v = 0; v < nv; ++v) {
      out.samples += measured[v];
      out.samples_skipped += skipped[v];
      if (offset[v] != 0) {
        p[v] += offset[v] * normal[v];
        if (mean_edge[v] > 0) out.max_offset = std::max(out.max_offset, std::abs(offset[v]) / mean_edge[v]);
      }
    }
  }
  undo_new_folds(judge, m, adj, against_before, p, out.undone);
  for (int v = 0; v < nv; ++v)
    if (p[v] != m.positions[v]) {
      out.vertices.push_back(v);
      out.positions.push_back(p[v]);
    }
  return out;
}

} // namespace quadparam::hierarchy_detail
