// `rover plan`: one A* plan across a scene on the truth costmap (heights + rocks) or on the
// satellite map, smoothed as the modes smooth it; the path as JSON and drawn over the map.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "nav/astar.h"
#include "nav/bspline.h"
#include "nav/io/json_archive.h"
#include "nav/io/nav_json.h"
#include "nav/map_server.h"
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
    "usage: rover plan SCENE [--from X,Y] [--to X,Y] [options] --out DIR\n\n"
    "Plans one path across SCENE (a preset such as 'rocky-2', a scene JSON, or a 'rover terrain\n"
    "build' directory) with the A* of the safe or conservative mode, on\n"
    "  truth      the scene's own surface: slope and step cost of the heights with every rock,\n"
    "             rocks taller than the rover's climbable step lethal (default)\n"
    "  satellite  the orbital view: 1 m, blurred (rocks under ~1 m vanish), slope cost\n"
    "The A* keeps the rover's half-width (from the default rover model) from lethal cells; the\n"
    "path is then B-splined without entering costlier cells. A goal off the map is projected to\n"
    "the best reachable border cell (reported as goal_projected).\n\n"
    "DIR receives plan.json (status, cost, length, expansions, time, raw and smoothed path),\n"
    "plan.png (the map, raw path orange, smoothed path red, start green, goal blue),\n"
    "costmap.json (the grid; --nav2 for Nav2's 0-255 values) and config.json (resolved params).\n"
    "Exit code 0 when a path was found, 1 when not (the status says why), 2 on bad input.\n\n"
    "options:\n"
    "  --from X,Y        start (m; default: the scene's start)\n"
    "  --to X,Y          goal (m; default: the scene's goal)\n"
    "  --map M           truth | satellite (default truth)\n"
    "  --mode M          safe (binary A* on the binarised map) | conservative (cost A*; default)\n"
    "  --resolution M    truth map cell size in metres (default 0.2)\n"
    "  --params FILE     navigation parameters (JSON, keys as in config.json's \"nav\")\n"
    "  --nav2            write costmap.json in Nav2's 0-255 convention\n"
    "  --out DIR         output directory (replaced atomically)\n\n"
    "examples:\n"
    "  rover plan rocky-2 --from 5,40 --to 75,40 --out plans/rocky2\n"
    "  rover plan mixed --map satellite --mode safe --out plans/mixed-sat\n";

struct PlanRequest {
  std::string scene;
  std::optional<Eigen::Vector2d> from, to;
  bool satellite{false};
  nav::Mode mode{nav::Mode::kConservative};
  double resolution_m{0.2};
  std::string params_path;
  bool nav2{false};
  std::string out;
};

PlanRequest ParseRequest(const ParsedArgs& a) {
  PlanRequest r;
  if (a.positional().size() != 1) throw UsageError("expected one SCENE argument");
  r.scene = a.positional()[0];
  if (const auto v = a.GetNumbers("--from", 2)) r.from = Eigen::Vector2d((*v)[0], (*v)[1]);
  if (const auto v = a.GetNumbers("--to", 2)) r.to = Eigen::Vector2d((*v)[0], (*v)[1]);
  const std::string map = a.GetOr("--map", "truth");
  if (map != "truth" && map != "satellite")
    throw UsageError("--map: expected truth or satellite, got '" + map + "'");
  r.satellite = map == "satellite";
  const std::string mode = a.GetOr("--mode", "conservative");
  if (mode != "safe" && mode != "conservative")
    throw UsageError("--mode: expected safe or conservative, got '" + mode + "'");
  r.mode = mode == "safe" ? nav::Mode::kSafe : nav::Mode::kConservative;
  r.resolution_m = a.GetDouble("--resolution", 0.2);
  if (!(r.resolution_m >= 0.02 && r.resolution_m <= 5.0))
    throw UsageError("--resolution: must be in [0.02, 5] m, got " + a.GetOr("--resolution", ""));
  r.params_path = a.GetOr("--params", "");
  r.nav2 = a.Has("--nav2");
  r.out = a.Require("--out");
  return r;
}

}  // namespace

