#include "perception/obstacle_grid.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <thread>

#include "nav/demand.h"
#include "nav/validate.h"

namespace rover::perception {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

struct Sample {
  double x, y, z;
};

// z = a + b·x + c·y by least squares; false when degenerate
bool FitPlane(const std::vector<Sample>& s, const std::vector<char>& use, Eigen::Vector3d* abc) {
  // the normal equations' sums, the six distinct ones of the symmetric AᵀA as scalars (the
  // same products summed in the same order as the outer products would be)
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, sz = 0, sxz = 0, syz = 0;
  int n = 0;
  for (std::size_t k = 0; k < s.size(); ++k) {
    if (!use[k]) continue;
    const double x = s[k].x, y = s[k].y, z = s[k].z;
    sx += x;
    sy += y;
    sxx += x * x;
    sxy += x * y;
    syy += y * y;
    sz += z;
    sxz += x * z;
    syz += y * z;
    ++n;
  }
  if (n < 3) return false;
  Eigen::Matrix3d ata;
  ata << double(n), sx, sy, sx, sxx, sxy, sy, sxy, syy;
  const Eigen::Vector3d atz(sz, sxz, syz);
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(ata);
  if (ldlt.info() != Eigen::Success || std::abs(ldlt.vectorD().minCoeff()) < 1e-9) return false;
  *abc = ldlt.solve(atz);
  return abc->allFinite();
}

double Median(std::vector<double>* v) {
  const auto mid = v->begin() + v->size() / 2;
  std::nth_element(v->begin(), mid, v->end());
  return *mid;
}

}  // namespace

void ObstacleMapParams::Validate() const {
  nav::CheckRange("resolution_m", resolution_m, 0.05, 5.0);
  nav::CheckRange("size_m", size_m, 1.0, 200.0);
  nav::CheckRange("octree_resolution_m", octree_resolution_m, 0.01, resolution_m);
  const double ratio = resolution_m / octree_resolution_m;
  nav::CheckThat(std::abs(ratio - std::round(ratio)) < 1e-6, "octree_resolution_m",
                 "must divide resolution_m (got " + std::to_string(octree_resolution_m) + " and " +
                     std::to_string(resolution_m) + ")");
  nav::CheckRange("min_range_m", min_range_m, 0.0, 1000.0);
  nav::CheckRange("max_range_m", max_range_m, 0.0, 1000.0);
  nav::CheckThat(min_range_m < max_range_m, "min_range_m", "must be < max_range_m");
  nav::CheckRange("hazard_height_m", hazard_height_m, 1e-3, 10.0);
  nav::CheckRange("hazard_depth_m", hazard_depth_m, 1e-3, 10.0);
  nav::CheckRange("body_clearance_m", body_clearance_m, 1e-3, 10.0);
  nav::CheckThat(body_clearance_m > hazard_height_m, "body_clearance_m",
                 "must be > hazard_height_m (got " + std::to_string(body_clearance_m) + " and " +
                     std::to_string(hazard_height_m) + ")");
  nav::CheckRange("step_occupancy", step_occupancy, 1, 99);
  nav::CheckRange("ground_window_m", ground_window_m, resolution_m, 100.0);
  nav::CheckRange("ground_inlier_min_m", ground_inlier_min_m, 1e-4, 10.0);
  nav::CheckRange("min_hazard_columns", min_hazard_columns, 1, 10000);
  nav::CheckRange("clear_band_m", clear_band_m, 0.0, 5.0);
  nav::CheckRange("height_span_m", height_span_m, 0.1, 1000.0);
  nav::CheckRange("keep_radius_m", keep_radius_m, 0.5 * size_m, 1e5);
  nav::CheckRange("threads", threads, 1, 16);
  nav::CheckRange("flank_height_m", flank_height_m, 0.0, hazard_height_m);
}

int ObstacleMapParams::cells() const {
  return static_cast<int>(std::lround(size_m / resolution_m));
}

int ObstacleMapParams::fine_per_cell() const {
  return static_cast<int>(std::lround(resolution_m / octree_resolution_m));
}

nav::GridMap MakeObstacleGrid(const Eigen::Vector2d& p_WR, const ObstacleMapParams& params) {
  const int n = params.cells();
  const double res = params.resolution_m;
  const Eigen::Vector2d center = p_WR.allFinite() ? p_WR : Eigen::Vector2d::Zero();
  const Eigen::Vector2d origin((std::floor(center.x() / res) - n / 2) * res,
                               (std::floor(center.y() / res) - n / 2) * res);
  return nav::GridMap(origin, res, n, n);
}

