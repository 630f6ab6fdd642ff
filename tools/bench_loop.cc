// rover bench loop: the closed loop's real-time factor — the multi-mode traversal (physics,
// sensors for the active mode, perception, classification from rendered images, navigation)
// against the physics alone, in the same process on the same scene.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sim/rover_sim.h"
#include "tools/atomic_file.h"
#include "tools/benches.h"
#include "tools/cli.h"
#include "tools/experiment_runner.h"
#include "tools/rover_model_io.h"
#include "tools/scene_loader.h"

namespace rover::tools {
namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

}  // namespace

int BenchLoop(const std::vector<std::string>& args) {
  const ParsedArgs a = ParseArgs(
      args, {{"--scene"}, {"--mode"}, {"--classifier"}, {"--seed"}, {"--sim-seconds"}, {"--json"}});
  if (a.help()) {
    std::printf(
        "usage: rover bench loop [--scene SCENE] [--mode M] [--classifier C] [--seed N]\n"
        "                        [--sim-seconds S] [--json FILE]\n\n"
        "Closed-loop real-time factor: `rover traverse SCENE --mode M --classifier C` (default\n"
        "mixed, multi, image) for at most S simulated seconds (default: the whole run, capped at\n"
        "the runner's timeout), simulated time over the loop's wall time (loading excluded;\n"
        "target >= 30x), beside the physics-only factor of the same rover on the same scene\n"
        "(2 m/s straight for 60 s from the start). The run directory goes to a temporary "
        "folder.\n\n"
        "example:\n  rover bench loop --scene mixed --json /tmp/bench_loop.json\n");
    return kExitOk;
  }
  const std::string scene = a.GetOr("--scene", "mixed");
  const double sim_seconds = a.GetDouble("--sim-seconds", 0.0);
  if (sim_seconds < 0.0 || sim_seconds > 36000.0)
    throw UsageError("--sim-seconds: must be in [0, 36000] (0 = the whole run)");
  const int seed = a.GetInt("--seed", 1);
  if (seed < 0) throw UsageError("--seed: must be >= 0");

  // physics alone
  const sim::TerrainModel terrain = LoadTerrain(scene);
  const sim::RoverModel model = LoadRoverModel("default");
  double physics_rtf = 0.0;
  {
    sim::RoverSim sim(terrain, model, sim::RoverSimParams{}, terrain.spec.start);
    sim.StepTo(1.0);
    sim.SetCommand({2.0, 0.0});
    const double t0 = Now(), s0 = sim.time_s();
    sim.StepTo(s0 + 60.0);
    physics_rtf = (sim.time_s() - s0) / (Now() - t0);
  }

  // the closed loop
  const std::filesystem::path tmp =
      std::filesystem::temp_directory_path() /
      ("rover-bench-loop-" + std::to_string(static_cast<long>(Now() * 1e3)));
  std::filesystem::create_directories(tmp);
  RunRequest req;
  req.scene = scene;
  req.mode = a.GetOr("--mode", "multi");
  req.classifier = a.GetOr("--classifier", "image");
  req.seed = static_cast<std::uint64_t>(seed);
  req.out_dir = (tmp / "run").string();
  if (sim_seconds > 0.0) {
    req.config_path = (tmp / "config.json").string();
    WriteFileAtomic(req.config_path,
                    nlohmann::json{{"runner", {{"timeout_s", sim_seconds}}}}.dump() + "\n");
  }
  RunMetrics m;
  try {
    m = RunTraverse(req);
  } catch (...) {
    std::filesystem::remove_all(tmp);
    throw;
  }
  std::filesystem::remove_all(tmp);

  std::printf("scene %s, rover %s\n", scene.c_str(), model.name.c_str());
  std::printf("physics only (240 Hz, one thread): real-time factor %.1fx\n", physics_rtf);
  std::printf(
      "closed loop (%s/%s, seed %d): %.1f s simulated in %.1f s wall: real-time factor %.1fx "
      "(target >= 30x)\n",
      req.mode.c_str(), req.classifier.c_str(), seed, m.time_s, m.wall_time_s, m.real_time_factor);
  std::printf("  outcome %s, %.1f m, %d classifications, %d replans, %d mode switches\n",
              m.outcome.c_str(), m.distance_m, m.classifier_calls, m.replans, m.mode_switches);
  std::printf("  time per mode: efficient %.1f s, safe %.1f s, conservative %.1f s\n",
              m.efficient.time_s, m.safe.time_s, m.conservative.time_s);
  const WallProfile& w = m.wall_profile;
  const double loop_s = m.real_time_factor > 0 ? m.time_s / m.real_time_factor : 0.0;
  const auto share = [&](double s) { return loop_s > 0 ? 100.0 * s / loop_s : 0.0; };
  std::printf("  wall time of the loop (%.1f s):\n", loop_s);
  const std::pair<const char*, double> rows[] = {
      {"physics", w.physics_s},           {"lidar", w.lidar_s},
      {"obstacle map", w.obstacle_map_s}, {"depth + elevation", w.depth_s},
      {"costmap", w.costmap_s},           {"classification", w.classify_s},
      {"navigation", w.navigation_s},     {"other", w.other_s}};
  for (const auto& [name, s] : rows)
    std::printf("    %-18s %7.2f s  %5.1f %%\n", name, s, share(s));
  if (const auto path = a.Get("--json")) {
    const nlohmann::json j = {{"scene", scene},
                              {"mode", req.mode},
                              {"classifier", req.classifier},
                              {"seed", seed},
                              {"physics_real_time_factor", physics_rtf},
                              {"loop_real_time_factor", m.real_time_factor},
                              {"simulated_s", m.time_s},
                              {"wall_s", m.wall_time_s},
                              {"outcome", m.outcome},
                              {"efficient_s", m.efficient.time_s},
                              {"safe_s", m.safe.time_s},
                              {"conservative_s", m.conservative.time_s},
                              {"wall_profile_s",
                               {{"physics", w.physics_s},
                                {"lidar", w.lidar_s},
                                {"obstacle_map", w.obstacle_map_s},
                                {"depth_elevation", w.depth_s},
                                {"costmap", w.costmap_s},
                                {"classification", w.classify_s},
                                {"navigation", w.navigation_s},
                                {"other", w.other_s}}}};
    WriteFileAtomic(*path, j.dump(2) + "\n");
  }
  return kExitOk;
}

}  // namespace rover::tools
