#include "perception/traversability_cost.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "nav/validate.h"
#include "perception/window_plane_fit.h"

namespace rover::perception {

void TraversabilityCostParams::Validate() const {
  nav::ValidateNested("limits", limits);
  nav::CheckRange("max_roughness_m", max_roughness_m, 1e-4, 2.0);
  nav::CheckRange("step_window_m", step_window_m, 0.0, 5.0);
  nav::CheckRange("roughness_window_m", roughness_window_m, 0.1, 10.0);
  nav::CheckRange("slope_weight", slope_weight, 0.0, 1e3);
  nav::CheckRange("step_weight", step_weight, 0.0, 1e3);
  nav::CheckRange("roughness_weight", roughness_weight, 0.0, 1e3);
  nav::CheckThat(slope_weight + step_weight + roughness_weight > 0.0, "slope_weight",
                 "the three weights must not all be 0");
  nav::CheckRange("min_known_fraction", min_known_fraction, 1e-3, 1.0);
  if (body_clearance_m != 0.0) {
    nav::CheckRange("body_clearance_m", body_clearance_m, 0.0, 5.0);
    nav::CheckThat(body_clearance_m > limits.max_step_m, "body_clearance_m",
                   "must exceed limits.max_step_m (or be 0: off)");
  }
}

float TraversabilityCost(double slope_rad, double step_m, double roughness_m,
                         const TraversabilityCostParams& params) {
  const double max_slope_rad = params.limits.max_slope_deg * std::numbers::pi / 180.0;
  if (slope_rad > max_slope_rad || roughness_m > params.max_roughness_m) return nav::kLethalCost;
  if (step_m > params.limits.max_step_m)
    return params.body_clearance_m > 0.0 && step_m <= params.body_clearance_m ? kStraddleCost
                                                                              : nav::kLethalCost;
  const double weight_sum = params.slope_weight + params.step_weight + params.roughness_weight;
  const double score = (params.slope_weight * slope_rad / max_slope_rad +
                        params.step_weight * step_m / params.limits.max_step_m +
                        params.roughness_weight * roughness_m / params.max_roughness_m) /
                       weight_sum;
  return static_cast<float>(98.0 * std::clamp(score, 0.0, 1.0));
}

nav::GridMap ComputeTraversabilityCost(const nav::GridMap& elevation,
                                       const TraversabilityCostParams& params) {
  params.Validate();
  nav::GridMap out = elevation;
  const auto& height = elevation.layer("elevation_m");
  const int sx = elevation.size_x(), sy = elevation.size_y();
  const double res = elevation.resolution_m();
  out.AddLayer("slope_rad", nav::kNoData);
  out.AddLayer("step_m", nav::kNoData);
  out.AddLayer("roughness_m", nav::kNoData);
  out.AddLayer("cost", nav::kUnknownCost);
  if (sx == 0 || sy == 0) return out;
  auto& slope = out.layer("slope_rad");
  auto& step = out.layer("step_m");
  auto& rough = out.layer("roughness_m");
  auto& cost = out.layer("cost");

  // footprint plane: a square window as wide as the footprint's shorter side
  const double footprint_m =
      std::min(params.limits.footprint_length_m, params.limits.footprint_width_m);
  const int radius = std::max(1, static_cast<int>(std::lround(0.5 * footprint_m / res)));
  const int window_cells = (2 * radius + 1) * (2 * radius + 1);
  const int min_points =
      std::max(3, static_cast<int>(std::ceil(params.min_known_fraction * window_cells)));
  const WindowPlaneFit fit = FitWindowPlanes(height, sx, sy, res, radius, min_points);
  // roughness plane: a wheel-sized window
  const int rough_radius =
      std::max(1, static_cast<int>(std::lround(0.5 * params.roughness_window_m / res)));
  const int rough_cells = (2 * rough_radius + 1) * (2 * rough_radius + 1);
  const WindowPlaneFit rough_fit = FitWindowPlanes(
      height, sx, sy, res, rough_radius,
      std::max(3, static_cast<int>(std::ceil(params.min_known_fraction * rough_cells))));
  const int step_radius = static_cast<int>(std::lround(0.5 * params.step_window_m / res));

  for (int iy = 0; iy < sy; ++iy) {
    for (int ix = 0; ix < sx; ++ix) {
      const int index = iy * sx + ix;
      if (std::isnan(height[index]) || std::isnan(fit.gx[index])) continue;
      const double gx = fit.gx[index], gy = fit.gy[index];
      // step: spread of the heights about the footprint plane in the wheel window (lo and hi
      // are dead before any call, so that they stay in registers through the loop)
      double lo = 0.0, hi = 0.0;
      const float h_c = height[index];
      const int jx0 = std::max(0, ix - step_radius), jx1 = std::min(sx - 1, ix + step_radius);
      const int jy0 = std::max(0, iy - step_radius), jy1 = std::min(sy - 1, iy + step_radius);
      for (int jy = jy0; jy <= jy1; ++jy) {
        const float* row = &height[static_cast<std::size_t>(jy) * sx];
        const double ty = gy * (jy - iy);
        for (int jx = jx0; jx <= jx1; ++jx) {
          const float h = row[jx];
          if (std::isnan(h)) continue;
          const double r = h - (gx * (jx - ix) + ty) * res - h_c;
          lo = r < lo ? r : lo;
          hi = hi < r ? r : hi;
        }
      }
      step[index] = static_cast<float>(hi - lo);
      slope[index] = static_cast<float>(SlopeRad(gx, gy));
      // too few heights for the small window: the footprint plane's residual stands in
      rough[index] = std::isnan(rough_fit.rms_m[index]) ? fit.rms_m[index] : rough_fit.rms_m[index];
      cost[index] = TraversabilityCost(slope[index], step[index], rough[index], params);
    }
  }
  return out;
}

}  // namespace rover::perception
