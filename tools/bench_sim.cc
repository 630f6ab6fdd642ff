// `rover bench sim`: the simulation's speed on a scene (default: mixed) — physics steps/s and
// real-time factor of the rover driving at 2 m/s (one thread, with safety monitor, energy meter,
// IMU and pose estimate), lidar and depth-camera rays/s on 1 and 2 threads beside Bullet's own
// btCollisionWorld::rayTest on the same mesh in the same run, and the process' peak memory.
#include <sys/resource.h>

#include <chrono>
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
  const ParsedArgs a =
      ParseArgs(args, {{"--scene"}, {"--rover"}, {"--sim-seconds"}, {"--ray-seconds"}, {"--json"}});
  if (a.help()) {
    std::printf(
        "usage: rover bench sim [--scene SCENE] [--rover NAME|FILE] [--sim-seconds S]\n"
        "                       [--ray-seconds S] [--json FILE]\n\n"
        "Physics: the rover drives at 2 m/s from the scene's start for S simulated seconds\n"
        "(default 60) at 240 Hz on one thread: steps/s and real-time factor (target >= 50x).\n"
        "Rays: lidar scans and depth frames of the rover model from the settled start pose,\n"
        "batched caster vs Bullet's rayTest, 1 and 2 threads, each for --ray-seconds (default 1)\n"
        "(target >= 1.4 M rays/s on 2 threads and no slower than Bullet). Peak memory of the\n"
        "process (target <= 2 GiB on the mixed scene).\n\n"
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
