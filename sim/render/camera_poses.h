#pragma once
/// Where to put the camera: rover poses along a scene's route and on its terrain (GL-free).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "sim/terrain/scene_spec.h"
#include "sim/terrain/terrain_model.h"

namespace rover::sim {

/// `n` poses evenly spaced by arc length along start → waypoints → goal (first at the start,
/// last at the goal when n > 1), heading along the route (the segment ahead; the last segment at
/// the goal). Zero-length segments are skipped. @throws std::invalid_argument unless n >= 1.
std::vector<Pose2Spec> PosesAlongRoute(const SceneSpec& spec, int n);

/// The rover body pose X_WB (FLU) standing at (x, y) with heading yaw on the terrain: the plane
/// fitted (least squares) through the ground under `support_R` (wheel contact points in the body
/// frame, x forward, y left) gives roll and pitch; the origin lies on that plane under (x, y).
/// With fewer than 3 support points the rover stands level at TerrainModel::HeightAt.
Eigen::Isometry3d BodyPoseOnTerrain(const TerrainModel& terrain, double x_m, double y_m,
                                    double yaw_rad, const std::vector<Eigen::Vector2d>& support_R);

}  // namespace rover::sim
