// `rover map`: the local perception maps at one pose of a scene — the safe mode's obstacle grid,
// the conservative mode's elevation map or its traversal cost — from the simulated lidar or depth
// camera, with the geometric classifier's metrics and a check against the scene's ground truth.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "nav/io/json_archive.h"
#include "perception/elevation_map.h"
#include "perception/geometric_classifier.h"
#include "perception/octomap/obstacle_mapper.h"
#include "perception/traversability_cost.h"
#include "sim/world.h"
#include "tools/atomic_file.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/image_io.h"
#include "tools/perception_setup.h"
#include "tools/scene_loader.h"

namespace rover::tools {

namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: rover map SCENE --pose X,Y,YAW --kind obstacle|elevation|cost [options] --out DIR\n\n"
    "Builds one local perception map with the rover standing on SCENE (a preset such as\n"
    "'rocky-2', a scene JSON, or a 'rover terrain build' directory) at X, Y (m), heading YAW\n"
    "(rad, counter-clockwise from east), from the simulated range sensor (ray cast in Bullet):\n"
    "  obstacle   the safe mode's 20 x 20 m grid at 0.5 m (OctoMap; 0 free, 90 a rock above the\n"
    "             climbable step but below the belly, 100 a rock above the belly or a pit,\n"
    "             -1 unknown)\n"
    "  elevation  the conservative mode's 20 x 20 m elevation map at 0.1 m (metres, NaN none)\n"
    "  cost       its traversal cost (0..100 from slope, step, roughness; -1 unknown)\n"
    "The geometric classifier (the paper's baseline) runs on the elevation map of the same "
    "clouds.\n"
    "Rover limits come from the default rover model (sim/rover_model.h).\n\n"
    "DIR receives map.png (colour), map.json (resolution, origin, every layer row by row, row 0\n"
    "the southern row; null = no data), map.csv (one line per cell), classifier.json (Table I\n"
    "metrics and the assessment), truth.json (rocks within 10 m above the climbable step and\n"
    "whether they were marked, false occupied cells; obstacle kind) and config.json (the resolved\n"
    "parameters).\n\n"
    "options:\n"
    "  --pose X,Y,YAW         rover position (m) and heading (rad)\n"
    "  --kind K               obstacle | elevation | cost\n"
    "  --sensor S             lidar | depth (default: lidar for obstacle, depth otherwise)\n"
    "  --turns N              scan at N headings turning in place (default 1 for the lidar, 4\n"
    "                         for the depth camera: its 87 deg field of view covers the circle)\n"
    "  --scans N              clouds per heading (default 1)\n"
    "  --approach M           also scan every 0.2 m along the last M metres driven straight to\n"
    "                         the pose (what a map holds on arrival; default 0)\n"
    "  --seed N               sensor noise seed (default 1)\n"
    "  --classifier FILE      geometric classifier thresholds (default\n"
    "                         assets/perception/geometric_classifier.json)\n"
    "  --out DIR              output directory (replaced atomically)\n\n"
    "examples:\n"
    "  rover map rocky-2 --pose 40,40,0 --kind obstacle --out maps/rocky2-obstacle\n"
    "  rover map challenging-1 --pose 20,20,0.785 --kind cost --sensor depth --out maps/ch1-cost\n";

enum class MapKind { kObstacle, kElevation, kCost };

struct MapRequest {
  std::string scene;
  double x_m{0}, y_m{0}, yaw_rad{0};
  MapKind kind{MapKind::kObstacle};
  RangeSensor sensor{RangeSensor::kLidar};
  int turns{1};
  int scans{1};
  double approach_m{0.0};
  std::uint64_t seed{1};
  std::string classifier_path;
  std::string out;
};

MapRequest ParseRequest(const ParsedArgs& a) {
  MapRequest r;
  if (a.positional().size() != 1) throw UsageError("expected one SCENE argument");
  r.scene = a.positional()[0];
  const auto pose = a.GetNumbers("--pose", 3);
  if (!pose) throw UsageError("--pose: required (X,Y,YAW)");
  r.x_m = (*pose)[0], r.y_m = (*pose)[1], r.yaw_rad = (*pose)[2];
  const std::string kind = a.Require("--kind");
  if (kind == "obstacle") {
    r.kind = MapKind::kObstacle;
  } else if (kind == "elevation") {
    r.kind = MapKind::kElevation;
  } else if (kind == "cost") {
    r.kind = MapKind::kCost;
  } else {
    throw UsageError("--kind: expected obstacle, elevation or cost, got '" + kind + "'");
  }
  const std::string sensor = a.GetOr("--sensor", r.kind == MapKind::kObstacle ? "lidar" : "depth");
  if (sensor == "lidar") {
    r.sensor = RangeSensor::kLidar;
  } else if (sensor == "depth") {
    r.sensor = RangeSensor::kDepth;
  } else {
    throw UsageError("--sensor: expected lidar or depth, got '" + sensor + "'");
  }
  r.turns = a.GetInt("--turns", r.sensor == RangeSensor::kLidar ? 1 : 4);
  if (r.turns < 1 || r.turns > 36) throw UsageError("--turns: must be in [1, 36]");
  r.scans = a.GetInt("--scans", 1);
  if (r.scans < 1 || r.scans > 100) throw UsageError("--scans: must be in [1, 100]");
  r.approach_m = a.GetDouble("--approach", 0.0);
  if (!(r.approach_m >= 0.0 && r.approach_m <= 50.0))
    throw UsageError("--approach: must be in [0, 50] m");
  const int seed = a.GetInt("--seed", 1);
  if (seed < 0) throw UsageError("--seed: must be >= 0");
  r.seed = static_cast<std::uint64_t>(seed);
  r.classifier_path = a.GetOr("--classifier", "");
  r.out = a.Require("--out");
  return r;
}

// colours --------------------------------------------------------------------------------------

struct Rgb {
  std::uint8_t r, g, b;
};

Rgb Lerp(Rgb a, Rgb b, double t) {
  t = std::clamp(t, 0.0, 1.0);
  return {static_cast<std::uint8_t>(a.r + (b.r - a.r) * t),
          static_cast<std::uint8_t>(a.g + (b.g - a.g) * t),
          static_cast<std::uint8_t>(a.b + (b.b - a.b) * t)};
}

Rgb HeightColour(double t) {  // blue → teal → green → yellow → white
  static const Rgb stops[] = {
      {40, 40, 150}, {30, 140, 160}, {60, 170, 70}, {230, 210, 60}, {250, 250, 250}};
  t = std::clamp(t, 0.0, 1.0) * 4.0;
  const int i = std::min(3, static_cast<int>(t));
  return Lerp(stops[i], stops[i + 1], t - i);
}

Rgb CostColour(float c) {
  if (c == nav::kUnknownCost) return {70, 70, 70};
  if (c >= nav::kLethalCost) return {110, 0, 0};
  return c < 50 ? Lerp({30, 170, 40}, {235, 215, 40}, c / 50.0)
                : Lerp({235, 215, 40}, {225, 50, 30}, (c - 50) / 49.0);
}

Rgb OccupancyColour(float v) {  // unknown grey, free light, step orange, body-lethal red
  if (v == nav::kUnknownCost) return {70, 70, 70};
  if (v >= nav::kLethalCost) return {220, 40, 40};
  return v > 0.0f ? Rgb{240, 150, 30} : Rgb{205, 205, 205};
}

// The layer as an image, north up, each cell a square of `scale` pixels; the rover's cell blue.
Image8 Paint(const nav::GridMap& grid, const std::string& layer, MapKind kind,
             const Eigen::Vector2d& p_WR) {
  const int scale = std::max(1, 400 / std::max(grid.size_x(), grid.size_y()));
  Image8 image;
  image.width = grid.size_x() * scale;
  image.height = grid.size_y() * scale;
  image.channels = 3;
  image.data.assign(static_cast<std::size_t>(image.width) * image.height * 3, 0);
  const auto& values = grid.layer(layer);
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (float v : values)
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  const auto rover_cell = grid.CellOf(p_WR);
  for (int iy = 0; iy < grid.size_y(); ++iy) {
    for (int ix = 0; ix < grid.size_x(); ++ix) {
      const float v = values[grid.Index(ix, iy)];
      Rgb c{0, 0, 0};
      if (kind == MapKind::kObstacle) {
        c = OccupancyColour(v);
      } else if (kind == MapKind::kCost) {
        c = CostColour(v);
      } else if (std::isfinite(v)) {
        c = HeightColour(hi > lo ? (v - lo) / (hi - lo) : 0.5);
      }
      if (rover_cell && *rover_cell == Eigen::Vector2i(ix, iy)) c = {40, 90, 240};
      for (int py = 0; py < scale; ++py) {
        const int row = (grid.size_y() - 1 - iy) * scale + py;  // north up
        for (int px = 0; px < scale; ++px) {
          std::uint8_t* p =
              &image.data[(static_cast<std::size_t>(row) * image.width + ix * scale + px) * 3];
          p[0] = c.r, p[1] = c.g, p[2] = c.b;
        }
      }
    }
  }
  return image;
}

nlohmann::json Number(float v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(); }

nlohmann::json GridJson(const nav::GridMap& grid, const std::string& main_layer) {
  nlohmann::json j;
  j["resolution_m"] = grid.resolution_m();
  j["origin_W"] = {grid.origin_W().x(), grid.origin_W().y()};
  j["size_x"] = grid.size_x();
  j["size_y"] = grid.size_y();
  j["main_layer"] = main_layer;
  j["row_order"] =
      "rows[iy][ix], iy = 0 is the southern row; cell (ix, iy) centre = origin + "
      "(ix + 0.5, iy + 0.5) * resolution";
  for (const auto& name : grid.layer_names()) {
    nlohmann::json rows = nlohmann::json::array();
    for (int iy = 0; iy < grid.size_y(); ++iy) {
      nlohmann::json row = nlohmann::json::array();
      for (int ix = 0; ix < grid.size_x(); ++ix) row.push_back(Number(grid.at(name, {ix, iy})));
      rows.push_back(std::move(row));
    }
    j["layers"][name] = std::move(rows);
  }
  return j;
}

std::string GridCsv(const nav::GridMap& grid) {
  std::ostringstream os;
  os.precision(6);
  const auto names = grid.layer_names();
  os << "ix,iy,x_m,y_m";
  for (const auto& n : names) os << ',' << n;
  os << '\n';
  for (int iy = 0; iy < grid.size_y(); ++iy) {
    for (int ix = 0; ix < grid.size_x(); ++ix) {
      const Eigen::Vector2d c = grid.CenterOf({ix, iy});
      os << ix << ',' << iy << ',' << c.x() << ',' << c.y();
      for (const auto& n : names) {
        const float v = grid.at(n, {ix, iy});
        os << ',';
        if (std::isfinite(v)) os << v;
      }
      os << '\n';
    }
  }
  return os.str();
}

// The radius of a rock's footprint at its widest (irregular hulls reach past the mean diameter).
double OuterRadius(const sim::Rock& rock) {
  double r = 0.5 * rock.diameter_m;
  for (const auto& v : rock.footprint_R) r = std::max(r, v.norm());
  return r;
}

// Rocks within 10 m taller than the climbable step: marked when an occupied cell (either level)
// overlaps the footprint; those above the body clearance should meet a 100 cell. Occupied cells
// not overlapping any rock, pit, crack or crater rim are false.
nlohmann::json ObstacleTruth(const sim::TerrainModel& terrain, const nav::GridMap& grid,
                             const Eigen::Vector2d& p_WR,
                             const perception::ObstacleMapParams& params, double climbable_step_m) {
  // the hazard is a rock the wheels cannot climb; the map flags from a lower height (a margin)
  const double hazard_height_m = climbable_step_m;
  const double half_diag = 0.5 * std::sqrt(2.0) * grid.resolution_m();
  const auto& occ = grid.layer("occupancy");
  // the largest occupancy of a cell overlapping the disc
  const auto overlap = [&](const Eigen::Vector2d& c, double radius) {
    float most = 0.0f;
    for (int i = 0; i < grid.num_cells(); ++i)
      if (occ[i] > most && (grid.CenterOf(grid.CellOfIndex(i)) - c).norm() <= radius + half_diag)
        most = occ[i];
    return most;
  };
  nlohmann::json rocks = nlohmann::json::array();
  int tall = 0, marked = 0, above_body = 0, marked_lethal = 0;
  for (const auto& rock : terrain.rocks) {
    const Eigen::Vector2d c = rock.center_W.head<2>();
    if ((c - p_WR).norm() > 10.0 || rock.height_m <= hazard_height_m) continue;
    const float most = overlap(c, OuterRadius(rock));
    const bool hit = most > 0.0f;
    const bool body = rock.height_m > params.body_clearance_m;
    ++tall;
    marked += hit;
    above_body += body;
    marked_lethal += body && most == nav::kLethalCost;
    rocks.push_back({{"id", rock.id},
                     {"x_m", c.x()},
                     {"y_m", c.y()},
                     {"height_m", rock.height_m},
                     {"diameter_m", rock.diameter_m},
                     {"above_body_clearance", body},
                     {"marked", hit},
                     {"max_occupancy", most}});
  }
  // an occupied cell is explained by any rock (any height: the plane fit sees its flank), pit,
  // crack or crater near it
  int known = 0, occupied = 0, unexplained = 0;
  nlohmann::json unexplained_cells = nlohmann::json::array();
  for (int i = 0; i < grid.num_cells(); ++i) {
    if (occ[i] == nav::kUnknownCost) continue;
    ++known;
    if (occ[i] <= 0.0f) continue;
    ++occupied;
    const Eigen::Vector2d c = grid.CenterOf(grid.CellOfIndex(i));
    bool explained = false;
    for (const auto& rock : terrain.rocks)
      explained =
          explained || (rock.center_W.head<2>() - c).norm() <= OuterRadius(rock) + half_diag;
    for (const auto& pit : terrain.pits)
      explained = explained || (pit.center_m - c).norm() <= 0.5 * pit.diameter_m + half_diag;
    for (const auto& crater : terrain.craters)
      explained = explained || (crater.center_m - c).norm() <= 0.6 * crater.diameter_m + half_diag;
    for (const auto& crack : terrain.cracks)
      for (std::size_t k = 0; k + 1 < crack.polyline_m.size() && !explained; ++k) {
        const Eigen::Vector2d a = crack.polyline_m[k], b = crack.polyline_m[k + 1];
        const double t =
            std::clamp((c - a).dot(b - a) / std::max(1e-12, (b - a).squaredNorm()), 0.0, 1.0);
        explained = (a + t * (b - a) - c).norm() <= 0.5 * crack.width_m + half_diag;
      }
    if (!explained) {
      ++unexplained;
      double nearest = std::numeric_limits<double>::infinity();
      for (const auto& rock : terrain.rocks)
        nearest = std::min(nearest, (rock.center_W.head<2>() - c).norm() - OuterRadius(rock));
      unexplained_cells.push_back({{"x_m", c.x()},
                                   {"y_m", c.y()},
                                   {"rise_m", Number(grid.layer("rise_m")[i])},
                                   {"sink_m", Number(grid.layer("sink_m")[i])},
                                   {"nearest_rock_edge_m", nearest}});
    }
  }
  nlohmann::json j;
  j["hazard_height_m"] = hazard_height_m;
  j["detection_height_m"] = params.hazard_height_m;
  j["body_clearance_m"] = params.body_clearance_m;
  j["tall_rocks_within_10m"] = tall;
  j["tall_rocks_marked"] = marked;
  j["recall"] = tall > 0 ? nlohmann::json(double(marked) / tall) : nlohmann::json();
  j["rocks_above_body_clearance"] = above_body;
  j["rocks_above_body_clearance_marked_100"] = marked_lethal;
  j["known_cells"] = known;
  j["occupied_cells"] = occupied;
  j["unexplained_occupied_cells"] = unexplained;
  j["false_occupied_fraction"] = known > 0 ? double(unexplained) / known : 0.0;
  j["rocks"] = std::move(rocks);
  j["unexplained_cells"] = std::move(unexplained_cells);
  return j;
}

nlohmann::json ClassifierJson(const perception::GeometricClassification& c) {
  nlohmann::json j;
  j["metrics"] = nav::io::ToJson(c.metrics);
  if (perception::Ok(c.result)) {
    const auto& a = std::get<perception::TerrainAssessment>(c.result);
    j["terrain"] = nav::ToString(a.terrain);
    j["rock_complexity"] = a.rock_complexity;
    j["slope_complexity"] = a.slope_complexity;
    j["rationale"] = a.rationale;
    j["source"] = a.source;
  } else {
    j["error"] = std::get<perception::ClassifierError>(c.result).reason;
  }
  return j;
}

}  // namespace

