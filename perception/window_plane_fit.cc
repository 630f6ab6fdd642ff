#include "perception/window_plane_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "nav/demand.h"

namespace rover::perception {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

// moments of the valid cells, summed over a rectangle
struct Moments {
  double n{0}, i{0}, j{0}, ii{0}, ij{0}, jj{0}, z{0}, iz{0}, jz{0}, zz{0};
  Moments& operator+=(const Moments& o) {
    n += o.n, i += o.i, j += o.j, ii += o.ii, ij += o.ij, jj += o.jj;
    z += o.z, iz += o.iz, jz += o.jz, zz += o.zz;
    return *this;
  }
  Moments& operator-=(const Moments& o) {
    n -= o.n, i -= o.i, j -= o.j, ii -= o.ii, ij -= o.ij, jj -= o.jj;
    z -= o.z, iz -= o.iz, jz -= o.jz, zz -= o.zz;
    return *this;
  }
};

}  // namespace

double SlopeRad(double gx, double gy) { return std::atan(std::hypot(gx, gy)); }

WindowPlaneFit FitWindowPlanes(const std::vector<float>& height_m, int size_x, int size_y,
                               double resolution_m, int radius_cells, int min_points) {
  ROVER_DEMAND(size_x >= 0 && size_y >= 0);
  ROVER_DEMAND(height_m.size() == static_cast<std::size_t>(size_x) * size_y);
  ROVER_DEMAND(resolution_m > 0.0 && radius_cells >= 1);
  const int n_cells = size_x * size_y;
  WindowPlaneFit fit;
  fit.size_x = size_x;
  fit.size_y = size_y;
  fit.count.assign(n_cells, 0);
  fit.z0_m.assign(n_cells, kNaN);
  fit.gx.assign(n_cells, kNaN);
  fit.gy.assign(n_cells, kNaN);
  fit.rms_m.assign(n_cells, kNaN);
  fit.stddev_m.assign(n_cells, kNaN);
  if (n_cells == 0) return fit;

  // heights relative to their mean keep the second moments well conditioned
  double z_sum = 0.0;
  int z_count = 0;
  for (float z : height_m) {
    if (std::isfinite(z)) z_sum += z, ++z_count;
  }
  if (z_count == 0) return fit;
  const double z_ref = z_sum / z_count;

  // summed-area table: S(ix, iy) = moments over [0, ix) × [0, iy)
  const int sx = size_x + 1;
  std::vector<Moments> table(static_cast<std::size_t>(sx) * (size_y + 1));
  for (int iy = 0; iy < size_y; ++iy) {
    Moments row;
    for (int ix = 0; ix < size_x; ++ix) {
      const float h = height_m[iy * size_x + ix];
      if (std::isfinite(h)) {
        const double z = h - z_ref;
        row.n += 1, row.i += ix, row.j += iy;
        row.ii += double(ix) * ix, row.ij += double(ix) * iy, row.jj += double(iy) * iy;
        row.z += z, row.iz += ix * z, row.jz += iy * z, row.zz += z * z;
      }
      Moments& cell = table[(iy + 1) * sx + ix + 1];
      cell = table[iy * sx + ix + 1];
      cell += row;
    }
  }

  const int min_n = std::max(3, min_points);
  for (int iy = 0; iy < size_y; ++iy) {
    const int y0 = std::max(0, iy - radius_cells), y1 = std::min(size_y, iy + radius_cells + 1);
    for (int ix = 0; ix < size_x; ++ix) {
      const int x0 = std::max(0, ix - radius_cells), x1 = std::min(size_x, ix + radius_cells + 1);
      Moments m = table[y1 * sx + x1];
      m -= table[y0 * sx + x1];
      m -= table[y1 * sx + x0];
      m += table[y0 * sx + x0];
      const int index = iy * size_x + ix;
      const int n = static_cast<int>(std::lround(m.n));
      fit.count[index] = n;
      if (n >= 2) {
        const double mean = m.z / m.n;
        fit.stddev_m[index] =
            static_cast<float>(std::sqrt(std::max(0.0, m.zz / m.n - mean * mean)));
      }
      if (n < min_n) continue;

      // centred moments: u = i − mean_i, v = j − mean_j, w = z − mean_z
      const double mi = m.i / m.n, mj = m.j / m.n, mz = m.z / m.n;
      const double suu = m.ii - m.n * mi * mi, suv = m.ij - m.n * mi * mj;
      const double svv = m.jj - m.n * mj * mj;
      const double suw = m.iz - m.n * mi * mz, svw = m.jz - m.n * mj * mz;
      const double sww = m.zz - m.n * mz * mz;
      const double det = suu * svv - suv * suv;
      // collinear cells (a single row or column) leave the plane undetermined
      if (det <= 1e-9 * std::max(1.0, suu * svv)) continue;
      const double b = (svv * suw - suv * svw) / det;  // dz per cell along x
      const double c = (suu * svw - suv * suw) / det;  // dz per cell along y
      const double sse = std::max(0.0, sww - b * suw - c * svw);
      fit.gx[index] = static_cast<float>(b / resolution_m);
      fit.gy[index] = static_cast<float>(c / resolution_m);
      fit.z0_m[index] = static_cast<float>(z_ref + mz + b * (ix - mi) + c * (iy - mj));
      fit.rms_m[index] = static_cast<float>(std::sqrt(sse / m.n));
    }
  }
  return fit;
}

}  // namespace rover::perception
