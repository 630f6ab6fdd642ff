#pragma once
/// The rover's pose fix from one scan, then the scan's fusion: the closed loop's (both map-based
/// modes) and `rover bench pose`'s one way of doing it. The scan is registered against the
/// elevation map the earlier scans built (perception/scan_registration.h) with the pose the
/// estimator believes; an accepted fix corrects the estimator; the scan is then fused at the
/// corrected pose, so the map and the pose stay consistent.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <optional>
#include <vector>

#include "perception/elevation_map.h"
#include "perception/odometry_scale.h"
#include "perception/scan_registration.h"
#include "sim/rover_sim.h"

namespace rover::tools {

/// One map the fixes register against, and the odometry distance at its last scan (the fixes'
/// prior grows with the distance driven since).
struct FixMap {
  explicit FixMap(const perception::ElevationMapParams& params) : map(params) {}
  perception::ElevationMap map;
  double distance_at_scan_m{0.0};
  double turned_at_scan_rad{0.0};  ///< the odometry's heading change at its last scan
};

/// Registers a scan (sensor-frame returns; the sensor at X_RL on the rover) against `fix_map`
/// and corrects `fix_into`'s estimate by an accepted fix, then fuses the scan at `est`, which
/// is fix_into->estimate() (corrected in place) or, with fix_into null, a pose taken as given
/// (no fix: the fixes are off, or navigation runs on the true pose); `also_into`, when given,
/// takes the scan at the same corrected pose (a map that does not take part in the fixes).
/// `scale`, when given with fix_into, learns the odometry's scale from the accepted fixes and
/// sets it on fix_into (perception/odometry_scale.h).
/// Returns the registration, or std::nullopt when none was tried or the map had no cell under
/// the scan (the first scan).
std::optional<perception::ScanRegistration> FixPoseAndFuse(
    FixMap* fix_map, const std::vector<Eigen::Vector3f>& points_L, const Eigen::Isometry3d& X_RL,
    const sim::PoseEstimate& est, sim::RoverSim* fix_into,
    const perception::ScanRegistrationParams& params,
    perception::ElevationMap* also_into = nullptr, perception::OdometryScale* scale = nullptr);

}  // namespace rover::tools
