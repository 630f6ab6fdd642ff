#pragma once
/// The record of one closed-loop run (`rover traverse`), as its run directory holds it:
///   metrics.json        RunMetrics below (written LAST: its presence marks a complete run)
///   config.json         the fully resolved configuration (scene, rover, nav, perception, runner)
///   trajectory.csv      one row per control tick, columns kTrajectoryColumns
///   events.jsonl        one JSON object per line: {"t_s", "kind", ...} with kind one of
///                       mode_switch, replan, classification, hazard, waypoint, outcome
///   map.png             global costmap with the path coloured by mode, hazards, waypoints
///   frames/             with --save-frames: camera images and their classifications
/// A run directory is staged and renamed into place, so a killed run leaves no directory that
/// looks complete.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace rover::tools {

/// Time, distance and energy spent in one navigation mode.
struct ModeSplit {
  double time_s{0.0};
  double distance_m{0.0};
  double energy_wh{0.0};

  template <class A>
  void Serialize(A* a) {
    a->Visit("time_s", &time_s);
    a->Visit("distance_m", &distance_m);
    a->Visit("energy_wh", &energy_wh);
  }
};

/// Distance driven in one mode on ground of each true class (the exposure: efficient mode on
/// rocky ground is a risk even without a hit).
struct ClassExposure {
  double flat_m{0.0};
  double rocky_m{0.0};
  double challenging_m{0.0};

  template <class A>
  void Serialize(A* a) {
    a->Visit("flat_m", &flat_m);
    a->Visit("rocky_m", &rocky_m);
    a->Visit("challenging_m", &challenging_m);
  }
};

/// Where the loop's wall time went (seconds on this machine): what bounds the real-time factor.
struct WallProfile {
  double physics_s{0.0};       ///< stepping the world (sim::RoverSim::StepTo)
  double lidar_s{0.0};         ///< lidar scans (ray casting)
  double obstacle_map_s{0.0};  ///< OctoMap insert + extraction + merge
  double depth_s{0.0};         ///< depth images and their fusion into the elevation map
  double costmap_s{0.0};       ///< traversability cost + merge
  double classify_s{0.0};      ///< camera render + classifier (or oracle / geometric mapping)
  double navigation_s{0.0};    ///< local window, path check, mode step (planning, control)
  double other_s{0.0};         ///< the rest: safety monitor, metrics, trajectory rows, events

  template <class A>
  void Serialize(A* a) {
    a->Visit("physics_s", &physics_s);
    a->Visit("lidar_s", &lidar_s);
    a->Visit("obstacle_map_s", &obstacle_map_s);
    a->Visit("depth_s", &depth_s);
    a->Visit("costmap_s", &costmap_s);
    a->Visit("classify_s", &classify_s);
    a->Visit("navigation_s", &navigation_s);
    a->Visit("other_s", &other_s);
  }
};

struct RunMetrics {
  // what was run
  std::string scene;       ///< preset name or path as given
  std::string mode;        ///< efficient | safe | conservative | multi
  std::string classifier;  ///< image | vlm | geometric | oracle | none (single mode)
  std::uint64_t seed{0};
  // outcome
  bool success{false};
  std::string outcome;         ///< success | hazard | stuck | no_path | timeout | blowup
  std::string failure_reason;  ///< human-readable; empty on success
  // totals (true pose)
  double time_s{0.0};      ///< simulated time to the end of the run
  double distance_m{0.0};  ///< path length driven (true pose)
  double energy_wh{0.0};
  double route_length_m{0.0};  ///< start → waypoints → goal, straight segments
  double final_goal_distance_m{0.0};
  // split by the mode that was driving
  ModeSplit efficient;
  ModeSplit safe;
  ModeSplit conservative;
  ClassExposure efficient_exposure;
  ClassExposure safe_exposure;
  ClassExposure conservative_exposure;
  // navigation
  int replans{0};
  int mode_switches{0};
  int waypoints_skipped{0};  ///< intermediate waypoints the navigation gave up (no path for T)
  /// Step downs to the efficient mode the guard turned into the safe mode, and efficient
  /// stretches it ended, because the map showed a rock on the blind path (nav/mode_manager.h
  /// EfficientGuardParams).
  int efficient_guard_holds{0};
  int hazards{0};  ///< hazard events of every kind
  int rock_strikes{0};
  double min_rock_clearance_m{0.0};  ///< closest approach of the rover footprint to a rock (true)
  // localisation: the pose navigation saw against the truth (horizontal)
  int pose_fixes{0};             ///< scan-to-map registrations taken (perception/scan_registration.h)
  int pose_fixes_refused{0};     ///< registrations refused (too few points, too large, misfit)
  double pose_fix_total_m{0.0};  ///< sum of the horizontal corrections taken
  /// The odometry's scale learned from the fixes at the end (perception/odometry_scale.h), and
  /// the legs between fixes it was learned from.
  double odometry_scale{1.0};
  int odometry_scale_legs{0};
  double pose_error_max_m{0.0};  ///< largest |estimated − true| position over the run
  double pose_error_final_m{0.0};
  // classification
  int classifier_calls{0};
  int classifier_failures{0};
  double classifier_latency_mean_s{0.0};  ///< applied latency (simulated)
  double classifier_latency_max_s{0.0};
  int classifications_scored{0};  ///< classifications with an oracle answer to compare with
  int classifications_correct{0};
  // cost of the run on this machine
  double wall_time_s{0.0};
  double real_time_factor{0.0};  ///< simulated time / wall time of the loop (loading excluded)
  WallProfile wall_profile;

