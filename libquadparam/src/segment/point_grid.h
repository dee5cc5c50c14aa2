#pragma once
// Private: a uniform grid over a point set for exact nearest-neighbour queries (ties -> lowest
// index), used instead of the O(F x K) scans of Alg. 1 / Alg. 2 as written (§6 "uniform grid").
#include "quadparam/mesh/types.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>
#include <vector>

namespace quadparam::internal {

class PointGrid {
public:
  PointGrid() = default;
  //! target_per_cell: average points per occupied cell along a surface.
  explicit PointGrid(std::span<const Vec3> points, double target_per_cell = 2.0) { build(points, target_per_cell); }

  void build(std::span<const Vec3> points, double target_per_cell = 2.0) {
    points_.assign(points.begin(), points.end());
    const int n = static_cast<int>(points_.size());
    lo_ = Vec3::Constant(std::numeric_limits<double>::max());
    Vec3 hi = Vec3::Constant(-std::numeric_limits<double>::max());
    for (const Vec3& p : points_) {
      lo_ = lo_.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    if (n == 0) {
      lo_.setZero();
      hi.setZero();
    }
    const Vec3 ext = (hi - lo_).cwiseMax(Vec3::Constant(1e-300));
    // Points usually lie on a surface: size cells for ~target_per_cell points per cell on a 2D sheet.
    const double area_guess = std::max({ext.x() * ext.y(), ext.y() * ext.z(), ext.x() * ext.z(), 1e-300});
    double cell = std::sqrt(area_guess * target_per_cell / std::max(n, 1));
    const double max_ext = ext.maxCoeff();
    if (!(cell > 0) || !std::isfinite(cell)) cell = max_ext > 0 ? max_ext : 1.0;
    cell = std::max(cell, max_ext / 256.0);
    if (!(cell > 0)) cell = 1.0;
    inv_cell_ = 1.0 / cell;
    cell_ = cell;
    for (int k = 0; k < 3; ++k) dims_[k] = std::clamp(static_cast<int>(ext[k] * inv_cell_) + 1, 1, 256);
    const std::size_t n_cells = static_cast<std::size_t>(dims_[0]) * dims_[1] * dims_[2];
    offsets_.assign(n_cells + 1, 0);
    std::vector<int> cell_of(n);
    for (int i = 0; i < n; ++i) {
      cell_of[i] = cell_index(coords(points_[i]));
      ++offsets_[cell_of[i] + 1];
    }
    for (std::size_t c = 0; c < n_cells; ++c) offsets_[c + 1] += offsets_[c];
    items_.resize(n);
    std::vector<int> fill(offsets_.begin(), offsets_.end() - 1);
    for (int i = 0; i < n; ++i) items_[fill[cell_of[i]]++] = i; // ascending index inside each cell
  }

  bool empty() const { return points_.empty(); }
  int size() const { return static_cast<int>(points_.size()); }

  //! Nearest point index and squared distance; -1 if empty.
  //! hint: a candidate index (e.g. the previous answer) that bounds the search; -1 = none.
  int nearest(const Vec3& q, double* dist2 = nullptr, int hint = -1) const {
    if (points_.empty()) return -1;
    const std::array<int, 3> c = coords(q);
    int best = -1;
    double best_d2 = std::numeric_limits<double>::infinity();
    if (hint >= 0 && hint < static_cast<int>(points_.size())) {
      best = hint;
      best_d2 = (points_[hint] - q).squaredNorm();
    }
    const int max_r = std::max({dims_[0], dims_[1], dims_[2]});
    // Distance from q to the outside of the cube of cells at Chebyshev radius r around c.
    for (int r = 0; r <= max_r; ++r) {
      scan_shell(c, r, q, best, best_d2);
      if (best >= 0) {
        const double reach = shell_reach(q, c, r);
        if (best_d2 <= reach * reach) break;
      }
    }
    if (dist2) *dist2 = best_d2;
    return best;
  }

  const std::vector<Vec3>& points() const { return points_; }

private:
  std::array<int, 3> coords(const Vec3& p) const {
    std::array<int, 3> c{};
    for (int k = 0; k < 3; ++k)
      c[k] = std::clamp(static_cast<int>(std::floor((p[k] - lo_[k]) * inv_cell_)), 0, dims_[k] - 1);
    return c;
  }
  int cell_index(const std::array<int, 3>& c) const { return (c[2] * dims_[1] + c[1]) * dims_[0] + c[0]; }

  // Smallest distance from q to any cell outside the shell of radius r (exact lower bound).
  double shell_reach(const Vec3& q, const std::array<int, 3>& c, int r) const {
    double reach = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k) {
      const double lo_face = lo_[k] + (c[k] - r) * cell_;
      const double hi_face = lo_[k] + (c[k] + r + 1) * cell_;
      if (c[k] - r > 0) reach = std::min(reach, q[k] - lo_face);
      if (c[k] + r + 1 < dims_[k]) reach = std::min(reach, hi_face - q[k]);
    }
    return std::max(reach, 0.0);
  }

  void visit_cell(int x, int y, int z, const Vec3& q, int& best, double& best_d2) const {
    const int ci = (z * dims_[1] + y) * dims_[0] + x;
    for (int k = offsets_[ci]; k < offsets_[ci + 1]; ++k) {
      const int i = items_[k];
      const double d2 = (points_[i] - q).squaredNorm();
      if (d2 < best_d2 || (d2 == best_d2 && i < best)) {
        best_d2 = d2;
        best = i;
      }
    }
  }

  void scan_shell(const std::array<int, 3>& c, int r, const Vec3& q, int& best, double& best_d2) const {
    const int x0 = c[0] - r, x1 = c[0] + r, y0 = c[1] - r, y1 = c[1] + r, z0 = c[2] - r, z1 = c[2] + r;
    for (int z = std::max(z0, 0); z <= std::min(z1, dims_[2] - 1); ++z)
      for (int y = std::max(y0, 0); y <= std::min(y1, dims_[1] - 1); ++y) {
        const bool edge_yz = (z == z0 || z == z1 || y == y0 || y == y1);
        if (edge_yz) {
          for (int x = std::max(x0, 0); x <= std::min(x1, dims_[0] - 1); ++x) visit_cell(x, y, z, q, best, best_d2);
        } else {
          if (x0 >= 0) visit_cell(x0, y, z, q, best, best_d2);
          if (x1 < dims_[0] && x1 != x0) visit_cell(x1, y, z, q, best, best_d2);
        }
      }
  }

  std::vector<Vec3> points_;
  std::vector<int> offsets_;
  std::vector<int> items_;
  Vec3 lo_ = Vec3::Zero();
  double inv_cell_ = 1, cell_ = 1;
  std::array<int, 3> dims_{1, 1, 1};
};

} // namespace quadparam::internal
