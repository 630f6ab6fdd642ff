#include "perception/geometric_classifier.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "nav/validate.h"
#include "perception/window_plane_fit.h"

namespace rover::perception {

void GeometricClassifierParams::Validate() const {
  nav::CheckRange("region_radius_m", region_radius_m, 1e-3, 100.0);
  nav::CheckRange("std_window_m", std_window_m, 1e-3, 10.0);
  nav::CheckRange("rock_std_threshold_m", rock_std_threshold_m, 1e-6, 10.0);
  nav::CheckRange("slope_window_m", slope_window_m, 1e-3, 10.0);
  nav::CheckRange("rocky_rock_cells", rocky_rock_cells, 0.0, 1e9);
  nav::CheckRange("challenging_slope_deg", challenging_slope_deg, 0.0, 90.0);
  nav::CheckRange("challenging_slope_variance_deg2", challenging_slope_variance_deg2, 0.0, 1e9);
  nav::CheckRange("challenging_min_slope_deg", challenging_min_slope_deg, 0.0, 90.0);
  nav::CheckRange("rock_cells_saturation", rock_cells_saturation, 1.0, 1e9);
  nav::CheckRange("slope_saturation_deg", slope_saturation_deg, 1e-3, 90.0);
  nav::CheckRange("min_known_fraction", min_known_fraction, 1e-3, 1.0);
}

TerrainAssessment AssessGeometricMetrics(const GeometricMetrics& m,
                                         const GeometricClassifierParams& params) {
  TerrainAssessment a;
  a.source = "geometric";
  a.rock_complexity = std::clamp(m.rock_cells / params.rock_cells_saturation, 0.0, 1.0);
  a.slope_complexity = std::clamp(m.mean_slope_deg / params.slope_saturation_deg, 0.0, 1.0);
  const bool steep = m.mean_slope_deg >= params.challenging_slope_deg;
  const bool broken = m.slope_variance_deg2 >= params.challenging_slope_variance_deg2 &&
                      m.mean_slope_deg >= params.challenging_min_slope_deg;
  if (steep || broken) {
    a.terrain = nav::TerrainClass::kChallenging;
  } else if (m.rock_cells >= params.rocky_rock_cells) {
    a.terrain = nav::TerrainClass::kRocky;
  } else {
    a.terrain = nav::TerrainClass::kFlat;
  }
  std::ostringstream os;
  os.precision(3);
  os << "rock cells " << m.rock_cells << ", mean slope " << m.mean_slope_deg
     << " deg, slope variance " << m.slope_variance_deg2 << " deg2";
  a.rationale = os.str();
  return a;
}

GeometricClassification ClassifyGeometric(const nav::GridMap& elevation,
                                          const Eigen::Vector2d& p_WR,
                                          const GeometricClassifierParams& params) {
  params.Validate();
  GeometricClassification out;
  const auto no_data = [&](const std::string& why) {
    out.result = ClassifierError{ClassifierStatus::kNoData, why};
    return out;
  };
  if (!p_WR.allFinite()) return no_data("rover position is not finite");
  if (!elevation.Contains(p_WR)) return no_data("rover position is off the elevation map");

  const auto& height = elevation.layer("elevation_m");
  const int sx = elevation.size_x(), sy = elevation.size_y();
  const double res = elevation.resolution_m();
  const auto radius_of = [&](double side_m) {
    return std::max(1, static_cast<int>(std::lround(0.5 * side_m / res)));
  };
  // one pass of summed-area moments per window size
  const WindowPlaneFit spread =
      FitWindowPlanes(height, sx, sy, res, radius_of(params.std_window_m), 3);
  const WindowPlaneFit planes =
      FitWindowPlanes(height, sx, sy, res, radius_of(params.slope_window_m), 3);

  // accumulate over the circle (Welford for the slope variance)
  const Eigen::Vector2i center = *elevation.CellOf(p_WR);
  const int r_cells = static_cast<int>(std::ceil(params.region_radius_m / res));
  double mean = 0.0, m2 = 0.0;
  for (int iy = std::max(0, center.y() - r_cells); iy <= std::min(sy - 1, center.y() + r_cells);
       ++iy) {
    for (int ix = std::max(0, center.x() - r_cells); ix <= std::min(sx - 1, center.x() + r_cells);
         ++ix) {
      if ((elevation.CenterOf({ix, iy}) - p_WR).norm() > params.region_radius_m) continue;
      ++out.metrics.region_cells;
      const int index = iy * sx + ix;
      if (std::isnan(height[index]) || std::isnan(planes.gx[index])) continue;
      ++out.metrics.known_cells;
      if (spread.stddev_m[index] > params.rock_std_threshold_m) ++out.metrics.rock_cells;
      const double slope_deg =
          SlopeRad(planes.gx[index], planes.gy[index]) * 180.0 / std::numbers::pi;
      const double delta = slope_deg - mean;
      mean += delta / out.metrics.known_cells;
      m2 += delta * (slope_deg - mean);
    }
  }
  if (out.metrics.known_cells > 0) {
    out.metrics.mean_slope_deg = mean;
    out.metrics.slope_variance_deg2 = m2 / out.metrics.known_cells;
  }
  if (out.metrics.known_cells < params.min_known_fraction * out.metrics.region_cells) {
    std::ostringstream os;
    os << "only " << out.metrics.known_cells << " of " << out.metrics.region_cells
       << " cells around the rover are known";
    return no_data(os.str());
  }
  out.result = AssessGeometricMetrics(out.metrics, params);
  return out;
}

}  // namespace rover::perception
