#include "nav/traversal_cost.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "nav/demand.h"
#include "nav/validate.h"

namespace rover::nav {

void TraversalCostParams::Validate() const {
  CheckRange("max_slope_deg", max_slope_deg, 1.0, 89.0);
  CheckRange("max_step_m", max_step_m, 0.0, 100.0);
  CheckRange("slope_baseline_m", slope_baseline_m, 0.0, 1000.0);
  CheckRange("step_window_m", step_window_m, 0.0, 10.0);
  CheckRange("cost_exponent", cost_exponent, 0.2, 5.0);
}

void AddTraversalCost(GridMap* map, const std::string& elevation_layer,
                      const std::string& cost_layer, const TraversalCostParams& params) {
  ROVER_DEMAND(map != nullptr);
  const std::vector<float> h = map->layer(elevation_layer);  // copy: AddLayer may reallocate
  map->AddLayer(cost_layer, kUnknownCost);
  auto& cost = map->layer(cost_layer);
  const int sx = map->size_x(), sy = map->size_y();
  const double res = map->resolution_m();
  const int k = std::max(1, static_cast<int>(std::lround(params.slope_baseline_m / (2.0 * res))));
  const int w = static_cast<int>(std::floor(params.step_window_m / res + 1e-9));
  const double w2 = std::pow(params.step_window_m / res, 2);
  const double tan_max = std::tan(params.max_slope_deg * M_PI / 180.0);
  const auto at = [&](int x, int y) { return h[y * sx + x]; };
  // derivative along one axis by central (or one-sided) differences k cells apart
  const auto gradient = [&](int x, int y, int dx, int dy) -> double {
    const int x0 = std::max(0, x - k * dx), x1 = std::min(sx - 1, x + k * dx);
    const int y0 = std::max(0, y - k * dy), y1 = std::min(sy - 1, y + k * dy);
    float a = at(x0, y0), b = at(x1, y1);
    int n0 = dx ? x0 : y0, n1 = dx ? x1 : y1;
    if (std::isnan(a)) {
      a = at(x, y);
      n0 = dx ? x : y;
    }
    if (std::isnan(b)) {
      b = at(x, y);
      n1 = dx ? x : y;
    }
    if (n1 == n0) return 0.0;
    return (b - a) / ((n1 - n0) * res);
  };
  for (int y = 0; y < sy; ++y)
    for (int x = 0; x < sx; ++x) {
      const float hc = at(x, y);
      if (std::isnan(hc)) continue;
      const double gx = gradient(x, y, 1, 0), gy = gradient(x, y, 0, 1);
      double ratio = std::sqrt(gx * gx + gy * gy) / tan_max;
      if (params.max_step_m > 0.0 && w > 0) {
        double step = 0.0;
        for (int dy = -w; dy <= w; ++dy)
          for (int dx = -w; dx <= w; ++dx) {
            const int nx = x + dx, ny = y + dy;
            if (nx < 0 || ny < 0 || nx >= sx || ny >= sy || dx * dx + dy * dy > w2) continue;
            const float hn = at(nx, ny);
            if (!std::isnan(hn)) step = std::max(step, static_cast<double>(std::abs(hn - hc)));
          }
        ratio = std::max(ratio, step / params.max_step_m);
      }
      cost[y * sx + x] = ratio >= 1.0
                             ? kLethalCost
                             : static_cast<float>(99.0 * std::pow(ratio, params.cost_exponent));
    }
}

}  // namespace rover::nav
