// `rover traverse SCENE --mode ...`: one closed-loop traversal and its run directory.
#include <unistd.h>

#include <cstdio>
#include <string>
#include <vector>

#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/experiment_runner.h"

namespace rover::tools {
namespace {

constexpr const char* kUsage =
    R"(usage: rover traverse SCENE --mode efficient|safe|conservative|multi
                      [--classifier image|vlm|geometric|oracle] [--seed N] [--out DIR]
                      [--rover NAME|FILE] [--config FILE] [--vlm-config FILE] [--model DIR]
                      [--save-frames] [--save-plans] [--pose truth|estimated]

Drives the rover from the scene's start through its waypoints to the goal, closed loop, in
simulated time. --mode multi switches modes on the classifier's answers (default classifier:
the onboard image model; 'vlm' when an endpoint is configured). Writes DIR (default
runs/<scene>-<mode>-<seed>): metrics.json, config.json, trajectory.csv, events.jsonl, map.png
and, with --save-frames, the camera frames; with --save-plans, plans/plan_<n>.png at each
replan (the local window the planner saw, the new path, the rover and the waypoint) and
plans/hazard_<n>.png at each hazard (the wheel tracks at the true and estimated poses).
--pose truth hands navigation and perception the simulator's pose instead of the IMU +
odometry estimate (an ablation; metrics and hazards always use the truth). --config FILE
overrides any part of config.json (e.g. {"nav": {"safe": {"check_motion": false}}}).
Exit 0 on success, 1 when the run failed (hazard, stuck, no path, timeout), 2 on bad input.

examples:
  rover traverse flat --mode efficient --seed 1 --out runs/flat-efficient
  rover traverse mixed --mode multi --classifier image --out runs/mixed-multi
)";

}  // namespace

int RunTraverse(const std::vector<std::string>& args) {
  const ParsedArgs a = ParseArgs(args, {{"--mode"},
                                        {"--classifier"},
                                        {"--seed"},
                                        {"--out"},
                                        {"--rover"},
                                        {"--config"},
                                        {"--vlm-config"},
                                        {"--model"},
                                        {"--save-frames", false},
                                        {"--save-plans", false},
                                        {"--pose"}});
  if (a.help()) {
    std::printf("%s", kUsage);
    return kExitOk;
  }
  if (a.positional().size() != 1) throw UsageError("expected one SCENE argument");
  RunRequest req;
  req.scene = a.positional()[0];
  req.mode = a.Require("--mode");
  req.classifier = a.GetOr("--classifier", "image");
  const int seed = a.GetInt("--seed", 1);
  if (seed < 0) throw UsageError("--seed: must be >= 0");
  req.seed = static_cast<std::uint64_t>(seed);
  req.rover = a.GetOr("--rover", "default");
  req.config_path = a.GetOr("--config", "");
  req.vlm_config = a.GetOr("--vlm-config", "");
  req.image_model = a.GetOr("--model", "");
  req.save_frames = a.Has("--save-frames");
  req.save_plans = a.Has("--save-plans");
  req.pose = a.GetOr("--pose", "estimated");
  std::string scene_name = req.scene;
  for (char& c : scene_name)
    if (c == '/' || c == '.') c = '_';
  req.out_dir =
      a.GetOr("--out", "runs/" + scene_name + "-" + req.mode + "-" + std::to_string(seed));

  const bool tty = ::isatty(STDOUT_FILENO);
  ProgressFn progress;
  if (tty) {
    progress = [](double t, double to_go, nav::Mode mode) {
      std::printf("\r  t %7.1f s   %7.1f m to go   %-12s", t, to_go, nav::ToString(mode));
      std::fflush(stdout);
    };
  }
  const RunMetrics m = tools::RunTraverse(req, progress);
  if (tty) std::printf("\r%70s\r", "");
  std::printf(
      "%s %s%s seed %llu: %s%s%s — %.1f s, %.1f m, %.1f Wh, %d hazards, %d switches (%.0fx real "
      "time) -> %s\n",
      m.scene.c_str(), m.mode.c_str(), m.mode == "multi" ? ("/" + m.classifier).c_str() : "",
      static_cast<unsigned long long>(m.seed), m.outcome.c_str(),
      m.failure_reason.empty() ? "" : ": ", m.failure_reason.c_str(), m.time_s, m.distance_m,
      m.energy_wh, m.hazards, m.mode_switches, m.real_time_factor, req.out_dir.c_str());
  return m.success ? kExitOk : kExitFailed;
}

}  // namespace rover::tools