int RunMap(const std::vector<std::string>& args) {
  const ParsedArgs a = ParseArgs(args, {{"--pose"},
                                        {"--kind"},
                                        {"--sensor"},
                                        {"--approach"},
                                        {"--turns"},
                                        {"--scans"},
                                        {"--seed"},
                                        {"--classifier"},
                                        {"--out"}});
  if (a.help()) {
    std::printf("%s", kUsage);
    return kExitOk;
  }
  const MapRequest req = ParseRequest(a);
  const perception::GeometricClassifierParams classifier_params =
      LoadGeometricClassifierParams(req.classifier_path);
  const sim::TerrainModel terrain = LoadTerrain(req.scene);
  const Eigen::Vector2d p_xy(req.x_m, req.y_m);
  if (!(req.x_m >= 0 && req.y_m >= 0 && req.x_m <= terrain.spec.size_x_m &&
        req.y_m <= terrain.spec.size_y_m))
    throw UsageError("--pose: " + std::to_string(req.x_m) + "," + std::to_string(req.y_m) +
                     " is off the scene (0..size_x_m " + std::to_string(terrain.spec.size_x_m) +
                     ", 0..size_y_m " + std::to_string(terrain.spec.size_y_m) + ")");

  // the rover standing at the pose, its sensors' clouds
  const sim::RoverModel model;
  const sim::World world(terrain, model, sim::WorldParams{},
                         sim::Pose2Spec{req.x_m, req.y_m, req.yaw_rad});
  const Eigen::Isometry3d X_WR = world.state().X_WR;
  std::mt19937_64 rng(req.seed);
  std::vector<SensorCloud> clouds;
  for (const auto& X : ApproachPoses(terrain, X_WR, req.approach_m, 0.2)) {
    // on the way in one cloud per pose; the full set of headings at the pose itself
    const bool last = X.translation() == X_WR.translation();
    for (auto& c :
         ScanAtPose(world, model, X, req.sensor, last ? req.turns : 1, last ? req.scans : 1, rng))
      clouds.push_back(std::move(c));
  }

  const perception::RoverLimits limits = RoverLimitsFromModel(model);
  const perception::ObstacleMapParams obstacle_params = ObstacleMapParamsFromModel(model);
  perception::ElevationMapParams elevation_params;
  perception::TraversabilityCostParams cost_params;
  cost_params.limits = limits;

  // the elevation map always (the classifier needs it), the requested map on top
  perception::ElevationMap elevation(elevation_params);
  elevation.MoveTo(X_WR.translation().head<2>());
  int points = 0, rays = 0;
  for (const auto& c : clouds) {
    elevation.Update(c.points_L, c.X_WL);
    points += static_cast<int>(c.points_L.size());
    rays += c.rays;
  }
  const nav::GridMap elevation_grid = elevation.ToGridMap();
  const perception::GeometricClassification classification = perception::ClassifyGeometric(
      elevation_grid, X_WR.translation().head<2>(), classifier_params);

  nav::GridMap grid;
  std::string layer;
  nlohmann::json truth;
  if (req.kind == MapKind::kObstacle) {
    perception::ObstacleMapper mapper(obstacle_params);
    for (const auto& c : clouds) mapper.Insert(c.points_L, c.X_WL);
    grid = mapper.Extract(X_WR.translation());
    layer = "occupancy";
    truth = ObstacleTruth(terrain, grid, X_WR.translation().head<2>(), obstacle_params,
                          model.suspension.max_step_m);
  } else if (req.kind == MapKind::kElevation) {
    grid = elevation_grid;
    layer = "elevation_m";
  } else {
    grid = perception::ComputeTraversabilityCost(elevation_grid, cost_params);
    layer = "cost";
  }

  // outputs, all or nothing
  nlohmann::json config;
  config["scene"] = req.scene;
  config["pose"] = {{"x_m", req.x_m}, {"y_m", req.y_m}, {"yaw_rad", req.yaw_rad}};
  config["X_WR_translation"] = {X_WR.translation().x(), X_WR.translation().y(),
                                X_WR.translation().z()};
  config["sensor"] = req.sensor == RangeSensor::kLidar ? "lidar" : "depth";
  config["sensor_spec"] = req.sensor == RangeSensor::kLidar ? nav::io::ToJson(model.lidar)
                                                            : nav::io::ToJson(model.depth_camera);
  config["turns"] = req.turns;
  config["scans"] = req.scans;
  config["approach_m"] = req.approach_m;
  config["seed"] = req.seed;
  config["rover_limits"] = nav::io::ToJson(limits);
  config["obstacle_map"] = nav::io::ToJson(obstacle_params);
  config["elevation_map"] = nav::io::ToJson(elevation_params);
  config["traversability_cost"] = nav::io::ToJson(cost_params);
  config["geometric_classifier"] = nav::io::ToJson(classifier_params);
  StagedDirectory dir(req.out);
  WriteImage((dir.path() / "map.png").string(),
             Paint(grid, layer, req.kind, X_WR.translation().head<2>()));
  WriteFileAtomic((dir.path() / "map.json").string(), GridJson(grid, layer).dump() + "\n");
  WriteFileAtomic((dir.path() / "map.csv").string(), GridCsv(grid));
  WriteFileAtomic((dir.path() / "classifier.json").string(),
                  ClassifierJson(classification).dump(2) + "\n");
  if (!truth.is_null()) WriteFileAtomic((dir.path() / "truth.json").string(), truth.dump(2) + "\n");
  WriteFileAtomic((dir.path() / "config.json").string(), config.dump(2) + "\n");
  dir.Commit();

  // summary
  int known = 0, marked = 0, step = 0;
  for (float v : grid.layer(layer)) {
    known += std::isfinite(v) && v != nav::kUnknownCost;
    marked += v == nav::kLethalCost;
    step += req.kind == MapKind::kObstacle && v > 0.0f && v < nav::kLethalCost;
  }
  std::printf("%s: %d clouds, %d returns of %d rays; %s map %dx%d at %.2f m: %d known cells",
              req.scene.c_str(), static_cast<int>(clouds.size()), points, rays, layer.c_str(),
              grid.size_x(), grid.size_y(), grid.resolution_m(), known);
  if (req.kind != MapKind::kElevation) std::printf(", %d lethal", marked);
  if (req.kind == MapKind::kObstacle) std::printf(", %d step (wheels only)", step);
  std::printf("\n");
  if (!truth.is_null())
    std::printf(
        "truth: %d of %d rocks taller than %.2f m within 10 m marked; %d of %d known cells "
        "occupied without a hazard under them\n",
        truth["tall_rocks_marked"].get<int>(), truth["tall_rocks_within_10m"].get<int>(),
        model.suspension.max_step_m, truth["unexplained_occupied_cells"].get<int>(), known);
  const auto& m = classification.metrics;
  std::printf(
      "geometric classifier: %s (rock cells %d, mean slope %.2f deg, slope variance %.1f "
      "deg2, %d of %d cells known)\n",
      perception::Ok(classification.result)
          ? nav::ToString(std::get<perception::TerrainAssessment>(classification.result).terrain)
          : "no answer",
      m.rock_cells, m.mean_slope_deg, m.slope_variance_deg2, m.known_cells, m.region_cells);
  std::printf("wrote %s\n", req.out.c_str());
  return kExitOk;
}

}  // namespace rover::tools
