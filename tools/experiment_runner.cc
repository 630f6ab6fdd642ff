#include "tools/experiment_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <random>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "nav/efficient_guard.h"
#include "nav/io/json_archive.h"
#include "nav/map_server.h"
#include "nav/nav_params.h"
#include "nav/navigator.h"
#include "nav/pose2.h"
#include "nav/route_view.h"
#include "nav/validate.h"
#include "nav/waypoints.h"
#include "perception/elevation_map.h"
#include "perception/scan_registration.h"
#include "perception/image/image_classifier.h"
#include "perception/octomap/obstacle_mapper.h"
#include "perception/oracle_classifier.h"
#include "perception/traversability_cost.h"
#include "sim/depth_camera.h"
#include "sim/lidar.h"
#include "sim/render/camera.h"
#include "sim/rover_sim.h"
#include "sim/terrain/rock_field.h"
#include "tools/atomic_file.h"
#include "tools/classifier_setup.h"
#include "tools/image_io.h"
#include "tools/nav_drawing.h"
#include "tools/perception_setup.h"
#include "tools/pose_fix.h"
#include "tools/rover_model_io.h"
#include "tools/scene_loader.h"
#include "tools/truth_map.h"

namespace rover::tools {
namespace fs = std::filesystem;
using nlohmann::json;

void RunnerParams::Validate() const {
  nav::CheckRange("control_rate_hz", control_rate_hz, 1.0, 100.0);
  nav::CheckRange("obstacle_map_rate_hz", obstacle_map_rate_hz, 0.05, 20.0);
  nav::CheckRange("elevation_map_rate_hz", elevation_map_rate_hz, 0.05, 20.0);
  nav::CheckRange("local_map_size_m", local_map_size_m, 5.0, 200.0);
  nav::CheckRange("image_latency_s", image_latency_s, 0.0, 60.0);
  nav::CheckRange("geometric_latency_s", geometric_latency_s, 0.0, 60.0);
  nav::CheckRange("oracle_latency_s", oracle_latency_s, 0.0, 60.0);
  nav::CheckRange("goal_tolerance_m", goal_tolerance_m, 0.1, 50.0);
  nav::CheckRange("timeout_s", timeout_s, 0.0, 1e6);
  nav::CheckRange("stuck_end_s", stuck_end_s, 1.0, 600.0);
}

namespace {

// the two wheel tracks (nav/straddle.h geometry) of a rover at X_WR, as closed outlines
std::vector<nav::Path2> TrackOutlines(const Eigen::Isometry3d& X_WR, const nav::StraddleParams& p) {
  const Eigen::Vector2d c = X_WR.translation().head<2>();
  const Eigen::Vector3d x3 = X_WR.linear().col(0);
  const Eigen::Vector2d ax = Eigen::Vector2d(x3.x(), x3.y()).normalized();
  const Eigen::Vector2d ay(-ax.y(), ax.x());
  std::vector<nav::Path2> out;
  for (const double side : {-1.0, 1.0}) {
    const Eigen::Vector2d m = c + side * 0.5 * p.track_m * ay;
    const double l = 0.5 * p.length_m, w = 0.5 * p.wheel_width_m + p.margin_m;
    out.push_back({m + l * ax + w * ay, m - l * ax + w * ay, m - l * ax - w * ay,
                   m + l * ax - w * ay, m + l * ax + w * ay});
  }
  return out;
}

/// Everything a run's config.json may override; the resolved copy is written beside the results.
struct RunConfig {
  RunnerParams runner;
  nav::NavParams nav;
  perception::ObstacleMapParams obstacle_map;
  perception::ElevationMapParams elevation_map;
  perception::TraversabilityCostParams cost;
  perception::ScanRegistrationParams registration;
  perception::OdometryScaleParams odometry_scale;

