#include "nav/io/nav_json.h"

#include <cmath>

#include "nav/io/json_archive.h"
#include "nav/map_server.h"

namespace rover::nav::io {
namespace {

double Mm(double v) { return std::round(v * 1000.0) / 1000.0; }

}  // namespace

nlohmann::json CostGridToJson(const GridMap& map, const std::string& layer, CostEncoding encoding) {
  nlohmann::json j;
  j["resolution_m"] = map.resolution_m();
  j["origin_m"] = {map.origin_W().x(), map.origin_W().y()};
  j["width"] = map.size_x();
  j["height"] = map.size_y();
  j["encoding"] = encoding == CostEncoding::kNav2 ? "nav2_0_255" : "occupancy_grid";
  nlohmann::json data = nlohmann::json::array();
  if (encoding == CostEncoding::kNav2) {
    for (auto v : ToNav2Costs(map.layer(layer))) data.push_back(static_cast<int>(v));
  } else {
    for (auto v : ToOccupancyData(map.layer(layer))) data.push_back(static_cast<int>(v));
  }
  j["data"] = std::move(data);
  return j;
}

nlohmann::json PathToJson(const Path2& path_W) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& p : path_W) a.push_back({Mm(p.x()), Mm(p.y())});
  return a;
}

nlohmann::json AStarResultToJson(const AStarResult& r) {
  nlohmann::json j;
  j["status"] = ToString(r.status);
  j["cost"] = r.cost;
  j["length_m"] = PathLength(r.path_W);
  j["expansions"] = r.expansions;
  j["goal_projected"] = r.goal_projected;
  j["goal_cell"] = {r.goal_cell.x(), r.goal_cell.y()};
  j["path_W"] = PathToJson(r.path_W);
  return j;
}

nlohmann::json WaypointPlanToJson(const WaypointPlan& plan) {
  nlohmann::json j;
  j["status"] = ToString(plan.status);
  j["route_length_m"] = plan.route_length_m;
  j["route_cost"] = plan.route_cost;
  j["waypoints_W"] = PathToJson(plan.waypoints_W);
  j["route_W"] = PathToJson(plan.route_W);
  return j;
}

NavParams LoadNavParams(const std::string& path, const NavParams& defaults) {
  return LoadJsonFile<NavParams>(path, defaults);
}

}  // namespace rover::nav::io
