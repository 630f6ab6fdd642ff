#include "nav/distance_transform.h"

#include <algorithm>
#include <limits>

#include "nav/demand.h"

namespace rover::nav {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();

// 1-D squared distance transform of f (length n) into d, with scratch v (n) and z (n + 1).
void Transform1d(const float* f, int n, float* d, int* v, float* z) {
  int k = 0;
  z[0] = -kInf;
  z[1] = kInf;
  // the first finite sample starts the envelope; infinite samples never enter it
  int first = 0;
  while (first < n && f[first] == kInf) ++first;
  if (first == n) {
    for (int q = 0; q < n; ++q) d[q] = kInf;
    return;
  }
  v[0] = first;
  const auto intersect = [f](int q, int p) {
    return ((f[q] + static_cast<float>(q) * q) - (f[p] + static_cast<float>(p) * p)) /
           (2.0f * (q - p));
  };
  for (int q = first + 1; q < n; ++q) {
    if (f[q] == kInf) continue;
    // pop parabolas hidden by the new one; z[0] = -inf stops the loop at k = 0
    float s = intersect(q, v[k]);
    while (s <= z[k]) {
      --k;
      s = intersect(q, v[k]);
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const float dq = static_cast<float>(q - v[k]);
    d[q] = dq * dq + f[v[k]];
  }
}

}  // namespace

std::vector<float> SquaredDistanceTransform(const std::vector<bool>& is_source, int size_x,
                                            int size_y) {
  ROVER_DEMAND(static_cast<int>(is_source.size()) == size_x * size_y);
  std::vector<float> out(is_source.size(), kInf);
  if (size_x == 0 || size_y == 0) return out;
  const int n_max = std::max(size_x, size_y);
  std::vector<float> f(n_max), d(n_max), z(n_max + 1);
  std::vector<int> v(n_max);
  // columns first: distance along y to a source in the same column
  for (int ix = 0; ix < size_x; ++ix) {
    for (int iy = 0; iy < size_y; ++iy) f[iy] = is_source[iy * size_x + ix] ? 0.0f : kInf;
    Transform1d(f.data(), size_y, d.data(), v.data(), z.data());
    for (int iy = 0; iy < size_y; ++iy) out[iy * size_x + ix] = d[iy];
  }
  // then rows over the column result
  for (int iy = 0; iy < size_y; ++iy) {
    float* row = &out[iy * size_x];
    for (int ix = 0; ix < size_x; ++ix) f[ix] = row[ix];
    Transform1d(f.data(), size_x, d.data(), v.data(), z.data());
    for (int ix = 0; ix < size_x; ++ix) row[ix] = d[ix];
  }
  return out;
}

}  // namespace rover::nav