void ExtractObstacles(const std::vector<float>& surface_m, const std::vector<float>& bottom_m,
                      int fine, const ObstacleMapParams& params, nav::GridMap* grid) {
  ROVER_DEMAND(grid != nullptr && fine >= 1);
  const int nx = grid->size_x(), ny = grid->size_y();
  const int fx_size = nx * fine;
  ROVER_DEMAND(surface_m.size() == static_cast<std::size_t>(fx_size) * ny * fine);
  ROVER_DEMAND(bottom_m.size() == surface_m.size());
  const double res = grid->resolution_m();
  grid->AddLayer("occupancy", nav::kUnknownCost);
  grid->AddLayer("ground_m", kNaN);
  grid->AddLayer("rise_m", kNaN);
  grid->AddLayer("sink_m", kNaN);
  auto& occupancy = grid->layer("occupancy");
  auto& ground = grid->layer("ground_m");
  auto& rise = grid->layer("rise_m");
  auto& sink = grid->layer("sink_m");

  // 1. median surface height per output cell
  std::vector<float> median(static_cast<std::size_t>(nx) * ny, kNaN);
  std::vector<double> column;
  for (int cy = 0; cy < ny; ++cy) {
    for (int cx = 0; cx < nx; ++cx) {
      column.clear();
      for (int fy = cy * fine; fy < (cy + 1) * fine; ++fy)
        for (int fx = cx * fine; fx < (cx + 1) * fine; ++fx)
          if (const float z = surface_m[fy * fx_size + fx]; std::isfinite(z)) column.push_back(z);
      if (!column.empty()) median[cy * nx + cx] = static_cast<float>(Median(&column));
    }
  }

  // 2. robust local ground plane per observed cell, in cell units about the cell; 3. the rise
  // and sink of its fine columns against it. Cells are independent: rows are shared out
  const int radius = std::max(1, static_cast<int>(std::lround(0.5 * params.ground_window_m / res)));
  const auto rows = [&](int cy_begin, int cy_end) {
    std::vector<Sample> samples;
    std::vector<char> use;
    std::vector<double> abs_residual, sorted;
    for (int cy = cy_begin; cy < cy_end; ++cy) {
      for (int cx = 0; cx < nx; ++cx) {
        const int index = cy * nx + cx;
        if (std::isnan(median[index])) continue;
        samples.clear();
        for (int jy = std::max(0, cy - radius); jy <= std::min(ny - 1, cy + radius); ++jy)
          for (int jx = std::max(0, cx - radius); jx <= std::min(nx - 1, cx + radius); ++jx)
            if (const float z = median[jy * nx + jx]; !std::isnan(z))
              samples.push_back({double(jx - cx), double(jy - cy), z});
        use.assign(samples.size(), 1);
        Eigen::Vector3d abc;
        if (!FitPlane(samples, use, &abc)) continue;
        for (int iteration = 0; iteration < 3; ++iteration) {
          abs_residual.clear();
          for (const auto& s : samples)
            abs_residual.push_back(std::abs(s.z - abc.dot(Eigen::Vector3d(1, s.x, s.y))));
          sorted = abs_residual;
          const double band = std::max(2.5 * 1.4826 * Median(&sorted), params.ground_inlier_min_m);
          bool changed = false;
          for (std::size_t k = 0; k < samples.size(); ++k) {
            const char inlier = abs_residual[k] <= band;
            changed |= inlier != use[k];
            use[k] = inlier;
          }
          // the same inliers give the same plane, and so every later iteration too
          if (!changed) break;
          Eigen::Vector3d refit;
          if (!FitPlane(samples, use, &refit)) break;
          abc = refit;
        }

        const double slope_x = abc[1] / res, slope_y = abc[2] / res;  // dz per metre
        double max_rise = -std::numeric_limits<double>::infinity();
        double max_sink = -std::numeric_limits<double>::infinity();
        int step_columns = 0, lethal_columns = 0;
        for (int fy = cy * fine; fy < (cy + 1) * fine; ++fy) {
          for (int fx = cx * fine; fx < (cx + 1) * fine; ++fx) {
            const float z = surface_m[fy * fx_size + fx];
            const float z_bottom = bottom_m[fy * fx_size + fx];
            if (!std::isfinite(z)) continue;
            // offset of the fine column centre from the output cell centre, metres
            const double dx = ((fx - cx * fine) + 0.5) * res / fine - 0.5 * res;
            const double dy = ((fy - cy * fine) + 0.5) * res / fine - 0.5 * res;
            const double plane = abc[0] + slope_x * dx + slope_y * dy;
            const double r = z - plane;
            const double d = std::isfinite(z_bottom) ? plane - z_bottom : -r;
            max_rise = std::max(max_rise, r);
            max_sink = std::max(max_sink, d);
            const bool lethal = r > params.body_clearance_m || d > params.hazard_depth_m;
            lethal_columns += lethal;
            step_columns += lethal || r > params.hazard_height_m;
          }
        }
        ground[index] = static_cast<float>(abc[0]);
        rise[index] = static_cast<float>(std::max(0.0, max_rise));
        sink[index] = static_cast<float>(std::max(0.0, max_sink));
        occupancy[index] = lethal_columns >= params.min_hazard_columns ? nav::kLethalCost
                           : step_columns >= params.min_hazard_columns
                               ? static_cast<float>(params.step_occupancy)
                               : nav::kFreeCost;
      }
    }
  };
  const int threads = std::clamp(params.threads, 1, std::max(1, ny));
  std::vector<std::thread> pool;
  for (int k = 1; k < threads; ++k)
    pool.emplace_back(rows, k * ny / threads, (k + 1) * ny / threads);
  rows(0, ny / threads);
  for (auto& t : pool) t.join();

  // 4. a rock's flanks: raised ground beside a cell a wheel must not touch is the same rock, and
  // a wheel rolling onto any part of a rock taller than it can climb is a hazard
  if (params.flank_height_m > 0.0) {
    const std::vector<float> first = occupancy;
    for (int cy = 0; cy < ny; ++cy)
      for (int cx = 0; cx < nx; ++cx) {
        const int index = cy * nx + cx;
        if (first[index] != nav::kFreeCost || !(rise[index] > params.flank_height_m)) continue;
        bool beside = false;
        for (int jy = std::max(0, cy - 1); jy <= std::min(ny - 1, cy + 1) && !beside; ++jy)
          for (int jx = std::max(0, cx - 1); jx <= std::min(nx - 1, cx + 1) && !beside; ++jx)
            beside = first[jy * nx + jx] > nav::kFreeCost;
        if (beside) occupancy[index] = static_cast<float>(params.step_occupancy);
      }
  }
}

}  // namespace rover::perception
