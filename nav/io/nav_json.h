#pragma once
/// JSON forms of nav's data for files and reports: grids (OccupancyGrid or Nav2 0–255 values),
/// paths, A* results, waypoint plans; and the NavParams loader.
#include <nlohmann/json.hpp>
#include <string>

#include "nav/astar.h"
#include "nav/grid_map.h"
#include "nav/nav_params.h"
#include "nav/path.h"
#include "nav/waypoints.h"

namespace rover::nav::io {

enum class CostEncoding {
  kOccupancy,  ///< ROS OccupancyGrid: −1 unknown, 0–100
  kNav2,       ///< nav2_costmap_2d: 0 free … 254 lethal, 255 unknown
};

/// {"resolution_m", "origin_m": [x, y], "width", "height", "encoding", "data": [...]}, data
/// row-major with row 0 the southern row (ROS's convention), integers in the chosen encoding.
nlohmann::json CostGridToJson(const GridMap& map, const std::string& layer, CostEncoding encoding);

/// [[x, y], ...] rounded to the millimetre.
nlohmann::json PathToJson(const Path2& path_W);

/// {"status", "cost", "length_m", "expansions", "goal_projected", "goal_cell", "path_W"}.
nlohmann::json AStarResultToJson(const AStarResult& result);

/// {"status", "route_length_m", "route_cost", "waypoints_W", "route_W"}.
nlohmann::json WaypointPlanToJson(const WaypointPlan& plan);

/// Reads NavParams over `defaults` (unknown keys are errors naming the path) and validates.
/// @throws std::invalid_argument / std::runtime_error "file: field.path: what is wrong".
NavParams LoadNavParams(const std::string& path, const NavParams& defaults);

}  // namespace rover::nav::io
