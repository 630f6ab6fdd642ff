// `rover bench sim`: the simulation's speed on a scene (default: mixed) — physics steps/s and
// real-time factor of the rover driving at 2 m/s (one thread, with safety monitor, energy meter,
// IMU and pose estimate), lidar and depth-camera rays/s on 1 and 2 threads beside Bullet's own
// btCollisionWorld::rayTest on the same mesh in the same run, and the process' peak memory.
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "sim/depth_camera.h"
#include "sim/lidar.h"
#include "sim/rover_sim.h"
#include "tools/atomic_file.h"
#include "tools/benches.h"
#include "tools/cli.h"
#include "tools/rover_model_io.h"
#include "tools/scene_loader.h"

namespace rover::tools {
namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double PeakRssMiB() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;  // Linux: kilobytes
}

// a 240 m × 60 m test ground: flat, or rough (two crossed sine swells of ±0.10 m, 2.7 m and
// 4.3 m long, plus a ±0.05 m ripple: wheel-scale relief the suspension works through)
sim::TerrainModel DriftGround(bool rough) {
  sim::TerrainModel t;
  t.spec.name = rough ? "rough-plane" : "flat-plane";
  t.spec.size_x_m = 240.0;
  t.spec.size_y_m = 60.0;
  t.spec.resolution_m = 0.1;
  t.grid.resolution_m = 0.1;
  t.grid.size_x = 2400;
  t.grid.size_y = 600;
  t.height_m.resize(t.grid.num_cells());
  t.ground_class.assign(t.grid.num_cells(), 0);
  for (int iy = 0; iy < t.grid.size_y; ++iy)
    for (int ix = 0; ix < t.grid.size_x; ++ix) {
      const Eigen::Vector2d p = t.grid.CenterOf(ix, iy);
      const double h =
          rough ? 0.10 * std::sin(2 * M_PI * p.x() / 2.7) * std::sin(2 * M_PI * p.y() / 4.3) +
                      0.05 * std::sin(2 * M_PI * (p.x() + 0.6 * p.y()) / 1.3)
                : 0.0;
      t.height_m[t.grid.Index(ix, iy)] = static_cast<float>(h);
    }
  return t;
}

struct DriftRow {
  std::string ground, path;
  int seeds{0};
  double distance_m{0.0};       // mean true path length
  double mean_per_100m_m{0.0};  // mean over seeds of |p_est − p_true| / distance × 100
  double max_per_100m_m{0.0};
  double heading_deg{0.0};  // mean |yaw error| at the end
};

// estimated-vs-true drift over ~100 m at 2 m/s, straight or weaving (±0.2 rad/s, 16 s period)
DriftRow MeasureDrift(const sim::TerrainModel& t, const sim::RoverModel& model, bool turns,
                      int seeds) {
  DriftRow row{t.spec.name, turns ? "weaving" : "straight", seeds};
  for (int seed = 1; seed <= seeds; ++seed) {
    sim::RoverSimParams p;
    p.seed = static_cast<std::uint64_t>(seed);
    sim::RoverSim sim(t, model, p, {10.0, 30.0, 0.0});
    sim.StepTo(1.0);
    double distance = 0.0;
    Eigen::Vector3d last = sim.truth().X_WR.translation();
    while (distance < 100.0 && sim.time_s() < 200.0) {
      const double tt = sim.time_s();
      // weaving: the heading swings between ±0.8 rad (left 4 s, then right 8 s, left 8 s, …)
      const double w = turns ? (std::cos(2 * M_PI * tt / 16.0) >= 0.0 ? 0.2 : -0.2) : 0.0;
      sim.SetCommand({2.0, w});
      if (sim.StepTo(tt + 0.1) != sim::StepStatus::kOk) break;
      distance += (sim.truth().X_WR.translation() - last).head<2>().norm();
      last = sim.truth().X_WR.translation();
    }
    const double err =
        (sim.estimate().X_WR.translation() - sim.truth().X_WR.translation()).head<2>().norm();
    const double per100 = err / std::max(distance, 1.0) * 100.0;
    const double dyaw = sim.estimate().yaw_rad() - sim.truth().yaw_rad();
    row.distance_m += distance / seeds;
    row.mean_per_100m_m += per100 / seeds;
    row.max_per_100m_m = std::max(row.max_per_100m_m, per100);
    row.heading_deg += std::abs(std::atan2(std::sin(dyaw), std::cos(dyaw))) * 180 / M_PI / seeds;
  }
  return row;
}

