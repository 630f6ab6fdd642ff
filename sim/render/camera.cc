#include "sim/render/camera.h"

#include <cmath>
#include <numbers>

#include "sim/validate.h"

namespace rover::sim {

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

void CheckColour(const std::string& field, const Eigen::Vector3d& rgb, double hi) {
  for (int i = 0; i < 3; ++i) CheckRange(field + "[" + std::to_string(i) + "]", rgb[i], 0.0, hi);
}

}  // namespace

void CameraSpec::Validate() const {
  CheckRange("width_px", width_px, 16, 1280);
  CheckRange("height_px", height_px, 16, 960);
  CheckRange("horizontal_fov_rad", horizontal_fov_rad, 10.0 * kDeg, 150.0 * kDeg);
  CheckRange("near_m", near_m, 0.001, 10.0);
  CheckRange("far_m", far_m, near_m * 1.0001, 1e5);
}

void RenderSettings::Validate() const {
  CheckThat(sun_direction_W.allFinite() && sun_direction_W.norm() > 1e-9, "sun_direction_W",
            "must be a finite, non-zero vector");
  CheckThat(sun_direction_W.z() > 0.0, "sun_direction_W",
            "must point above the horizon (z > 0), got z = " + std::to_string(sun_direction_W.z()));
  CheckColour("sun_rgb", sun_rgb, 20.0);
  CheckColour("ambient_rgb", ambient_rgb, 20.0);
  CheckRange("shadow_map_size_px", shadow_map_size_px, 256, 8192);
  CheckRange("shadow_distance_m", shadow_distance_m, 1.0, 1000.0);
  CheckColour("sky_horizon_rgb", sky_horizon_rgb, 20.0);
  CheckColour("sky_zenith_rgb", sky_zenith_rgb, 20.0);
  CheckRange("haze_distance_m", haze_distance_m, 1.0, 1e6);
  CheckRange("detail_strength", detail_strength, 0.0, 1.0);
  CheckRange("exposure", exposure, 0.05, 20.0);
  CheckRange("apron_m", apron_m, 0.0, 5000.0);
  CheckRange("tile_cells", tile_cells, 8, 256);
  CheckThat((tile_cells & (tile_cells - 1)) == 0, "tile_cells",
            "must be a power of two, got " + std::to_string(tile_cells));
  CheckRange("lod_max_error_px", lod_max_error_px, 0.05, 100.0);
  CheckRange("rock_min_size_px", rock_min_size_px, 0.0, 100.0);
  CheckRange("rock_full_detail_px", rock_full_detail_px, 0.0, 10000.0);
  CheckRange("max_scene_memory_mb", max_scene_memory_mb, 16.0, 65536.0);
}

CameraIntrinsics IntrinsicsOf(const CameraSpec& camera) {
  CameraIntrinsics k;
  k.fx = 0.5 * camera.width_px / std::tan(0.5 * camera.horizontal_fov_rad);
  k.fy = k.fx;
  k.cx = 0.5 * camera.width_px;
  k.cy = 0.5 * camera.height_px;
  return k;
}

std::optional<Eigen::Vector2d> ProjectToPixel(const CameraIntrinsics& k,
                                              const Eigen::Isometry3d& X_WC,
                                              const Eigen::Vector3d& p_W) {
  const Eigen::Vector3d p_C = X_WC.inverse() * p_W;
  if (p_C.z() <= 0.0) return std::nullopt;
  return Eigen::Vector2d(k.fx * p_C.x() / p_C.z() + k.cx, k.fy * p_C.y() / p_C.z() + k.cy);
}

Eigen::Isometry3d CameraPoseOnBody(const Eigen::Isometry3d& X_WB, const Eigen::Vector3d& p_BC,
                                   double pitch_down_rad, double pan_rad) {
  // optical axis: body forward turned by the pan, tipped down by the pitch; image right = the
  // panned −y (level in the body frame)
  const double c = std::cos(pitch_down_rad), s = std::sin(pitch_down_rad);
  const double cp = std::cos(pan_rad), sp = std::sin(pan_rad);
  const Eigen::Vector3d z_B(c * cp, c * sp, -s);  // panned forward, pitched down
  const Eigen::Vector3d x_B(sp, -cp, 0.0);        // right
  const Eigen::Vector3d y_B = z_B.cross(x_B);  // down the image
  Eigen::Matrix3d R_BC;
  R_BC.col(0) = x_B;
  R_BC.col(1) = y_B;
  R_BC.col(2) = z_B;
  Eigen::Isometry3d X_BC = Eigen::Isometry3d::Identity();
  X_BC.linear() = R_BC;
  X_BC.translation() = p_BC;
  return X_WB * X_BC;
}

Eigen::Isometry3d MastCameraPose(const TerrainModel& terrain, double x_m, double y_m,
                                 double yaw_rad, double mast_height_m, double pitch_down_rad) {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WB.translation() = Eigen::Vector3d(x_m, y_m, terrain.HeightAt({x_m, y_m}));
  return CameraPoseOnBody(X_WB, Eigen::Vector3d(0.0, 0.0, mast_height_m), pitch_down_rad);
}

}  // namespace rover::sim
