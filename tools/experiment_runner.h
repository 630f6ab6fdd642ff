#pragma once
/// The closed loop (the only place that wires sim → perception → nav → sim): one clock in
/// simulated time, physics at its fixed step, the controller at 10 Hz, sensors only when a
/// consumer needs them (the efficient mode runs no perception), the obstacle map at 1 Hz, the
/// elevation costmap at 0.5 Hz, the map server's path check at 1 Hz, classification at 0.2 Hz
/// from a camera image, applied when its latency has passed (the rover keeps driving while it
/// thinks). Navigation sees the estimated pose; metrics and the safety monitor see the truth.
#include <functional>
#include <string>

#include "nav/mode.h"
#include "tools/run_metrics.h"

namespace rover::tools {

/// Rates, latencies and ending rules of a run. Rates in Hz of simulated time.
struct RunnerParams {
  double control_rate_hz{10.0};       ///< pure pursuit, 1..100
  double obstacle_map_rate_hz{1.0};   ///< safe mode: lidar scan + OctoMap update, 0.05..20
  double elevation_map_rate_hz{0.5};  ///< conservative mode: depth scan + costmap, 0.05..20
  double local_map_size_m{20.0};      ///< side of the local windows the modes plan on, 5..200
  double image_latency_s{0.2};        ///< onboard image classifier (simulated), 0..60 s
  double geometric_latency_s{1.0};    ///< geometric classifier: mapping + fitting, 0..60 s
  double oracle_latency_s{0.0};
  /// success: the truth within this of the final waypoint when the estimate reaches it (the
  /// map server's 0.5 m goal radius, or its path's end in the A*'s 1.5 m goal region for a goal
  /// on a rock, plus the estimate's drift), 0.1..50 m
  double goal_tolerance_m{3.0};
  double timeout_s{0.0};      ///< 0: 4 × route length / 0.5 m/s + 120 s
  bool stop_on_hazard{true};  ///< rock strike, rock step, belly contact, tip-over end the run
  /// A rover still stuck this long after its stuck hazard (no progress for the safety's
  /// stuck_time_s) ends the run, 1..600 s; one that moves on drives on.
  double stuck_end_s{30.0};

  template <class A>
  void Serialize(A* a) {
    a->Visit("control_rate_hz", &control_rate_hz);
    a->Visit("obstacle_map_rate_hz", &obstacle_map_rate_hz);
    a->Visit("elevation_map_rate_hz", &elevation_map_rate_hz);
    a->Visit("local_map_size_m", &local_map_size_m);
    a->Visit("image_latency_s", &image_latency_s);
    a->Visit("geometric_latency_s", &geometric_latency_s);
    a->Visit("oracle_latency_s", &oracle_latency_s);
    a->Visit("goal_tolerance_m", &goal_tolerance_m);
    a->Visit("timeout_s", &timeout_s);
    a->Visit("stop_on_hazard", &stop_on_hazard);
    a->Visit("stuck_end_s", &stuck_end_s);
  }
  void Validate() const;
};

/// What to run.
struct RunRequest {
  std::string scene;                ///< preset, scene JSON or built directory
  std::string rover{"default"};     ///< assets/rovers/<name>.json or a path
  std::string mode{"multi"};        ///< efficient | safe | conservative | multi
  std::string classifier{"image"};  ///< image | vlm | geometric | oracle (multi only)
  std::uint64_t seed{1};
  std::string out_dir;      ///< the run directory (staged, renamed at the end)
  std::string config_path;  ///< optional JSON with "runner", "nav" overrides
  std::string vlm_config;   ///< optional VLM config file
  std::string image_model;  ///< optional image model directory
  bool save_frames{false};
  /// What navigation and perception see: "estimated" (IMU + odometry, the default, as on a real
  /// rover) or "truth" (the simulator's pose: an ablation that separates localisation error
  /// from mapping and planning). Metrics and the safety monitor always see the truth.
  std::string pose{"estimated"};
  /// Writes plans/plan_<n>.png at each replan: the mode's local window, the new path, the
  /// rover (estimated pose) and the waypoint — what the planner saw when it decided.
  bool save_plans{false};
};

/// Progress for a terminal: simulated time, distance to go, mode.
using ProgressFn = std::function<void(double t_s, double to_go_m, nav::Mode mode)>;

/// Runs one traversal and writes the run directory (see tools/run_metrics.h).
/// @throws std::invalid_argument / std::runtime_error for bad input (nothing is written then).
RunMetrics RunTraverse(const RunRequest& request, const ProgressFn& progress = {});

}  // namespace rover::tools