// rays per second of `cast` over batches of `dirs`, for at least `min_s` of wall time
template <class Fn>
double RaysPerSecond(const std::vector<Eigen::Vector3f>& dirs, double min_s, const Fn& cast) {
  long rays = 0;
  const double t0 = Now();
  double t = t0;
  while (t - t0 < min_s) {
    cast();
    rays += static_cast<long>(dirs.size());
    t = Now();
  }
  return rays / (t - t0);
}

}  // namespace

int BenchSim(const std::vector<std::string>& args) {
  const ParsedArgs a = ParseArgs(args, {{"--scene"},
                                        {"--rover"},
                                        {"--sim-seconds"},
                                        {"--ray-seconds"},
                                        {"--drift-seeds"},
                                        {"--json"}});
  if (a.help()) {
    std::printf(
        "usage: rover bench sim [--scene SCENE] [--rover NAME|FILE] [--sim-seconds S]\n"
        "                       [--ray-seconds S] [--drift-seeds N] [--json FILE]\n\n"
        "Physics: the rover drives at 2 m/s from the scene's start for S simulated seconds\n"
        "(default 60) at 240 Hz on one thread: steps/s and real-time factor (target >= 50x).\n"
        "Rays: lidar scans and depth frames of the rover model from the settled start pose,\n"
        "batched caster vs Bullet's rayTest, 1 and 2 threads, each for --ray-seconds (default 1)\n"
        "(target >= 1.4 M rays/s on 2 threads and no slower than Bullet). Peak memory of the\n"
        "process (target <= 2 GiB on the mixed scene). Pose-estimate drift: IMU + wheel odometry\n"
        "against the truth over 100 m at 2 m/s, straight and weaving, on a flat and a rough\n"
        "240 m plane, over --drift-seeds noise seeds (default 3; 0 skips it).\n\n"
        "example:\n  rover bench sim --scene mixed --json /tmp/bench_sim.json\n");
    return kExitOk;
  }
  const std::string scene = a.GetOr("--scene", "mixed");
  const double sim_seconds = a.GetDouble("--sim-seconds", 60.0);
  const double ray_seconds = a.GetDouble("--ray-seconds", 1.0);
  if (!(sim_seconds > 0 && sim_seconds <= 3600))
    throw UsageError("--sim-seconds: must be in (0, 3600]");
  if (!(ray_seconds > 0 && ray_seconds <= 60))
    throw UsageError("--ray-seconds: must be in (0, 60]");
  const int drift_seeds = a.GetInt("--drift-seeds", 3);
  if (drift_seeds < 0 || drift_seeds > 100) throw UsageError("--drift-seeds: must be in [0, 100]");
  const sim::RoverModel model = LoadRoverModel(a.GetOr("--rover", "default"));

  double t0 = Now();
  const sim::TerrainModel terrain = LoadTerrain(scene);
  const double load_s = Now() - t0;
  const double rss_terrain = PeakRssMiB();

  t0 = Now();
  sim::RoverSim sim(terrain, model, sim::RoverSimParams{}, terrain.spec.start);
  const double build_s = Now() - t0;
  const double rss_world = PeakRssMiB();

  // physics: settle, then 2 m/s straight ahead
  sim.StepTo(1.0);
  sim.SetCommand({2.0, 0.0});
  const long steps0 = sim.world().step_count();
  const double sim_t0 = sim.time_s();
  t0 = Now();
  const sim::StepStatus status = sim.StepTo(sim_t0 + sim_seconds);
  const double wall = Now() - t0;
  const long steps = sim.world().step_count() - steps0;
  const double sim_dt = sim.time_s() - sim_t0;
  const double steps_per_s = steps / wall, rtf = sim_dt / wall;
  const double distance =
      (sim.truth().X_WR.translation() - terrain.spec.start.x_m * Eigen::Vector3d::UnitX() -
       terrain.spec.start.y_m * Eigen::Vector3d::UnitY())
          .head<2>()
          .norm();

  // rays from the rover's pose now
  const sim::World& world = sim.world();
  const Eigen::Isometry3d X_WR = world.state().X_WR;
  auto world_dirs = [](const std::vector<Eigen::Vector3f>& dirs_S, const Eigen::Matrix3d& R_WS) {
    std::vector<Eigen::Vector3f> out;
    for (const auto& d : dirs_S) out.push_back((R_WS.cast<float>() * d).normalized());
    return out;
  };
  const Eigen::Isometry3d X_WL = X_WR * model.lidar.mount.Transform();
  const auto lidar_dirs = world_dirs(sim::LidarDirections(model.lidar), X_WL.linear());
  const Eigen::Isometry3d X_WC = X_WR * model.depth_camera.mount.Transform();
  const auto depth_dirs =
      world_dirs(sim::DepthDirections(model.depth_camera), X_WC.linear() * sim::OpticalToMount());
  struct RayRow {
    std::string sensor, caster;
    int threads;
    double rays_per_s;
  };
  std::vector<RayRow> rows;
  std::vector<float> ranges;
  for (const auto& [name, dirs, origin, range] :
       {std::tuple{std::string("lidar"), lidar_dirs, X_WL.translation(), model.lidar.max_range_m},
        std::tuple{std::string("depth"), depth_dirs, X_WC.translation(),
                   model.depth_camera.max_range_m * 1.5}}) {
    for (int threads : {1, 2}) {
      rows.push_back({name, "batched", threads, RaysPerSecond(dirs, ray_seconds, [&] {
                        world.CastRays(origin, dirs, range, threads, &ranges);
                      })});
      rows.push_back({name, "bullet rayTest", threads, RaysPerSecond(dirs, ray_seconds, [&] {
                        world.CastRaysBullet(origin, dirs, range, threads, &ranges);
                      })});
    }
  }
  const double rss_peak = PeakRssMiB();

  // pose-estimate drift (after the memory figure: these grounds are the bench's own)
  std::vector<DriftRow> drift;
  if (drift_seeds > 0) {
    for (const bool rough : {false, true}) {
      const sim::TerrainModel ground = DriftGround(rough);
      for (const bool turns : {false, true})
        drift.push_back(MeasureDrift(ground, model, turns, drift_seeds));
    }
  }

  std::printf(
      "scene %s: %d triangles in %d tiles at %.2f m, %zu rocks; load %.2f s, world %.2f s\n",
      terrain.spec.name.c_str(), world.num_triangles(), world.num_tiles(),
      world.params().mesh_resolution_m, terrain.rocks.size(), load_s, build_s);
  std::printf("\nphysics (240 Hz, one thread, monitor + meter + IMU + estimate):\n");
  std::printf(
      "  %ld steps in %.3f s wall: %.0f steps/s, real-time factor %.1fx (target >= 50x)%s\n", steps,
      wall, steps_per_s, rtf, status == sim::StepStatus::kOk ? "" : "  [physics blew up]");
  std::printf("  drove %.1f m in %.1f s simulated, %zu hazard(s)\n", distance, sim_dt,
              sim.safety().events().size());
  std::printf("\n%-7s %-16s %7s %14s\n", "sensor", "caster", "threads", "M rays/s");
  for (const auto& r : rows)
    std::printf("%-7s %-16s %7d %14.3f\n", r.sensor.c_str(), r.caster.c_str(), r.threads,
                r.rays_per_s / 1e6);
  std::printf(
      "\npeak memory: %.0f MiB after terrain, %.0f MiB after world, %.0f MiB at the end "
      "(target <= 2048)\n",
      rss_terrain, rss_world, rss_peak);
  if (!drift.empty()) {
    std::printf("\npose estimate (IMU + wheel odometry) vs truth, 2 m/s, %d seed(s):\n",
                drift_seeds);
    std::printf("%-12s %-9s %10s %18s %17s %16s\n", "ground", "path", "driven m",
                "drift m/100 m mean", "max over seeds", "heading err deg");
    for (const auto& d : drift)
      std::printf("%-12s %-9s %10.1f %18.3f %17.3f %16.3f\n", d.ground.c_str(), d.path.c_str(),
                  d.distance_m, d.mean_per_100m_m, d.max_per_100m_m, d.heading_deg);
  }

  if (const auto path = a.Get("--json")) {
    nlohmann::json j = {{"scene", terrain.spec.name},
                        {"triangles", world.num_triangles()},
                        {"tiles", world.num_tiles()},
                        {"rocks", terrain.rocks.size()},
                        {"terrain_load_s", load_s},
                        {"world_build_s", build_s},
                        {"physics_steps", steps},
                        {"physics_wall_s", wall},
                        {"physics_steps_per_s", steps_per_s},
                        {"real_time_factor", rtf},
                        {"physics_ok", status == sim::StepStatus::kOk},
                        {"peak_rss_mib", rss_peak},
                        {"rss_after_world_mib", rss_world}};
    for (const auto& d : drift)
      j["pose_drift"].push_back({{"ground", d.ground},
                                 {"path", d.path},
                                 {"seeds", d.seeds},
                                 {"distance_m", d.distance_m},
                                 {"drift_per_100m_mean_m", d.mean_per_100m_m},
                                 {"drift_per_100m_max_m", d.max_per_100m_m},
                                 {"heading_error_deg", d.heading_deg}});
    for (const auto& r : rows)
      j["rays"].push_back({{"sensor", r.sensor},
                           {"caster", r.caster},
                           {"threads", r.threads},
                           {"rays_per_s", r.rays_per_s}});
    WriteFileAtomic(*path, j.dump(2) + "\n");
  }
  return kExitOk;
}

}  // namespace rover::tools
