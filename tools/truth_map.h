#pragma once
/// Navigation's maps of a scene, built from the terrain model (the "truth"), and navigation's
/// parameters for a rover model. tools/ is the only place that sees both sim/ and nav/.
///  - ElevationWithRocks: ground heights plus every rock as an ellipsoidal cap — the surface an
///    orbiter would photograph (the satellite map blurs it) and the truth costmap measures;
///  - TruthCostmap: slope and step cost of that surface against the rover's limits, and every
///    rock footprint taller than the rover's climbable step lethal;
///  - NavRoverLimits / DefaultNavParams: half-width and turn limits from the rover model.
#include "nav/grid_map.h"
#include "nav/nav_params.h"
#include "nav/traversal_cost.h"
#include "sim/rover_model.h"
#include "sim/terrain/terrain_model.h"

namespace rover::tools {

/// Layer "elevation_m" over the scene at `resolution_m` (cell centres sample the bilinear ground
/// height; a rock adds height·sqrt(1 − (r/R)²) within its footprint radius R = diameter / 2).
/// @pre resolution_m > 0.
nav::GridMap ElevationWithRocks(const sim::TerrainModel& terrain, double resolution_m);

/// The cost parameters of a rover: lethal slope = the safety monitor's roll/pitch limit, lethal
/// step = the suspension's climbable step, step window = one wheel radius.
nav::TraversalCostParams TruthCostParams(const sim::RoverModel& rover);

/// Layers "elevation_m" and "cost" (0–100, OccupancyGrid): AddTraversalCost with
/// TruthCostParams, then every cell whose centre lies in the footprint polygon of a rock taller
/// than the climbable step set lethal.
nav::GridMap TruthCostmap(const sim::TerrainModel& terrain, const sim::RoverModel& rover,
                          double resolution_m);

/// Half-width = half the overall width; min turn radius 0 (all-wheel steering turns in place);
/// yaw-rate clamp from the drive.
nav::RoverLimits NavRoverLimits(const sim::RoverModel& rover);

/// NavParams defaults with the rover's limits applied (nav::ApplyRoverLimits).
nav::NavParams DefaultNavParams(const sim::RoverModel& rover);

}  // namespace rover::tools
