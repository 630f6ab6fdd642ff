#pragma once
/// Wiring of perception to the simulation and the assets (tools/ is the only place that sees
/// both): rover limits from the rover model, sensor clouds as perception's plain points, and the
/// geometric classifier's thresholds from assets/perception/geometric_classifier.json.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <random>
#include <string>
#include <vector>

#include "perception/geometric_classifier.h"
#include "perception/obstacle_grid.h"
#include "perception/rover_limits.h"
#include "sim/point_cloud.h"
#include "sim/rover_model.h"
#include "sim/world.h"

namespace rover::tools {

/// Perception flags steps from this fraction of the climbable step up: a rock 1 cm above the
/// limit is as dangerous as a taller one, but 0.1 m voxels, range noise and the local ground
/// fit cannot tell it from one 1 cm below (seen: 0.334 and 0.337 m rocks unmarked under a
/// 0.33 m limit struck the wheels). The straddle level (body clearance) keeps no margin: the
/// belly's clearance is not a knife edge the wheels meet first.
inline constexpr double kStepDetectionFraction = 0.85;

/// The perception limits of a rover model: max slope = the safety monitor's roll/pitch limit
/// (the smaller), max step = the suspension's climbable step, max depth = the wheel radius (a
/// wheel that drops deeper than its radius meets the far edge as a step), footprint = the
/// overall envelope.
perception::RoverLimits RoverLimitsFromModel(const sim::RoverModel& model);

/// `base` with the rover model's limits filled in: hazard_height_m = kStepDetectionFraction ×
/// the suspension's climbable step (suspension.max_step_m: a wheel must not touch a higher rock,
/// occupancy step_occupancy), hazard_depth_m = the wheel radius (as RoverLimitsFromModel),
/// body_clearance_m = the belly's ground clearance (chassis.ground_clearance_m: nothing of the
/// rover may pass over a higher rock, occupancy 100).
/// @throws std::invalid_argument when the result does not validate (e.g. a clearance not above
/// the climbable step), naming the field.
perception::ObstacleMapParams ObstacleMapParamsFromModel(
    const sim::RoverModel& model, const perception::ObstacleMapParams& base = {});

/// The returns of a cloud (hit[i] == 1) in the sensor frame; misses are dropped.
std::vector<Eigen::Vector3f> HitPoints(const sim::PointCloud& cloud);

/// One sensor cloud: its returns in the sensor frame and the sensor pose.
struct SensorCloud {
  std::vector<Eigen::Vector3f> points_L;
  Eigen::Isometry3d X_WL{Eigen::Isometry3d::Identity()};
  int rays{0};
};

enum class RangeSensor { kLidar, kDepth };

/// Clouds of `sensor` from the rover pose X_WR as the rover turns in place through `turns`
/// headings evenly spread over 360° (turns = 1: the pose itself), `scans` clouds per heading.
std::vector<SensorCloud> ScanAtPose(const sim::World& world, const sim::RoverModel& model,
                                    const Eigen::Isometry3d& X_WR, RangeSensor sensor, int turns,
                                    int scans, std::mt19937_64& rng);

/// Rover poses approaching X_WR: every step_m along the last distance_m of a straight drive
/// on its heading, ending at X_WR itself (the scans a map has accumulated when the rover
/// arrives). Heights follow the terrain under each pose; the attitude is X_WR's.
/// distance_m = 0 gives {X_WR}.
std::vector<Eigen::Isometry3d> ApproachPoses(const sim::TerrainModel& terrain,
                                             const Eigen::Isometry3d& X_WR, double distance_m,
                                             double step_m);

/// assets/perception/geometric_classifier.json (or `path` when not empty), unknown keys rejected.
/// @throws std::invalid_argument / std::runtime_error "file: field: what is wrong".
perception::GeometricClassifierParams LoadGeometricClassifierParams(const std::string& path = "");

}  // namespace rover::tools
