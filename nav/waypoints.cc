#include "nav/waypoints.h"

#include <algorithm>
#include <cmath>

#include "nav/demand.h"
#include "nav/validate.h"

namespace rover::nav {
namespace {

// NaN-aware separable Gaussian blur of one layer, in place
void GaussianBlur(std::vector<float>* data, int sx, int sy, double sigma_cells) {
  if (sigma_cells <= 0.0) return;
  const int r = std::max(1, static_cast<int>(std::ceil(3.0 * sigma_cells)));
  std::vector<double> kernel(2 * r + 1);
  for (int i = -r; i <= r; ++i)
    kernel[i + r] = std::exp(-0.5 * i * i / (sigma_cells * sigma_cells));
  std::vector<float> tmp(data->size());
  const auto pass = [&](const std::vector<float>& in, std::vector<float>* out, bool along_x) {
    for (int y = 0; y < sy; ++y)
      for (int x = 0; x < sx; ++x) {
        if (std::isnan(in[y * sx + x])) {
          (*out)[y * sx + x] = kNoData;
          continue;
        }
        double sum = 0.0, wsum = 0.0;
        for (int i = -r; i <= r; ++i) {
          const int nx = along_x ? x + i : x, ny = along_x ? y : y + i;
          if (nx < 0 || ny < 0 || nx >= sx || ny >= sy) continue;
          const float v = in[ny * sx + nx];
          if (std::isnan(v)) continue;
          sum += kernel[i + r] * v;
          wsum += kernel[i + r];
        }
        (*out)[y * sx + x] = static_cast<float>(sum / wsum);
      }
  };
  pass(*data, &tmp, true);
  pass(tmp, data, false);
}

}  // namespace

void SatelliteMapParams::Validate() const {
  CheckRange("resolution_m", resolution_m, 0.1, 50.0);
  CheckRange("blur_sigma_m", blur_sigma_m, 0.0, 50.0);
}

void WaypointParams::Validate() const {
  ValidateNested("satellite", satellite);
  ValidateNested("cost", cost);
  ValidateNested("search", search);
  CheckRange("min_spacing_m", min_spacing_m, 1.0, 1000.0);
  CheckRange("max_spacing_m", max_spacing_m, min_spacing_m, 1000.0);
}

GridMap MakeSatelliteMap(const GridMap& elevation, const std::string& elevation_layer,
                         const SatelliteMapParams& params) {
  const double res = params.resolution_m;
  const Eigen::Vector2d length = elevation.length_m();
  const int sx = std::max(1, static_cast<int>(std::ceil(length.x() / res - 1e-9)));
  const int sy = std::max(1, static_cast<int>(std::ceil(length.y() / res - 1e-9)));
  GridMap sat(elevation.origin_W(), res, sx, sy);
  sat.AddLayer("elevation_m", kNoData);
  // block means of the fine cells whose centres fall in each coarse cell
  std::vector<double> sum(sat.num_cells(), 0.0);
  std::vector<int> count(sat.num_cells(), 0);
  const auto& h = elevation.layer(elevation_layer);
  for (int iy = 0; iy < elevation.size_y(); ++iy)
    for (int ix = 0; ix < elevation.size_x(); ++ix) {
      const float v = h[elevation.Index(ix, iy)];
      if (std::isnan(v)) continue;
      const Eigen::Vector2i c = sat.UnboundedCellOf(elevation.CenterOf({ix, iy}))
                                    .cwiseMax(0)
                                    .cwiseMin(Eigen::Vector2i(sx - 1, sy - 1));
      sum[sat.Index(c)] += v;
      ++count[sat.Index(c)];
    }
  auto& out = sat.layer("elevation_m");
  for (int i = 0; i < sat.num_cells(); ++i)
    if (count[i] > 0) out[i] = static_cast<float>(sum[i] / count[i]);
  GaussianBlur(&out, sx, sy, params.blur_sigma_m / res);
  return sat;
}

std::vector<Eigen::Vector2d> WaypointsAlong(const Path2& route_W, double min_spacing_m,
                                            double max_spacing_m) {
  ROVER_DEMAND(min_spacing_m > 0.0 && min_spacing_m <= max_spacing_m);
  std::vector<Eigen::Vector2d> out;
  if (route_W.empty()) return out;
  const double length = PathLength(route_W);
  const int n = std::max(1, static_cast<int>(std::ceil(length / max_spacing_m - 1e-9)));
  const double spacing = length / n;
  for (int i = 1; i < n; ++i) out.push_back(PointAtArcLength(route_W, i * spacing));
  out.push_back(route_W.back());
  return out;
}

std::vector<Eigen::Vector2d> ManualWaypoints(const std::vector<Eigen::Vector2d>& waypoints_W,
                                             const Eigen::Vector2d& goal_W) {
  std::vector<Eigen::Vector2d> out = waypoints_W;
  if (out.empty() || (out.back() - goal_W).norm() > 1e-9) out.push_back(goal_W);
  return out;
}

WaypointPlan PlanWaypoints(const GridMap& elevation, const std::string& elevation_layer,
                           const Eigen::Vector2d& start_W, const Eigen::Vector2d& goal_W,
                           const WaypointParams& params) {
  WaypointPlan plan;
  plan.satellite = MakeSatelliteMap(elevation, elevation_layer, params.satellite);
  AddTraversalCost(&plan.satellite, "elevation_m", "cost", params.cost);
  const AStarResult r = PlanAStar(plan.satellite, "cost", start_W, goal_W, params.search);
  plan.status = r.status;
  if (r.status != PlanStatus::kFound) return plan;
  plan.route_W = r.path_W;
  plan.route_cost = r.cost;
  plan.route_length_m = PathLength(r.path_W);
  plan.waypoints_W = WaypointsAlong(r.path_W, params.min_spacing_m, params.max_spacing_m);
  // the route ends in the goal's satellite cell; the last waypoint is the goal itself
  if (!plan.waypoints_W.empty() && !r.goal_projected) plan.waypoints_W.back() = goal_W;
  return plan;
}

}  // namespace rover::nav
