// `rover waypoints`: the mission's waypoints for a scene — automatic, from the satellite map by a
// cost-minimising search from start to goal (the paper's §IV-A), or the scene's manual ones —
// printed, and with --out written as JSON and drawn over the satellite costmap.
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nav/io/json_archive.h"
#include "nav/io/nav_json.h"
#include "nav/waypoints.h"
#include "sim/rover_model.h"
#include "tools/atomic_file.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/image_io.h"
#include "tools/nav_drawing.h"
#include "tools/scene_loader.h"
#include "tools/truth_map.h"

namespace rover::tools {

namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: rover waypoints SCENE [--manual] [--params FILE] [--out FILE.json]\n\n"
    "The waypoints a mission on SCENE (a preset such as 'mixed', a scene JSON, or a 'rover\n"
    "terrain build' directory) drives through, in order, the goal last:\n"
    "  automatic (default)  the scene's surface (heights and rocks) as an orbiter sees it: 1 m\n"
    "                       cells, blurred (sigma 1 m), so rocks under ~1 m vanish; a slope cost\n"
    "                       (lethal at 20 deg); A* from the scene's start to its goal; waypoints\n"
    "                       evenly spaced, 15-20 m apart, along the route\n"
    "  --manual             the scene's waypoints_m, then its goal\n"
    "The table is printed; --out writes FILE.json (waypoints, route, its length and cost) and\n"
    "FILE.png (satellite cost, route red, waypoints blue, start green).\n"
    "Exit code 0 with waypoints, 1 when no route exists (the status says why), 2 on bad input.\n\n"
    "options:\n"
    "  --manual          the scene's own waypoints instead of the automatic ones\n"
    "  --params FILE     navigation parameters (JSON; the \"waypoints\" object applies)\n"
    "  --out FILE.json   write the waypoints and draw them beside it as FILE.png\n\n"
    "examples:\n"
    "  rover waypoints mixed\n"
    "  rover waypoints gale --out runs/gale-waypoints.json\n";

}  // namespace

int RunWaypoints(const std::vector<std::string>& args) {
  const ParsedArgs a = ParseArgs(args, {{"--manual", false}, {"--params"}, {"--out"}});
  if (a.help()) {
    std::printf("%s", kUsage);
    return kExitOk;
  }
  if (a.positional().size() != 1) throw UsageError("expected one SCENE argument");
  const std::string out = a.GetOr("--out", "");
  if (!out.empty() && fs::path(out).extension() != ".json")
    throw UsageError("--out: expected a .json file name, got '" + out + "'");
  const sim::RoverModel rover;
  nav::NavParams params = DefaultNavParams(rover);
  if (const auto p = a.Get("--params")) params = nav::io::LoadNavParams(*p, params);

  const sim::TerrainModel terrain = LoadTerrain(a.positional()[0]);
  const Eigen::Vector2d start(terrain.spec.start.x_m, terrain.spec.start.y_m);
  const Eigen::Vector2d goal = terrain.spec.goal_m;
  nav::WaypointPlan plan;
  if (a.Has("--manual")) {
    plan.status = nav::PlanStatus::kFound;
    plan.waypoints_W = nav::ManualWaypoints(terrain.spec.waypoints_m, goal);
    plan.route_W = {start};
    plan.route_W.insert(plan.route_W.end(), plan.waypoints_W.begin(), plan.waypoints_W.end());
    plan.route_length_m = nav::PathLength(plan.route_W);
  } else {
    plan = nav::PlanWaypoints(ElevationWithRocks(terrain, 0.25), "elevation_m", start, goal,
                              params.waypoints);
  }

  // the table
  std::printf("%s: %s waypoints from (%.1f, %.1f) to (%.1f, %.1f): %s, route %.1f m\n",
              terrain.spec.name.c_str(), a.Has("--manual") ? "manual" : "automatic", start.x(),
              start.y(), goal.x(), goal.y(), nav::ToString(plan.status), plan.route_length_m);
  std::printf("%4s %9s %9s %9s\n", "#", "x_m", "y_m", "gap_m");
  Eigen::Vector2d last = start;
  for (std::size_t i = 0; i < plan.waypoints_W.size(); ++i) {
    const auto& w = plan.waypoints_W[i];
    std::printf("%4zu %9.2f %9.2f %9.2f\n", i + 1, w.x(), w.y(), (w - last).norm());
    last = w;
  }

  if (!out.empty()) {
    nlohmann::json j = nav::io::WaypointPlanToJson(plan);
    j["scene"] = terrain.spec.name;
    j["source"] = a.Has("--manual") ? "manual" : "satellite";
    j["start_W"] = {start.x(), start.y()};
    j["goal_W"] = {goal.x(), goal.y()};
    j["params"] = nav::io::ToJson(params.waypoints);
    // the drawing: satellite cost when automatic, the truth costmap at 0.5 m when manual
    const nav::GridMap map = a.Has("--manual") ? TruthCostmap(terrain, rover, 0.5) : plan.satellite;
    const int scale = ScaleFor(map);
    Image8 image = CostImage(map, "cost", scale);
    DrawPath(map, scale, plan.route_W, {220, 0, 0}, 2, &image);
    for (const auto& w : plan.waypoints_W) DrawDot(map, scale, w, 3 + scale, {0, 80, 255}, &image);
    DrawDot(map, scale, start, 3 + scale, {0, 170, 0}, &image);
    fs::path png = out;
    png.replace_extension(".png");
    WriteFileAtomic(out, j.dump(2) + "\n");
    WriteImage(png.string(), image);
    std::printf("wrote %s and %s\n", out.c_str(), png.string().c_str());
  }
  return plan.status == nav::PlanStatus::kFound ? kExitOk : kExitFailed;
}

}  // namespace rover::tools
