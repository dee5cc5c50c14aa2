#pragma once
// Union-find over int ids in a parent vector (parent[i] = i at the start), shared by the library's
// stages (not installed). Roots are the smallest id of their set, so the result does not depend
// on the order of the unions: deterministic at any thread count.
#include <algorithm>
#include <vector>

namespace quadparam::internal {

// Root of x's set, halving the path on the way.
inline int find_root(std::vector<int>& parent, int x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

// Joins the sets of a and b under the smaller root.
inline void unite(std::vector<int>& parent, int a, int b) {
  a = find_root(parent, a);
  b = find_root(parent, b);
  if (a != b) parent[std::max(a, b)] = std::min(a, b);
}

} // namespace quadparam::internal
