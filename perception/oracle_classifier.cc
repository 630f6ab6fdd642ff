#include "perception/oracle_classifier.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "nav/validate.h"

namespace rover::perception {

namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

}  // namespace

void CameraView::Validate() const {
  nav::CheckThat(p_WC.allFinite(), "p_WC", "must be finite");
  nav::CheckThat(std::isfinite(yaw_rad), "yaw_rad", "must be finite");
  nav::CheckRange("height_m", height_m, 1e-3, 100.0);
  nav::CheckRange("pitch_down_rad", pitch_down_rad, -1.5, 1.5);
  nav::CheckRange("horizontal_fov_rad", horizontal_fov_rad, 0.01, 3.0);
  nav::CheckRange("vertical_fov_rad", vertical_fov_rad, 0.01, 3.0);
}

void OracleParams::Validate() const {
  nav::CheckRange("max_range_m", max_range_m, 1e-3, 1000.0);
  nav::CheckRange("min_range_m", min_range_m, 0.0, max_range_m);
  nav::CheckRange("rock_cover_saturation", rock_cover_saturation, 1e-6, 1.0);
  nav::CheckRange("slope_saturation_deg", slope_saturation_deg, 1e-6, 90.0);
}

OracleClassification ClassifyOracle(const nav::GridMap& scene, const CameraView& view,
                                    const OracleParams& params) {
  view.Validate();
  params.Validate();
  for (const char* layer : {kGroundClassLayer, kElevationLayer, kRockCoverLayer})
    if (!scene.HasLayer(layer))
      throw std::invalid_argument(std::string("oracle: the scene grid has no layer \"") + layer +
                                  "\"");
  const auto& cls = scene.layer(kGroundClassLayer);
  const auto& elev = scene.layer(kElevationLayer);
  const auto& rock = scene.layer(kRockCoverLayer);
  const double res = scene.resolution_m();

  OracleClassification out;
  out.result = ClassifierError{ClassifierStatus::kNoData, "no ground of the scene in view"};
  const auto cam_cell = scene.CellOf(view.p_WC);
  if (!cam_cell) {
    out.result = ClassifierError{ClassifierStatus::kNoData, "camera position off the scene"};
    return out;
  }
  const float z_ground = elev[scene.Index(*cam_cell)];
  if (!std::isfinite(z_ground)) return out;
  const double z_cam = z_ground + view.height_m;
  // the camera frame (no roll): forward along the optical axis, right, down
  const double cy = std::cos(view.yaw_rad), sy = std::sin(view.yaw_rad);
  const double cp = std::cos(view.pitch_down_rad), sp = std::sin(view.pitch_down_rad);
  const Eigen::Vector3d forward(cy * cp, sy * cp, -sp);
  const Eigen::Vector3d right(sy, -cy, 0.0);
  const Eigen::Vector3d down = forward.cross(right);
  const double tan_h = std::tan(0.5 * view.horizontal_fov_rad);
  const double tan_v = std::tan(0.5 * view.vertical_fov_rad);

  // the bounding box of the range circle, clipped to the map
  const Eigen::Vector2i c0 =
      scene.UnboundedCellOf(view.p_WC - Eigen::Vector2d::Constant(params.max_range_m));
  const Eigen::Vector2i c1 =
      scene.UnboundedCellOf(view.p_WC + Eigen::Vector2d::Constant(params.max_range_m));
  const int x0 = std::max(1, c0.x()), y0 = std::max(1, c0.y());
  const int x1 = std::min(scene.size_x() - 2, c1.x()), y1 = std::min(scene.size_y() - 2, c1.y());

  double w_sum = 0.0, rock_sum = 0.0, slope_sum = 0.0;
  std::array<double, 3> class_w{0, 0, 0};
  for (int iy = y0; iy <= y1; ++iy) {
    for (int ix = x0; ix <= x1; ++ix) {
      const Eigen::Vector2d d = scene.CenterOf({ix, iy}) - view.p_WC;
      const double range = d.norm();
      if (range < params.min_range_m || range > params.max_range_m) continue;
      const int i = scene.Index(ix, iy);
      const float z = elev[i];
      if (!std::isfinite(z)) continue;
      const double dz = z_cam - z;
      if (dz <= 0.0) continue;
      // inside the pinhole's image rectangle
      const Eigen::Vector3d v(d.x(), d.y(), -dz);
      const double zc = v.dot(forward);
      if (zc <= 0.0) continue;
      if (std::abs(v.dot(right)) > tan_h * zc || std::abs(v.dot(down)) > tan_v * zc) continue;
      // image-area weight of the cell: its solid angle seen from the camera
      const double r2 = range * range + dz * dz;
      const double w = res * res * dz / (r2 * std::sqrt(r2));
      // ground slope from central differences
      const float zx0 = elev[scene.Index(ix - 1, iy)], zx1 = elev[scene.Index(ix + 1, iy)];
      const float zy0 = elev[scene.Index(ix, iy - 1)], zy1 = elev[scene.Index(ix, iy + 1)];
      double slope_deg = 0.0;
      if (std::isfinite(zx0) && std::isfinite(zx1) && std::isfinite(zy0) && std::isfinite(zy1)) {
        const double gx = (zx1 - zx0) / (2.0 * res), gy = (zy1 - zy0) / (2.0 * res);
        slope_deg = std::atan(std::hypot(gx, gy)) * kDeg;
      }
      const int c = static_cast<int>(std::lround(cls[i]));
      if (c >= 0 && c <= 2) class_w[c] += w;
      const float cover = rock[i];
      rock_sum += w * (std::isfinite(cover) ? std::clamp<double>(cover, 0.0, 1.0) : 0.0);
      slope_sum += w * slope_deg;
      w_sum += w;
      ++out.cells;
    }
  }
  if (out.cells == 0 || w_sum <= 0.0) return out;

  // the class with the most image area, and the two complexities
  const double class_total = class_w[0] + class_w[1] + class_w[2];
  if (class_total <= 0.0) return out;
  for (int c = 0; c < 3; ++c) out.class_fraction[c] = class_w[c] / class_total;
  const int best =
      static_cast<int>(std::max_element(class_w.begin(), class_w.end()) - class_w.begin());
  out.rock_cover = rock_sum / w_sum;
  out.mean_slope_deg = slope_sum / w_sum;
  TerrainAssessment a;
  a.terrain = static_cast<nav::TerrainClass>(best);
  a.rock_complexity = std::clamp(out.rock_cover / params.rock_cover_saturation, 0.0, 1.0);
  a.slope_complexity = std::clamp(out.mean_slope_deg / params.slope_saturation_deg, 0.0, 1.0);
  a.source = "oracle";
  char buf[160];
  std::snprintf(buf, sizeof(buf),
                "ground truth over %d cells: %.0f%% %s, rock cover %.3f, mean slope %.1f deg",
                out.cells, 100.0 * out.class_fraction[best], nav::ToString(a.terrain),
                out.rock_cover, out.mean_slope_deg);
  a.rationale = buf;
  out.result = a;
  return out;
}

}  // namespace rover::perception