  template <class A>
  void Serialize(A* a) {
    a->Visit("scene", &scene);
    a->Visit("mode", &mode);
    a->Visit("classifier", &classifier);
    a->Visit("seed", &seed);
    a->Visit("success", &success);
    a->Visit("outcome", &outcome);
    a->Visit("failure_reason", &failure_reason);
    a->Visit("time_s", &time_s);
    a->Visit("distance_m", &distance_m);
    a->Visit("energy_wh", &energy_wh);
    a->Visit("route_length_m", &route_length_m);
    a->Visit("final_goal_distance_m", &final_goal_distance_m);
    a->Visit("efficient", &efficient);
    a->Visit("safe", &safe);
    a->Visit("conservative", &conservative);
    a->Visit("efficient_exposure", &efficient_exposure);
    a->Visit("safe_exposure", &safe_exposure);
    a->Visit("conservative_exposure", &conservative_exposure);
    a->Visit("replans", &replans);
    a->Visit("mode_switches", &mode_switches);
    a->Visit("waypoints_skipped", &waypoints_skipped);
    a->Visit("efficient_guard_holds", &efficient_guard_holds);
    a->Visit("hazards", &hazards);
    a->Visit("rock_strikes", &rock_strikes);
    a->Visit("min_rock_clearance_m", &min_rock_clearance_m);
    a->Visit("pose_fixes", &pose_fixes);
    a->Visit("pose_fixes_refused", &pose_fixes_refused);
    a->Visit("pose_fix_total_m", &pose_fix_total_m);
    a->Visit("odometry_scale", &odometry_scale);
    a->Visit("odometry_scale_legs", &odometry_scale_legs);
    a->Visit("pose_error_max_m", &pose_error_max_m);
    a->Visit("pose_error_final_m", &pose_error_final_m);
    a->Visit("classifier_calls", &classifier_calls);
    a->Visit("classifier_failures", &classifier_failures);
    a->Visit("classifier_latency_mean_s", &classifier_latency_mean_s);
    a->Visit("classifier_latency_max_s", &classifier_latency_max_s);
    a->Visit("classifications_scored", &classifications_scored);
    a->Visit("classifications_correct", &classifications_correct);
    a->Visit("wall_time_s", &wall_time_s);
    a->Visit("real_time_factor", &real_time_factor);
    a->Visit("wall_profile", &wall_profile);
  }
};

/// trajectory.csv columns, in order (header row = these names).
inline constexpr std::array<const char*, 21> kTrajectoryColumns{"t_s",
                                                                "x_m",
                                                                "y_m",
                                                                "z_m",
                                                                "yaw_rad",
                                                                "roll_rad",
                                                                "pitch_rad",
                                                                "est_x_m",
                                                                "est_y_m",
                                                                "est_yaw_rad",
                                                                "speed_mps",
                                                                "cmd_v_mps",
                                                                "cmd_w_radps",
                                                                "mode",
                                                                "class",
                                                                "true_class",
                                                                "power_w",
                                                                "energy_wh",
                                                                "goal_distance_m",
                                                                "est_roll_rad",
                                                                "est_pitch_rad"};

}  // namespace rover::tools