int RunPlan(const std::vector<std::string>& args) {
  const ParsedArgs a = ParseArgs(args, {{"--from"},
                                        {"--to"},
                                        {"--map"},
                                        {"--mode"},
                                        {"--resolution"},
                                        {"--params"},
                                        {"--nav2", false},
                                        {"--out"}});
  if (a.help()) {
    std::printf("%s", kUsage);
    return kExitOk;
  }
  const PlanRequest req = ParseRequest(a);
  const sim::RoverModel rover;
  nav::NavParams params = DefaultNavParams(rover);
  if (!req.params_path.empty()) params = nav::io::LoadNavParams(req.params_path, params);
  const nav::GridModeParams& mode_params =
      req.mode == nav::Mode::kSafe ? params.safe : params.conservative;

  // the map
  const sim::TerrainModel terrain = LoadTerrain(req.scene);
  const Eigen::Vector2d start =
      req.from.value_or(Eigen::Vector2d(terrain.spec.start.x_m, terrain.spec.start.y_m));
  const Eigen::Vector2d goal = req.to.value_or(terrain.spec.goal_m);
  nav::GridMap map;
  if (req.satellite) {
    const nav::GridMap elevation = ElevationWithRocks(terrain, 0.25);
    map = nav::MakeSatelliteMap(elevation, "elevation_m", params.waypoints.satellite);
    nav::AddTraversalCost(&map, "elevation_m", "cost", params.waypoints.cost);
  } else {
    map = TruthCostmap(terrain, rover, req.resolution_m);
  }
  // the safe mode plans on the binarised map, as the map server serves it
  if (req.mode == nav::Mode::kSafe) {
    for (float& c : map.layer("cost"))
      if (c >= 0.0f)
        c = c >= params.map_server.safe_obstacle_cost ? nav::kLethalCost : nav::kFreeCost;
  }

  // plan and smooth
  nav::AStarPlanner planner;
  const auto t0 = std::chrono::steady_clock::now();
  const nav::AStarResult result = planner.Plan(map, "cost", start, goal, mode_params.astar);
  const auto t1 = std::chrono::steady_clock::now();
  nav::SmoothedPath smooth;
  if (result.status == nav::PlanStatus::kFound)
    smooth =
        nav::SmoothPathInFreeSpace(result.path_W, map, planner.factors(), mode_params.smoothing);
  const auto t2 = std::chrono::steady_clock::now();
  const double plan_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  const double smooth_ms = std::chrono::duration<double, std::milli>(t2 - t1).count();

  // report
  nlohmann::json report = nav::io::AStarResultToJson(result);
  report["scene"] = terrain.spec.name;
  report["map"] = req.satellite ? "satellite" : "truth";
  report["mode"] = nav::ToString(req.mode);
  report["start_W"] = {start.x(), start.y()};
  report["goal_W"] = {goal.x(), goal.y()};
  report["plan_ms"] = plan_ms;
  report["smooth_ms"] = smooth_ms;
  report["smoothed"] = smooth.smoothed;
  report["smoothed_length_m"] = nav::PathLength(smooth.path_W);
  report["smoothed_max_curvature_per_m"] = smooth.max_curvature_per_m;
  report["smoothed_path_W"] = nav::io::PathToJson(smooth.path_W);
  report["map_geometry"] = {{"resolution_m", map.resolution_m()},
                            {"size", {map.size_x(), map.size_y()}},
                            {"origin_m", {map.origin_W().x(), map.origin_W().y()}}};
  nlohmann::json config;
  config["scene"] = req.scene;
  config["nav"] = nav::io::ToJson(params);
  config["truth_cost"] = nav::io::ToJson(TruthCostParams(rover));
  config["resolution_m"] = req.resolution_m;

  const int scale = ScaleFor(map);
  Image8 image = CostImage(map, "cost", scale);
  DrawPath(map, scale, result.path_W, {255, 150, 0}, 1, &image);
  DrawPath(map, scale, smooth.path_W, {220, 0, 0}, 2, &image);
  DrawDot(map, scale, start, 2 + scale, {0, 170, 0}, &image);
  DrawDot(map, scale, goal, 2 + scale, {0, 80, 255}, &image);

  StagedDirectory dir(req.out);
  WriteFileAtomic((dir.path() / "plan.json").string(), report.dump(2) + "\n");
  WriteImage((dir.path() / "plan.png").string(), image);
  WriteFileAtomic(
      (dir.path() / "costmap.json").string(),
      nav::io::CostGridToJson(
          map, "cost", req.nav2 ? nav::io::CostEncoding::kNav2 : nav::io::CostEncoding::kOccupancy)
              .dump() +
          "\n");
  WriteFileAtomic((dir.path() / "config.json").string(), config.dump(2) + "\n");
  dir.Commit();

  std::printf("%s: %s, %.1f m (smoothed %.1f m), cost %.1f, %d expansions, A* %.1f ms%s -> %s\n",
              terrain.spec.name.c_str(), nav::ToString(result.status),
              nav::PathLength(result.path_W), nav::PathLength(smooth.path_W), result.cost,
              result.expansions, plan_ms,
              result.goal_projected ? ", goal projected to the border" : "", req.out.c_str());
  return result.status == nav::PlanStatus::kFound ? kExitOk : kExitFailed;
}

}  // namespace rover::tools