  template <class A>
  void Serialize(A* a) {
    a->Visit("runner", &runner);
    a->Visit("nav", &nav);
    a->Visit("obstacle_map", &obstacle_map);
    a->Visit("elevation_map", &elevation_map);
    a->Visit("cost", &cost);
    a->Visit("registration", &registration);
    a->Visit("odometry_scale", &odometry_scale);
  }
  void Validate() const {
    nav::ValidateNested("runner", runner);
    nav::ValidateNested("nav", nav);
    nav::ValidateNested("obstacle_map", obstacle_map);
    nav::ValidateNested("elevation_map", elevation_map);
    nav::ValidateNested("cost", cost);
    nav::ValidateNested("registration", registration);
    nav::ValidateNested("odometry_scale", odometry_scale);
  }
};

enum class ClassifierKind { kNone, kImage, kVlm, kGeometric, kOracle };

ClassifierKind ParseClassifier(const std::string& name) {
  if (name == "image") return ClassifierKind::kImage;
  if (name == "vlm") return ClassifierKind::kVlm;
  if (name == "geometric") return ClassifierKind::kGeometric;
  if (name == "oracle") return ClassifierKind::kOracle;
  throw std::invalid_argument("--classifier: expected image, vlm, geometric or oracle, got '" +
                              name + "'");
}

bool EndsRun(sim::HazardKind k) {
  return k == sim::HazardKind::kRockStrike || k == sim::HazardKind::kRockStep ||
         k == sim::HazardKind::kBellyContact || k == sim::HazardKind::kTipOver ||
         k == sim::HazardKind::kOutOfMap;
}

// the sensor pose as navigation believes it: the estimated rover pose times the mount
Eigen::Isometry3d BelievedSensorPose(const Eigen::Isometry3d& X_WR_true,
                                     const Eigen::Isometry3d& X_WR_est,
                                     const Eigen::Isometry3d& X_WL_true) {
  return X_WR_est * (X_WR_true.inverse() * X_WL_true);
}

ModeSplit& SplitOf(RunMetrics& m, nav::Mode mode) {
  return mode == nav::Mode::kEfficient ? m.efficient
         : mode == nav::Mode::kSafe    ? m.safe
                                       : m.conservative;
}
ClassExposure& ExposureOf(RunMetrics& m, nav::Mode mode) {
  return mode == nav::Mode::kEfficient ? m.efficient_exposure
         : mode == nav::Mode::kSafe    ? m.safe_exposure
                                       : m.conservative_exposure;
}

/// Rocks a rover cannot climb, bucketed for the clearance metric.
class HazardRocks {
 public:
  HazardRocks(const sim::TerrainModel& terrain, double min_height_m) : cell_(5.0) {
    for (const auto& r : terrain.rocks) {
      if (r.height_m < min_height_m) continue;
      const Eigen::Vector2d c = r.center_W.head<2>();
      buckets_[Key(c)].push_back({c, sim::FootprintRadius(r)});
    }
  }
  /// Distance from a disc of radius `radius_m` at p to the nearest such rock's footprint circle
  /// (negative when they overlap); +inf when none is within 20 m.
  double Clearance(const Eigen::Vector2d& p, double radius_m) const {
    double best = std::numeric_limits<double>::infinity();
    const long x0 = static_cast<long>(std::floor(p.x() / cell_)),
               y0 = static_cast<long>(std::floor(p.y() / cell_));
    for (long dx = -4; dx <= 4; ++dx)
      for (long dy = -4; dy <= 4; ++dy) {
        const auto it = buckets_.find(((x0 + dx) << 32) ^ (y0 + dy));
        if (it == buckets_.end()) continue;
        for (const auto& [c, r] : it->second) best = std::min(best, (c - p).norm() - r - radius_m);
      }
    return best;
  }

