#include "tools/pose_fix.h"

namespace rover::tools {

std::optional<perception::ScanRegistration> FixPoseAndFuse(
    FixMap* fix_map, const std::vector<Eigen::Vector3f>& points_L, const Eigen::Isometry3d& X_RL,
    const sim::PoseEstimate& est, sim::RoverSim* fix_into,
    const perception::ScanRegistrationParams& params, perception::ElevationMap* also_into,
    perception::OdometryScale* scale) {
  std::optional<perception::ScanRegistration> reg;
  if (fix_into) {
    reg = perception::RegisterCloud(fix_map->map, points_L, est.X_WR * X_RL,
                                    est.X_WR.translation(),
                                    est.distance_m - fix_map->distance_at_scan_m, params,
                                    est.turned_rad - fix_map->turned_at_scan_rad);
    if (reg->accepted) {
      const Eigen::Vector3d p_before = est.X_WR.translation();  // est is corrected in place
      fix_into->CorrectEstimate(reg->correction.Transform());
      if (scale && scale->Observe(p_before, *reg, fix_into->odometry_scale()))
        fix_into->SetOdometryScale(scale->scale());
    }
    else if (reg->points_used == 0)
      reg.reset();  // nothing to match yet: no refusal
  }
  fix_map->distance_at_scan_m = est.distance_m;
  fix_map->turned_at_scan_rad = est.turned_rad;
  for (perception::ElevationMap* map : {&fix_map->map, also_into}) {
    if (!map) continue;
    map->MoveTo(est.X_WR.translation().head<2>());
    map->Update(points_L, est.X_WR * X_RL);
  }
  return reg;
}

}  // namespace rover::tools
