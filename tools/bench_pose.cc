// `rover bench pose`: how far the pose navigation sees drifts from the truth, with and without
// the conservative mode's scan-to-map fixes (perception/scan_registration.h). The rover drives
// a weaving open-loop command on a scene (0.3 m/s by default, --speed), mapping the ground with its
// depth camera at the elevation map's rate; one pass trusts the odometry, the other corrects
// the estimate by each scan's registration before fusing it. The commands do not depend on the
// estimate, so both passes drive the same true path and differ only in what they believe.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "nav/io/json_archive.h"
#include "perception/elevation_map.h"
#include "perception/obstacle_grid.h"
#include "perception/scan_registration.h"
#include "tools/pose_fix.h"
#include "sim/depth_camera.h"
#include "sim/lidar.h"
#include "sim/rover_sim.h"
#include "tools/atomic_file.h"
#include "tools/benches.h"
#include "tools/cli.h"
#include "tools/perception_setup.h"
#include "tools/rover_model_io.h"
#include "tools/scene_loader.h"

namespace rover::tools {
namespace {

struct PassResult {
  double distance_m{0}, final_error_m{0}, max_error_m{0}, heading_err_deg{0};
  double scale_pct{0};      // the odometry's learned scale − 1, %
  double raw_scale_pct{0};  // the wheels' true / read distance − 1 over the weave, %
  double blind_m{0}, blind_error_m{0};  // the blind leg's distance and the error it added
  int fixes{0}, refused{0};
  double fix_ms{0};  // mean wall time of one registration
  bool stuck{false};
  bool left_scene{false};  // stopped at the scene's edge before the time was up
};

// fixes: take the scan fixes; learn: and the odometry's scale from them (perception/
// odometry_scale.h); then, for blind_s > 0, drive straight on at blind_speed without fixes, as
// the efficient mode does
PassResult DrivePass(const sim::TerrainModel& terrain, const sim::RoverModel& model,
                     std::uint64_t seed, double seconds, double speed, bool fixes, bool learn,
                     bool lidar, const perception::ScanRegistrationParams& reg_params,
                     double blind_s, double blind_speed) {
  perception::OdometryScaleParams scale_params;
  scale_params.enabled = true;  // the third pass learns it whatever the runner's default
  perception::OdometryScale scale(scale_params);
  sim::RoverSimParams sp;
  sp.seed = seed;
  sim::RoverSim rsim(terrain, model, sp, terrain.spec.start);
  std::mt19937_64 sensor_rng(seed * 0x9E3779B97F4A7C15ull + 17);
  // the runner's maps: the depth camera to the elevation map's 15 m; the lidar to the obstacle
  // map's range, which the safe mode's registration map shares
  perception::ElevationMapParams map_params;
  if (lidar) map_params.max_range_m = std::min(map_params.max_range_m, perception::ObstacleMapParams{}.max_range_m);
  FixMap map(map_params);
  sim::DepthCameraSpec depth = model.depth_camera;
  depth.max_range_m = std::min(depth.max_range_m, map_params.max_range_m);
  sim::LidarSpec lidar_spec = model.lidar;
  lidar_spec.max_range_m = std::min(lidar_spec.max_range_m, map_params.max_range_m);
  PassResult r;
  double next_scan = 0.0, fix_s = 0.0;
  Eigen::Vector2d last = rsim.truth().X_WR.translation().head<2>();
  // a drive ends 3 m before the scene's edge (beyond it the rover falls off the terrain)
  const double x_max = terrain.grid.size_x * terrain.grid.resolution_m;
  const double y_max = terrain.grid.size_y * terrain.grid.resolution_m;
  const auto near_edge = [&](const Eigen::Vector2d& p) {
    return p.x() < 3.0 || p.y() < 3.0 || p.x() > x_max - 3.0 || p.y() > y_max - 3.0;
  };
  rsim.StepTo(1.0);
  const double t_end = rsim.time_s() + seconds;
  while (rsim.time_s() < t_end) {
    const double t = rsim.time_s();
    // weaving: ±0.1 rad/s, the sign changing every 20 s
    const double w = std::cos(2.0 * M_PI * t / 40.0) >= 0.0 ? 0.1 : -0.1;
    rsim.SetCommand({speed, w});
    if (rsim.StepTo(t + 0.1) != sim::StepStatus::kOk) break;
    const sim::RoverState& truth = rsim.truth();
    const Eigen::Vector2d p = truth.X_WR.translation().head<2>();
    if (near_edge(p)) {
      r.left_scene = true;
      break;
    }
    r.distance_m += (p - last).norm();
    last = p;
    if (rsim.time_s() + 1e-9 >= next_scan) {
      // the conservative map's 0.5 Hz, the safe mode's 1 Hz
      next_scan = rsim.time_s() + (lidar ? 1.0 : 2.0);
      const sim::PointCloud cloud =
          lidar ? sim::ScanLidar(rsim.world(), lidar_spec, truth.X_WR, rsim.time_s(), sensor_rng)
                : sim::RenderDepth(rsim.world(), depth, truth.X_WR, rsim.time_s(), sensor_rng).cloud;
      const auto t0 = std::chrono::steady_clock::now();
      const auto reg =
          FixPoseAndFuse(&map, HitPoints(cloud), truth.X_WR.inverse() * cloud.X_WL,
                         rsim.estimate(), fixes ? &rsim : nullptr, reg_params, nullptr,
                         learn ? &scale : nullptr);
      if (fixes)
        fix_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (reg) ++(reg->accepted ? r.fixes : r.refused);
    }
    const double err = (rsim.estimate().X_WR.translation() - truth.X_WR.translation()).head<2>().norm();
    r.max_error_m = std::max(r.max_error_m, err);
    r.final_error_m = err;
  }
  r.scale_pct = 100.0 * (rsim.odometry_scale() - 1.0);
  r.raw_scale_pct =
      100.0 * (r.distance_m * rsim.odometry_scale() / std::max(rsim.estimate().distance_m, 1e-9) -
               1.0);
  if (blind_s > 0.0 && !r.left_scene) {
    const auto error = [&] {
      return Eigen::Vector2d((rsim.estimate().X_WR.translation() - rsim.truth().X_WR.translation()).head<2>());
    };
    const Eigen::Vector2d e0 = error();
    const double t_blind_end = rsim.time_s() + blind_s;
    while (rsim.time_s() < t_blind_end) {
      rsim.SetCommand({blind_speed, 0.0});
      if (rsim.StepTo(rsim.time_s() + 0.1) != sim::StepStatus::kOk) break;
      const Eigen::Vector2d p = rsim.truth().X_WR.translation().head<2>();
      if (near_edge(p)) break;
      r.blind_m += (p - last).norm();
      last = p;
    }
    r.blind_error_m = (error() - e0).norm();
  }
  const double dyaw = rsim.estimate().yaw_rad() - rsim.truth().yaw_rad();
  r.heading_err_deg = std::abs(std::atan2(std::sin(dyaw), std::cos(dyaw))) * 180.0 / M_PI;
  r.stuck = !r.left_scene && r.distance_m < 0.5 * speed * seconds;
  const int attempts = r.fixes + r.refused;
  r.fix_ms = attempts > 0 ? 1e3 * fix_s / attempts : 0.0;
  return r;
}

}  // namespace

int BenchPose(const std::vector<std::string>& args) {
  const ParsedArgs a =
      ParseArgs(args, {{"--scenes"}, {"--seeds"}, {"--seconds"}, {"--speed"}, {"--sensor"},
                       {"--registration"}, {"--blind-seconds"}, {"--blind-speed"}, {"--json"}});
  if (a.help()) {
    std::printf(
        "usage: rover bench pose [--scenes A,B,...] [--seeds N] [--seconds S] [--speed V]\n"
        "                        [--sensor depth|lidar] [--registration FILE]\n"
        "                        [--blind-seconds B] [--blind-speed V2] [--json FILE]\n\n"
        "Localisation drift: the rover weaves open loop (V m/s, default 0.3, ±0.1 rad/s) for S\n"
        "simulated seconds (default 300) from each scene's start (default rocky,challenging),\n"
        "depth scans at 0.5 Hz (the conservative mode's; --sensor lidar: lidar scans at 1 Hz,\n"
        "the safe mode's) fused into an elevation map; once trusting IMU + wheel odometry,\n"
        "once taking the scan-to-map fixes. Prints |estimated - true| position at the end and\n"
        "its maximum, per 100 m driven, the heading error, the fixes taken and refused and the\n"
        "time of one registration, averaged over seeds 1..N (default 2). --registration FILE:\n"
        "the registration parameters (JSON, the runner config's \"registration\" object).\n"
        "Three passes: odometry alone; the fixes; the fixes with the odometry's scale learned\n"
        "from them (perception/odometry_scale.h; \"scale %%\": the learned factor - 1, and for\n"
        "the odometry pass the wheels' true / read distance - 1). Then each pass drives B s\n"
        "(default 30) straight on at V2 m/s (default 2) without fixes, as the efficient mode\n"
        "does: \"blind m/100 m\" is the error that leg added, per 100 m of it (over the\n"
        "seeds that did not end at the scene's edge).\n\n"
        "example:\n  rover bench pose --scenes challenging --seeds 3 --json /tmp/bench_pose.json\n");
    return kExitOk;
  }
  const std::vector<std::string> scenes = SplitList(a.GetOr("--scenes", "rocky,challenging"));
  if (scenes.empty()) throw UsageError("--scenes: give at least one scene");
  const int seeds = a.GetInt("--seeds", 2);
  if (seeds < 1 || seeds > 100) throw UsageError("--seeds: must be in [1, 100]");
  const double seconds = a.GetDouble("--seconds", 300.0);
  if (!(seconds >= 10.0 && seconds <= 36000.0)) throw UsageError("--seconds: must be in [10, 36000]");
  const std::string sensor = a.GetOr("--sensor", "depth");
  if (sensor != "depth" && sensor != "lidar") throw UsageError("--sensor: expected depth or lidar");
  const bool lidar = sensor == "lidar";
  const double speed = a.GetDouble("--speed", 0.3);
  if (!(speed > 0.0 && speed <= 2.0)) throw UsageError("--speed: must be in (0, 2] m/s");
  const double blind_s = a.GetDouble("--blind-seconds", 30.0);
  if (!(blind_s >= 0.0 && blind_s <= 3600.0)) throw UsageError("--blind-seconds: must be in [0, 3600]");
  const double blind_speed = a.GetDouble("--blind-speed", 2.0);
  if (!(blind_speed > 0.0 && blind_speed <= 5.0)) throw UsageError("--blind-speed: must be in (0, 5] m/s");
  const sim::RoverModel model = LoadRoverModel("default");
  const perception::ScanRegistrationParams reg_params =
      a.Get("--registration")
          ? nav::io::LoadJsonFile<perception::ScanRegistrationParams>(*a.Get("--registration"))
          : perception::ScanRegistrationParams{};

  nlohmann::json rows = nlohmann::json::array();
  std::printf("pose drift, %s scans, %.2f m/s weaving for %.0f s, seeds 1..%d (mean over seeds):\n",
              sensor.c_str(), speed, seconds, seeds);
  std::printf("  %-14s %-12s %9s %14s %12s %12s %6s %8s %7s %8s %14s\n", "scene", "pose",
              "driven m", "final m/100 m", "max m/100 m", "heading deg", "fixes", "refused",
              "ms/fix", "scale %", "blind m/100 m");
  for (const std::string& scene : scenes) {
    const sim::TerrainModel terrain = LoadTerrain(scene);
    for (const int pass : {0, 1, 2}) {
      const bool fixes = pass >= 1, learn = pass == 2;
      PassResult mean;
      int stuck = 0, edge = 0, blind_seeds = 0;
      for (int seed = 1; seed <= seeds; ++seed) {
        const PassResult r = DrivePass(terrain, model, static_cast<std::uint64_t>(seed), seconds,
                                       speed, fixes, learn, lidar, reg_params, blind_s, blind_speed);
        const double per100 = 100.0 / std::max(r.distance_m, 1.0);
        mean.scale_pct += (learn ? r.scale_pct : r.raw_scale_pct) / seeds;
        if (r.blind_m >= 1.0) {  // a seed at the scene's edge drives no blind leg
          mean.blind_m += r.blind_m;
          mean.blind_error_m += r.blind_error_m * 100.0 / r.blind_m;
          ++blind_seeds;
        }
        mean.distance_m += r.distance_m / seeds;
        mean.final_error_m += r.final_error_m * per100 / seeds;
        mean.max_error_m += r.max_error_m * per100 / seeds;
        mean.heading_err_deg += r.heading_err_deg / seeds;
        mean.fixes += r.fixes;
        mean.refused += r.refused;
        mean.fix_ms += r.fix_ms / seeds;
        stuck += r.stuck ? 1 : 0;
        edge += r.left_scene ? 1 : 0;
      }
      if (blind_seeds > 0) {
        mean.blind_m /= blind_seeds;
        mean.blind_error_m /= blind_seeds;
      }
      const char* pose = learn ? "fixes+scale" : fixes ? "scan fixes" : "odometry";
      char blind[32] = "-";
      if (blind_seeds > 0) std::snprintf(blind, sizeof blind, "%.3f", mean.blind_error_m);
      std::printf("  %-14s %-12s %9.1f %14.3f %12.3f %12.3f %6d %8d %7.2f %+8.2f %14s%s\n",
                  scene.c_str(), pose, mean.distance_m, mean.final_error_m, mean.max_error_m,
                  mean.heading_err_deg, mean.fixes, mean.refused, mean.fix_ms, mean.scale_pct,
                  blind,
                  stuck ? "  (a seed drove under half its distance)"
                  : edge ? "  (a seed reached the scene's edge early)"
                         : "");
      rows.push_back({{"scene", scene},
                      {"pose", learn ? "scan_fixes_scale" : fixes ? "scan_fixes" : "odometry"},
                      {"scale_pct", mean.scale_pct},
                      {"blind_m", mean.blind_m},
                      {"blind_error_per_100m_m", mean.blind_error_m},
                      {"driven_m", mean.distance_m},
                      {"final_error_per_100m_m", mean.final_error_m},
                      {"max_error_per_100m_m", mean.max_error_m},
                      {"heading_error_deg", mean.heading_err_deg},
                      {"fixes", mean.fixes},
                      {"refused", mean.refused},
                      {"ms_per_fix", mean.fix_ms},
                      {"seeds_stuck", stuck},
                      {"seeds_at_edge", edge}});
    }
  }
  if (const auto path = a.Get("--json"))
    WriteFileAtomic(*path, nlohmann::json{{"sensor", sensor},
                                          {"speed_mps", speed},
                                          {"seconds", seconds},
                                          {"seeds", seeds},
                                          {"rows", rows}}
                                   .dump(2) +
                               "\n");
  return kExitOk;
}

}  // namespace rover::tools