 private:
  long Key(const Eigen::Vector2d& p) const {
    return (static_cast<long>(std::floor(p.x() / cell_)) << 32) ^
           static_cast<long>(std::floor(p.y() / cell_));
  }
  double cell_;
  std::unordered_map<long, std::vector<std::pair<Eigen::Vector2d, double>>> buckets_;
};

/// A classification requested at one time and applied when its latency has passed.
struct PendingClassification {
  double requested_s{0.0};
  double apply_s{0.0};
  std::optional<nav::TerrainClass> terrain;
  std::string source;
  std::string error;
  std::optional<nav::TerrainClass> truth;
  double latency_s{0.0};
  int frame{-1};
  bool view_covers_route{true};  ///< the image saw the route ahead (nav/route_view.h)
  double pan_rad{0.0};           ///< the mast's pan from the body's heading (nav::AimAtRoute)
};

std::string Fmt(double v, int digits = 4) {
  std::ostringstream os;
  os.precision(digits);
  os << std::fixed << v;
  return os.str();
}

const char* ClassName(std::optional<nav::TerrainClass> c) { return c ? nav::ToString(*c) : ""; }

std::optional<nav::TerrainClass> ToNavClass(std::optional<sim::GroundClass> g) {
  if (!g) return std::nullopt;
  return static_cast<nav::TerrainClass>(static_cast<int>(*g));
}

}  // namespace

RunMetrics RunTraverse(const RunRequest& req, const ProgressFn& progress) {
  const auto wall0 = std::chrono::steady_clock::now();
  // --- what to run ---
  const bool multi = req.mode == "multi";
  std::optional<nav::Mode> fixed_mode;
  if (!multi) {
    fixed_mode = nav::ModeFromString(req.mode);
    if (!fixed_mode)
      throw std::invalid_argument("--mode: expected efficient, safe, conservative or multi, got '" +
                                  req.mode + "'");
  }
  if (req.pose != "estimated" && req.pose != "truth")
    throw std::invalid_argument("--pose: expected truth or estimated, got '" + req.pose + "'");
  const bool pose_truth = req.pose == "truth";
  const ClassifierKind classifier = multi ? ParseClassifier(req.classifier) : ClassifierKind::kNone;
  const sim::TerrainModel terrain = LoadTerrain(req.scene);
  const sim::RoverModel model = LoadRoverModel(req.rover);

  RunConfig cfg;
  cfg.nav = DefaultNavParams(model);
  const perception::RoverLimits limits = RoverLimitsFromModel(model);
  cfg.cost.limits = limits;
  cfg.obstacle_map = ObstacleMapParamsFromModel(model, cfg.obstacle_map);
  // one "step" level in the global map for both map-based modes: the obstacle grid marks a rock
  // a wheel must not touch at the costmap's straddle cost, so that after a switch to the
  // conservative mode the rocks the safe mode mapped stay out of the tracks (at the grid's
  // default 90 they would read as merely costly ground), and the other way round
  cfg.obstacle_map.step_occupancy = static_cast<int>(perception::kStraddleCost);
  // the safe mode straddles the obstacle grid's "step" cells (between the wheels, under the belly)
  cfg.nav.safe.astar.straddle.obstacle_cost = cfg.obstacle_map.step_occupancy;
  cfg.nav.map_server.safe_straddle_cost = cfg.obstacle_map.step_occupancy;
  // and the conservative mode the costmap's step-only cells
  cfg.cost.body_clearance_m = model.chassis.ground_clearance_m;
  cfg.nav.conservative.astar.straddle.obstacle_cost = perception::kStraddleCost;
  if (fixed_mode) {
    cfg.nav.manager.initial_mode = *fixed_mode;
    cfg.nav.manager.allow_escalation = false;
    // a safe mode alone has no safer mode to hand a walled-in place to: it recovers itself
    if (*fixed_mode == nav::Mode::kSafe) cfg.nav.safe = nav::WithOwnRecoveries(cfg.nav.safe);
  }
  if (!req.config_path.empty()) {
    cfg = nav::io::LoadJsonFile<RunConfig>(req.config_path, cfg);
  } else {
    cfg.Validate();
  }
  const RunnerParams& rp = cfg.runner;

  // --- waypoints: the scene's own, else from the satellite map ---
  const auto& spec = terrain.spec;
  const Eigen::Vector2d start(spec.start.x_m, spec.start.y_m);
  std::vector<Eigen::Vector2d> waypoints;
  if (!spec.waypoints_m.empty()) {
    waypoints = nav::ManualWaypoints(spec.waypoints_m, spec.goal_m);
  } else {
    const nav::GridMap fine = ElevationWithRocks(terrain, 0.5);
    const nav::WaypointPlan plan =
        nav::PlanWaypoints(fine, "elevation_m", start, spec.goal_m, cfg.nav.waypoints);
    if (plan.status != nav::PlanStatus::kFound)
      throw std::runtime_error(req.scene +
                               ": no waypoint route from start to goal on the satellite map");
    waypoints = plan.waypoints_W;
  }
  double route_length = 0.0;
  {
    Eigen::Vector2d prev = start;
    for (const auto& w : waypoints) {
      route_length += (w - prev).norm();
      prev = w;
    }
  }
  const double timeout_s = rp.timeout_s > 0.0 ? rp.timeout_s : 4.0 * route_length / 0.5 + 120.0;

  // --- the world and the navigation ---
  sim::RoverSimParams sp;
  sp.seed = req.seed;
  sp.initial_mode = nav::ToString(cfg.nav.manager.initial_mode);
  sim::RoverSim rsim(terrain, model, sp, spec.start);
  std::mt19937_64 sensor_rng(req.seed * 0x9E3779B97F4A7C15ull + 17);
  nav::MapServer server(Eigen::Vector2d::Zero(), terrain.grid.resolution_m, terrain.grid.size_x,
                        terrain.grid.size_y, cfg.nav.map_server);
  server.SetWaypoints(waypoints);
  nav::Navigator navigator(cfg.nav);
  perception::ObstacleMapper obstacle_mapper(cfg.obstacle_map);
  FixMap elevation(cfg.elevation_map);  // the conservative mode's map (its fixes' too with registration.shared_map off)

  // --- the classifier and its camera ---
  const nav::GridMap oracle_grid = multi ? OracleGrid(terrain) : nav::GridMap{};
  std::unique_ptr<sim::Renderer> renderer;
  std::unique_ptr<perception::ImageClassifier> image_classifier;
  std::unique_ptr<perception::VlmClassifier> vlm;
  perception::GeometricClassifierParams geometric_params;
  if (classifier == ClassifierKind::kImage)
    image_classifier =
        std::make_unique<perception::ImageClassifier>(perception::ImageClassifier::Load(
            req.image_model.empty() ? DefaultImageModelDir().string() : req.image_model));
  if (classifier == ClassifierKind::kVlm) vlm = MakeVlmClassifier(req.vlm_config, model);
  if (classifier == ClassifierKind::kGeometric) geometric_params = LoadGeometricClassifierParams();
  if (classifier == ClassifierKind::kImage || classifier == ClassifierKind::kVlm || req.save_frames)
    if (multi) renderer = sim::MakeRenderer(terrain);

  // --- the run directory (staged: complete or absent) ---
  StagedDirectory staged(req.out_dir);
  const fs::path dir = staged.path();
  if (req.save_frames) fs::create_directories(dir / "frames");
  if (req.save_plans) fs::create_directories(dir / "plans");
  int plan_count = 0;
  std::string last_fallback;  // the motion check's last fallback ("" = none)
  std::ofstream traj(dir / "trajectory.csv");
  std::ofstream events(dir / "events.jsonl");
  for (std::size_t i = 0; i < kTrajectoryColumns.size(); ++i)
    traj << (i ? "," : "") << kTrajectoryColumns[i];
  traj << "\n";
  auto event = [&](double t, const char* kind, json body) {
    body["t_s"] = t;
    body["kind"] = kind;
    events << body.dump() << "\n";
  };
  {
    json config = nav::io::ToJson(cfg);
    config["scene"] = req.scene;
    config["scene_spec"] = nav::io::ToJson(spec);
    config["rover"] = RoverModelToJson(model);
    config["mode"] = req.mode;
    config["classifier"] = multi ? req.classifier : "none";
    config["seed"] = req.seed;
    config["pose"] = req.pose;
    config["waypoints_m"] = json::array();
    for (const auto& w : waypoints) config["waypoints_m"].push_back({w.x(), w.y()});
    WriteFileAtomic((dir / "config.json").string(), config.dump(2) + "\n");
  }

  RunMetrics m;
  m.scene = req.scene;
  m.mode = req.mode;
  m.classifier = multi ? req.classifier : "none";
  m.seed = req.seed;
  m.route_length_m = route_length;
  m.min_rock_clearance_m = std::numeric_limits<double>::infinity();
  const HazardRocks hazard_rocks(terrain, model.suspension.max_step_m);
  const double rover_radius = 0.5 * model.chassis.overall_width_m;

  // paths driven, by mode, for map.png
  std::vector<std::pair<nav::Mode, nav::Path2>> driven;
  std::vector<Eigen::Vector2d> hazard_points;
  std::optional<PendingClassification> pending;
  std::optional<nav::TerrainClass> last_class;
  double latency_sum = 0.0;
  int frame_count = 0;

  const double dt = 1.0 / rp.control_rate_hz;
  double next_obstacle_s = 0.0, next_elevation_s = 0.0;
  bool have_local = false;
  nav::GridMap local;
  Eigen::Vector2d last_p = rsim.truth().X_WR.translation().head<2>();
  double last_energy = rsim.energy().total_wh();
  int tick = 0;
  const auto loop_wall0 = std::chrono::steady_clock::now();

  // one depth-camera scan fused into an elevation map, in the frame navigation believes in
  // the sensors cast their rays only as far as their consumer reads them (the maps drop points
  // beyond their max_range_m): the same maps, and a ray skimming the ground to 40 m costs most
  sim::LidarSpec lidar = model.lidar;
  lidar.max_range_m = std::min(lidar.max_range_m, cfg.obstacle_map.max_range_m);
  sim::DepthCameraSpec depth_camera = model.depth_camera;
  depth_camera.max_range_m = std::min(depth_camera.max_range_m, cfg.elevation_map.max_range_m);
  auto fuse_depth = [&](perception::ElevationMap* map, double t, const sim::RoverState& truth,
                        const sim::PoseEstimate& est) {
    const sim::DepthImage depth =
        sim::RenderDepth(rsim.world(), depth_camera, truth.X_WR, t, sensor_rng);
    map->MoveTo(est.X_WR.translation().head<2>());
    map->Update(HitPoints(depth.cloud), BelievedSensorPose(truth.X_WR, est.X_WR, depth.cloud.X_WL));
  };
  // the pose fixes (the rover's visual odometry, tools/pose_fix.h): by default the depth and
  // lidar scans register against one map of their own (registration.shared_map); else the
  // conservative mode's depth scans against its map and the safe mode's lidar scans against one
  // kept for them (the safe mode plans on the obstacle map, which has no surface)
  // (the lidar's scans reach only as far as the obstacle map reads them: see `lidar` above)
  FixMap fix_map(cfg.elevation_map);
  // est is the estimator's own estimate (unless --pose truth): a fix corrects it in place
  sim::RoverSim* const fix_into = cfg.registration.enabled && !pose_truth ? &rsim : nullptr;
  // the odometry's scale, learned from the fixes (perception/odometry_scale.h)
  perception::OdometryScale odometry_scale(cfg.odometry_scale);
  // `also`: a map the scan is fused into too, at the corrected pose
  auto fix_and_fuse = [&](FixMap* map, const sim::PointCloud& cloud, const sim::RoverState& truth,
                          const sim::PoseEstimate& est,
                          perception::ElevationMap* also = nullptr) {
    const std::vector<Eigen::Vector3f> points_L = HitPoints(cloud);
    const Eigen::Isometry3d X_RL = truth.X_WR.inverse() * cloud.X_WL;
    const auto reg = FixPoseAndFuse(map, points_L, X_RL, est, fix_into, cfg.registration, also,
                                    &odometry_scale);
    if (reg) {
      if (reg->accepted) {
        ++m.pose_fixes;
        m.pose_fix_total_m += reg->correction.translation_m.head<2>().norm();
      } else {
        ++m.pose_fixes_refused;
      }
    }
    return points_L;
  };
  const nav::EfficientGuardParams& guard = cfg.nav.manager.efficient_guard;
  auto record_switch = [&](double t, const nav::ModeEvent& ev) {
    ++m.mode_switches;
    event(t, "mode_switch",
          {{"from", nav::ToString(ev.from)},
           {"to", nav::ToString(ev.to)},
           {"reason", nav::ToString(ev.reason)}});
  };

  WallProfile& prof = m.wall_profile;
  using Clock = std::chrono::steady_clock;
  const auto seconds_since = [](Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  while (m.outcome.empty()) {
    // physics up to the next control tick
    const double t_target = (tick + 1) * dt;
    ++tick;
    const auto physics0 = Clock::now();
    const sim::StepStatus step_status = rsim.StepTo(t_target);
    prof.physics_s += seconds_since(physics0);
    if (step_status == sim::StepStatus::kBlowUp) {
      m.outcome = "blowup";
      m.failure_reason = "physics blew up: " + rsim.world().blowup_reason();
      break;
    }
    const double t = rsim.time_s();
    const sim::RoverState& truth = rsim.truth();
    sim::PoseEstimate truth_pose;
    if (pose_truth) {
      truth_pose.t_s = t;
      truth_pose.X_WR = truth.X_WR;
      truth_pose.v_R_mps = truth.X_WR.linear().transpose() * truth.v_W;
      truth_pose.distance_m = rsim.estimate().distance_m;
      truth_pose.turned_rad = rsim.estimate().turned_rad;
    }
    const sim::PoseEstimate& est = pose_truth ? truth_pose : rsim.estimate();
    const Eigen::Vector2d p_true = truth.X_WR.translation().head<2>();
    Eigen::Vector2d p_est = est.X_WR.translation().head<2>();
    const nav::Mode mode = navigator.active_mode();

    // hazards from the simulation
    for (const auto& h : rsim.TakeNewEvents()) {
      ++m.hazards;
      if (h.kind == sim::HazardKind::kRockStrike || h.kind == sim::HazardKind::kRockStep)
        ++m.rock_strikes;
      hazard_points.push_back(h.p_W.head<2>());
      event(h.t_s, "hazard",
            {{"hazard_kind", sim::ToString(h.kind)},
             {"object", h.object},
             {"part", h.part},
             {"magnitude", h.magnitude},
             {"x_m", h.p_W.x()},
             {"y_m", h.p_W.y()}});
      if (req.save_plans && have_local && h.kind != sim::HazardKind::kStuck) {
        // what the planner saw when it happened: its window, path, the tracks at the true and
        // the estimated pose, and the contact
        const std::string name = "plans/hazard_" + std::to_string(m.hazards) + ".png";
        const int scale = ScaleFor(local, 400);
        Image8 image = CostImage(local, "cost", scale);
        DrawPath(local, scale, navigator.path(), {40, 110, 255}, 2, &image);
        const auto& tracks = cfg.nav.conservative.astar.straddle;
        for (const auto& outline : TrackOutlines(truth.X_WR, tracks))
          DrawPath(local, scale, outline, {250, 200, 0}, 1, &image);
        for (const auto& outline : TrackOutlines(est.X_WR, tracks))
          DrawPath(local, scale, outline, {255, 60, 40}, 1, &image);
        DrawDot(local, scale, h.p_W.head<2>(), 3, {200, 0, 200}, &image);
        WriteImage((dir / name).string(), image);
      }
      if (rp.stop_on_hazard && EndsRun(h.kind) && m.outcome.empty()) {
        m.outcome = "hazard";
        m.failure_reason = std::string(sim::ToString(h.kind)) + " with " + h.object + " at (" +
                           Fmt(h.p_W.x(), 1) + ", " + Fmt(h.p_W.y(), 1) + ") m";
      }
    }
    // stuck for good: still no progress stuck_end_s after the stuck hazard (a rover that
    // slipped on a climb for 8 s and then drove on was ended here 30 s later: Gale conservative
    // seed 1)
    const double stuck_for = rsim.safety().stuck_for_s();
    if (stuck_for > model.safety.stuck_time_s + rp.stuck_end_s && m.outcome.empty()) {
      m.outcome = "stuck";
      m.failure_reason = "no progress for " + Fmt(stuck_for, 0) + " s under a non-zero command";
    }

    // metrics of the tick just driven, credited to the mode that drove it
    {
      const double step = (p_true - last_p).norm();
      const double e = rsim.energy().total_wh();
      ModeSplit& split = SplitOf(m, mode);
      split.time_s += dt;
      split.distance_m += step;
      split.energy_wh += e - last_energy;
      m.distance_m += step;
      if (const auto c = terrain.ClassAt(p_true)) {
        ClassExposure& x = ExposureOf(m, mode);
        (*c == sim::GroundClass::kFlat    ? x.flat_m
         : *c == sim::GroundClass::kRocky ? x.rocky_m
                                          : x.challenging_m) += step;
      }
      last_p = p_true;
      last_energy = e;
      m.min_rock_clearance_m =
          std::min(m.min_rock_clearance_m, hazard_rocks.Clearance(p_true, rover_radius));
      if (driven.empty() || driven.back().first != mode) driven.push_back({mode, {}});
      driven.back().second.push_back(p_true);
    }
    if (!m.outcome.empty()) break;

    // perception for the active mode, at its rate, in the believed (estimated) frame
    bool local_updated = false;
    if (mode == nav::Mode::kSafe && t + 1e-9 >= next_obstacle_s) {
      const auto lidar0 = Clock::now();
      const sim::PointCloud cloud = sim::ScanLidar(rsim.world(), lidar, truth.X_WR, t, sensor_rng);
      const auto map0 = Clock::now();
      prof.lidar_s += seconds_since(lidar0);
      // the fix first: the obstacle map takes the scan at the corrected pose
      const std::vector<Eigen::Vector3f> points_L =
          fix_into && cfg.registration.lidar ? fix_and_fuse(&fix_map, cloud, truth, est)
                                             : HitPoints(cloud);
      obstacle_mapper.Insert(points_L, BelievedSensorPose(truth.X_WR, est.X_WR, cloud.X_WL));
      const nav::GridMap grid = obstacle_mapper.Extract(est.X_WR.translation());
      server.Merge(grid, "occupancy", nav::Mode::kSafe, t);
      prof.obstacle_map_s += seconds_since(map0);
      next_obstacle_s = t + 1.0 / rp.obstacle_map_rate_hz;
      local_updated = true;
    }
    if (mode == nav::Mode::kConservative && t + 1e-9 >= next_elevation_s) {
      const auto depth0 = Clock::now();
      const sim::PointCloud cloud =
          sim::RenderDepth(rsim.world(), depth_camera, truth.X_WR, t, sensor_rng).cloud;
      if (cfg.registration.shared_map)
        fix_and_fuse(&fix_map, cloud, truth, est, &elevation.map);
      else
        fix_and_fuse(&elevation, cloud, truth, est);
      const auto cost0 = Clock::now();
      prof.depth_s += seconds_since(depth0);
      const nav::GridMap cost =
          perception::ComputeTraversabilityCost(elevation.map.ToGridMap(), cfg.cost);
      server.Merge(cost, "cost", nav::Mode::kConservative, t);
      prof.costmap_s += seconds_since(cost0);
      next_elevation_s = t + 1.0 / rp.elevation_map_rate_hz;
      local_updated = true;
    }

    // a pose fix may have moved the estimate; the metrics compare what navigation now sees
    p_est = est.X_WR.translation().head<2>();
    m.pose_error_final_m = (p_est - p_true).norm();
    m.odometry_scale = rsim.odometry_scale();
    m.odometry_scale_legs = odometry_scale.legs_used();
    m.pose_error_max_m = std::max(m.pose_error_max_m, m.pose_error_final_m);

    // classification: requested at its rate from the camera, applied after its latency
    if (multi && !pending && navigator.manager().ClassificationDue(t)) {
      const auto classify0 = Clock::now();
      navigator.manager().NoteClassificationRequested(t);
      PendingClassification pc;
      pc.requested_s = t;
      // the mast points the camera at the route ahead as navigation believes it (the estimate);
      // the head then turns by that pan on the true body
      const auto& rv = cfg.nav.manager.route_view;
      const nav::Path2 route_ahead =
          nav::RouteAhead(p_est, server.waypoints(), server.current_waypoint_index(), rv.ahead_m);
      const Eigen::Vector2d mast_est =
          p_est + Eigen::Rotation2Dd(est.yaw_rad()) * model.camera.mount.p_R_m.head<2>();
      pc.pan_rad = nav::AimAtRoute(mast_est, est.yaw_rad(),
                                   model.camera.horizontal_fov_deg * std::numbers::pi / 180.0,
                                   route_ahead, rv);
      const NavCamera cam =
          NavCameraAt(terrain, model, p_true.x(), p_true.y(), truth.yaw_rad(), pc.pan_rad);
      perception::ClassifierResult result;
      const auto c0 = std::chrono::steady_clock::now();
      std::optional<sim::CameraImage> image;
      if (classifier == ClassifierKind::kImage || classifier == ClassifierKind::kVlm) {
        image = renderer->Render(cam.X_WC, cam.spec);
        result = classifier == ClassifierKind::kImage
                     ? image_classifier->Classify(ToRgbImage(*image))
                     : vlm->Classify(ToRgbImage(*image));
        pc.latency_s =
            classifier == ClassifierKind::kImage
                ? rp.image_latency_s
                : std::chrono::duration<double>(std::chrono::steady_clock::now() - c0).count();
      } else if (classifier == ClassifierKind::kOracle) {
        result = perception::ClassifyOracle(oracle_grid, cam.view).result;
        pc.latency_s = rp.oracle_latency_s;
      } else {
        // the geometric baseline maps the ground ahead with the depth camera first
        perception::ElevationMap local_elevation(cfg.elevation_map);
        fuse_depth(&local_elevation, t, truth, est);
        result = perception::ClassifyGeometric(local_elevation.ToGridMap(), p_est, geometric_params)
                     .result;
        pc.latency_s = rp.geometric_latency_s;
      }
      pc.apply_s = t + pc.latency_s;
      // the camera's view as navigation believes it (at the estimated pose) against the route
      // ahead of the estimate
      {
        nav::ViewWedge wedge;
        wedge.p_W = p_est + (cam.view.p_WC - p_true);
        wedge.yaw_rad = est.yaw_rad() + (cam.view.yaw_rad - truth.yaw_rad());
        wedge.horizontal_fov_rad = cam.view.horizontal_fov_rad;
        pc.view_covers_route = nav::WedgeCoversRoute(wedge, route_ahead, rv);
      }
      if (const auto* a = std::get_if<perception::TerrainAssessment>(&result)) {
        pc.terrain = a->terrain;
        pc.source = a->source;
      } else {
        pc.error = std::get<perception::ClassifierError>(result).reason;
      }
      const auto oracle = perception::ClassifyOracle(oracle_grid, cam.view).result;
      if (const auto* a = std::get_if<perception::TerrainAssessment>(&oracle))
        pc.truth = a->terrain;
      if (req.save_frames && image) {
        pc.frame = frame_count++;
        WriteImage((dir / "frames" / ("frame_" + std::to_string(pc.frame) + ".jpg")).string(),
                   Image8{image->width, image->height, 3, image->rgb});
      }
      pending = pc;
      prof.classify_s += seconds_since(classify0);
    }
    if (pending && t + 1e-9 >= pending->apply_s) {
      ++m.classifier_calls;
      latency_sum += pending->latency_s;
      m.classifier_latency_max_s = std::max(m.classifier_latency_max_s, pending->latency_s);
      if (!pending->terrain) ++m.classifier_failures;
      if (pending->terrain && pending->truth) {
        ++m.classifications_scored;
        if (*pending->terrain == *pending->truth) ++m.classifications_correct;
      }
      json body = {{"source", pending->source},
                   {"latency_s", pending->latency_s},
                   {"requested_s", pending->requested_s},
                   {"true_class", ClassName(pending->truth)}};
      if (pending->terrain)
        body["terrain"] = nav::ToString(*pending->terrain);
      else
        body["error"] = pending->error;
      body["view_covers_route"] = pending->view_covers_route;
      body["camera_pan_deg"] = pending->pan_rad * 180.0 / std::numbers::pi;
      if (pending->frame >= 0)
        body["frame"] = "frames/frame_" + std::to_string(pending->frame) + ".jpg";
      event(t, "classification", body);
      if (pending->terrain) last_class = pending->terrain;
      // a step down to the blind mode only where the map shows its curve clear (the guard,
      // nav/mode_manager.h EfficientGuardParams)
      nav::GuardCheck guard_check;
      const nav::Mode mode_before = navigator.manager().mode();
      if (pending->terrain == nav::TerrainClass::kFlat && pending->view_covers_route &&
          mode_before != nav::Mode::kEfficient && guard.enabled) {
        if (const auto wp = server.CurrentWaypoint())
          guard_check = nav::CheckStepDownPath(server,
                                               nav::MakePose2(p_est.x(), p_est.y(), est.yaw_rad()),
                                               *wp, cfg.nav.efficient.curve, guard);
      }
      if (const auto ev = navigator.OnClassification(t, pending->terrain, pending->view_covers_route,
                                                     !guard_check.blocked))
        record_switch(t, *ev);
      if (navigator.manager().guard_held_last()) {
        ++m.efficient_guard_holds;
        event(t, "efficient_path_blocked",
              {{"mode", nav::ToString(mode_before)},
               {"arc_m", std::round(guard_check.arc_m * 100) / 100},
               {"cost", guard_check.max_cost}});
      }
      pending.reset();
    }

    // waypoints; the run succeeds when the estimate passes the last one and the truth is there
    if (server.AdvanceWaypoints(p_est))
      event(t, "waypoint", {{"index", server.current_waypoint_index()}});
    const auto waypoint = server.CurrentWaypoint();
    m.final_goal_distance_m = (p_true - waypoints.back()).norm();
    if (!waypoint) {
      if (m.final_goal_distance_m <= rp.goal_tolerance_m) {
        m.outcome = "success";
        m.success = true;
      } else {
        m.outcome = "off_goal";
        m.failure_reason = "the pose estimate reached the goal but the rover is " +
                           Fmt(m.final_goal_distance_m, 2) + " m from it";
      }
      break;
    }
    if (t > timeout_s) {
      m.outcome = "timeout";
      m.failure_reason = "goal not reached within " + Fmt(timeout_s, 0) + " s";
      break;
    }

    // the efficient mode's path against what the other modes mapped, when the map server's
    // path check is due: a mapped rock on it hands over to the safe mode
    if (guard.enabled && navigator.manager().mode() == nav::Mode::kEfficient &&
        mode == nav::Mode::kEfficient && server.PathCheckDue(t)) {
      const auto check =
          nav::CheckBlindPath(server, nav::RemainingPath(navigator.path(), p_est), guard);
      if (check.blocked) {
        if (const auto ev = navigator.manager().OnEfficientPathBlocked(t)) {
          ++m.efficient_guard_holds;
          record_switch(t, *ev);
          event(t, "efficient_path_blocked",
                {{"mode", "efficient"},
                 {"arc_m", std::round(check.arc_m * 100) / 100},
                 {"cost", check.max_cost}});
        }
      }
    }

    // the mode's local window and the map server's path check
    const auto nav0 = Clock::now();
    const nav::Mode next_mode = navigator.manager().mode();
    if (next_mode != nav::Mode::kEfficient && (local_updated || !have_local || next_mode != mode)) {
      local = server.Window(p_est, rp.local_map_size_m,
                            next_mode == nav::Mode::kSafe ? cfg.obstacle_map.resolution_m
                                                          : cfg.elevation_map.resolution_m,
                            next_mode);
      have_local = true;
      local_updated = true;
    }
    // the path check sees the path ahead, past the rover's own footprint (the driven part may
    // now border a rock seen since, and the planner lets the rover back out of an inflated band)
    if (server.PathCheckDue(t))
      server.CheckPathIfDue(
          t, nav::RemainingPath(navigator.path(), p_est, cfg.nav.map_server.check_radius_m));

    nav::ModeInput in;
    in.t_s = t;
    in.X_WR = nav::MakePose2(p_est.x(), p_est.y(), est.yaw_rad());
    in.speed_mps = est.v_R_mps.x();
    in.waypoint_W = *waypoint;
    in.final_waypoint = server.IsFinalWaypoint();
    in.local_map = next_mode == nav::Mode::kEfficient ? nullptr : &local;
    in.local_map_updated = local_updated;
    in.replan_signal = server.replan_requested();
    const nav::NavigatorOutput out = navigator.Step(in);
    if (out.mode_output.replan_reason != nav::ReplanReason::kNone) {
      ++m.replans;
      server.ClearReplanRequest();
      json body = {{"mode", nav::ToString(out.mode)},
                   {"reason", nav::ToString(out.mode_output.replan_reason)}};
      if (out.mode_output.plan_status) body["status"] = nav::ToString(*out.mode_output.plan_status);
      if (req.save_plans && in.local_map) {
        const std::string name = "plans/plan_" + std::to_string(plan_count++) + ".png";
        const int scale = ScaleFor(local, 400);
        Image8 image = CostImage(local, "cost", scale);
        DrawPath(local, scale, navigator.path(), {40, 110, 255}, 2, &image);
        DrawDot(local, scale, p_est, 4, {255, 60, 40}, &image);
        DrawPath(local, scale,
                 {p_est,
                  p_est + 2.0 * Eigen::Vector2d(std::cos(est.yaw_rad()), std::sin(est.yaw_rad()))},
                 {255, 60, 40}, 2, &image);
        DrawDot(local, scale, *waypoint, 4, {30, 160, 60}, &image);
        WriteImage((dir / name).string(), image);
        body["plan_image"] = name;
      }
      event(t, "replan", body);
    }
    // stopped at the end of its path to the goal (a goal on a rock: anywhere in the A*'s goal
    // region); the next tick judges the truth against the goal
    if (in.final_waypoint && out.mode_output.status == nav::ModeStatus::kWaypointReached &&
        server.ArriveAtGoal())
      event(t, "waypoint", {{"index", server.current_waypoint_index()}, {"arrived", true}});
    if (out.skip_waypoint) {
      // the navigation gave an intermediate waypoint up (nav/mode_manager.h): serve the next
      const int given_up = server.current_waypoint_index();
      if (server.SkipWaypoint()) {
        ++m.waypoints_skipped;
        event(t, "waypoint_skipped",
              {{"index", given_up}, {"mode", nav::ToString(out.mode)}, {"next", given_up + 1}});
      }
    } else if (out.event) {
      record_switch(t, *out.event);
    }
    // the motion check's refusals, when the fallback changes (nav/motion_check.h)
    if (out.mode_output.motion_fallback != last_fallback) {
      json body = {
          {"mode", nav::ToString(out.mode)},
          {"fallback", out.mode_output.motion_fallback.empty() ? std::string("none")
                                                               : out.mode_output.motion_fallback}};
      if (const auto& b = out.mode_output.motion_blocked_at_W)
        body["blocked_at_m"] = {std::round(b->x() * 100) / 100, std::round(b->y() * 100) / 100};
      event(t, "motion_check", body);
      last_fallback = out.mode_output.motion_fallback;
    }
    if (out.stopped) {
      m.outcome = "no_path";
      m.failure_reason = std::string("the ") + nav::ToString(out.mode) +
                         " mode found no path and the mission stopped";
      break;
    }
    rsim.SetCommand({out.cmd.v_mps, out.cmd.omega_radps});
    prof.navigation_s += seconds_since(nav0);
    rsim.SetMode(nav::ToString(navigator.active_mode()));

    // one trajectory row per control tick
    const auto power = rsim.power();
    traj << Fmt(t, 3) << "," << Fmt(p_true.x()) << "," << Fmt(p_true.y()) << ","
         << Fmt(truth.X_WR.translation().z()) << "," << Fmt(truth.yaw_rad()) << ","
         << Fmt(truth.roll_rad()) << "," << Fmt(truth.pitch_rad()) << "," << Fmt(p_est.x()) << ","
         << Fmt(p_est.y()) << "," << Fmt(est.yaw_rad()) << "," << Fmt(truth.forward_speed_mps())
         << "," << Fmt(out.cmd.v_mps) << "," << Fmt(out.cmd.omega_radps) << ","
         << nav::ToString(navigator.active_mode()) << "," << ClassName(last_class) << ","
         << ClassName(ToNavClass(terrain.ClassAt(p_true))) << "," << Fmt(power.total_w(), 2) << ","
         << Fmt(rsim.energy().total_wh()) << "," << Fmt(m.final_goal_distance_m, 2) << ","
         << Fmt(est.roll_rad()) << "," << Fmt(est.pitch_rad()) << "\n";
    if (progress && tick % static_cast<int>(rp.control_rate_hz) == 0)
      progress(t, m.final_goal_distance_m, navigator.active_mode());
  }
  event(rsim.time_s(), "outcome", {{"outcome", m.outcome}, {"reason", m.failure_reason}});

  // totals
  m.time_s = rsim.time_s();
  m.energy_wh = rsim.energy().total_wh();
  m.classifier_latency_mean_s = m.classifier_calls ? latency_sum / m.classifier_calls : 0.0;
  if (!std::isfinite(m.min_rock_clearance_m)) m.min_rock_clearance_m = -1.0;
  m.wall_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double loop_wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_wall0).count();
  prof.other_s =
      std::max(0.0, loop_wall_s - prof.physics_s - prof.lidar_s - prof.obstacle_map_s -
                        prof.depth_s - prof.costmap_s - prof.classify_s - prof.navigation_s);
  m.real_time_factor = loop_wall_s > 0 ? m.time_s / loop_wall_s : 0.0;
  traj.close();
  events.close();

  // map.png: the global costmap with the path coloured by mode, hazards and waypoints
  {
    const nav::GridMap& global = server.map();
    const int scale = 1;
    nav::GridMap coarse = server.Window(0.5 * global.length_m() + global.origin_W(),
                                        std::max(global.length_m().x(), global.length_m().y()),
                                        0.25, nav::Mode::kConservative);
    Image8 image = CostImage(coarse, "cost", scale);
    const Rgb colours[3] = {{40, 170, 60}, {240, 160, 20}, {210, 40, 40}};
    for (const auto& [mode, path] : driven)
      DrawPath(coarse, scale, path, colours[static_cast<int>(mode)], 2, &image);
    for (const auto& w : waypoints) DrawDot(coarse, scale, w, 3, {40, 90, 220}, &image);
    for (const auto& h : hazard_points) DrawDot(coarse, scale, h, 5, {160, 0, 160}, &image);
    WriteImage((dir / "map.png").string(), image);
  }
  // metrics last: its presence marks a complete run
  WriteFileAtomic((dir / "metrics.json").string(), nav::io::ToJson(m).dump(2) + "\n");
  staged.Commit();
  return m;
}

}  // namespace rover::tools
