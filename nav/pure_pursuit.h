#pragma once
/// Pure pursuit path tracking (Wallace et al. 1985; Coulter, CMU-RI-TR-92-01) with a dynamic
/// look-ahead and Nav2's regulated speed (Macenski et al., "Regulated Pure Pursuit", 2023):
/// slower in tight turns and on the approach to the path's end. Runs at the controller rate
/// (10 Hz); time never enters: the caller passes the measured speed.
#include <Eigen/Geometry>

#include "nav/path.h"

namespace rover::nav {

/// A velocity command for the rover base (FLU body frame).
struct DriveCommand {
  double v_mps{0.0};            ///< forward speed
  double omega_radps{0.0};      ///< yaw rate, positive to the left
  double curvature_per_m{0.0};  ///< omega / v (kept when v = 0)
};

/// Tuning for PurePursuitStep(). Lengths in metres, speeds in m/s.
struct PurePursuitParams {
  double lookahead_gain_s{1.0};     ///< look-ahead = gain × measured speed, clamped; 0..10 s
  double min_lookahead_m{1.0};      ///< lower clamp, 0.1..20
  double max_lookahead_m{6.0};      ///< upper clamp, ≥ min_lookahead_m, ≤ 50
  double max_curvature_per_m{0.5};  ///< 1 / the rover's minimum turn radius, 0.001..100
  double regulated_min_radius_m{
      4.0};                         ///< below this turn radius the speed scales by r / it, 0..100
  double approach_distance_m{2.0};  ///< within this of the end the speed scales by distance / it
  /// The turn radius the speed is regulated by: 0 = the steering's own (toward the carrot, at
  /// the dynamic look-ahead); else toward a point this far along the path (Nav2 RPP's
  /// use_fixed_curvature_lookahead / curvature_lookahead_dist), 0..50 m. At a short look-ahead the
  /// steering curvature is mostly the correction of a small offset, not the path's bend: the
  /// conservative mode's 1 m look-ahead at 0.5 m/s reads a carrot 0.13 m to the side as a 4 m
  /// turn and slows, so on challenging ground it drives below 0.3 m/s for 100 s of 370 (mixed
  /// conservative seeds 1-10). Off by default: at 3 m for both grid modes that became 31 s and
  /// the runs 6-9 % faster (mixed multi 659 s, mixed conservative 1067 s, Gale multi 526 s), but
  /// 4 of the 20 conservative runs failed (three rock strikes, one stuck) against none; for the
  /// conservative mode alone, mixed multi gave 2 of 10 arrivals 3.3-3.8 m off the goal and Gale
  /// multi no gain (582 s). The slowing it removes keeps a rover that is off its path slow until
  /// it is back on the ground the planner checked.
  double curvature_lookahead_m{0.0};
  /// Off the path by more than this, the speed scales by this / the cross-track distance: the
  /// slowing a short look-ahead's curvature gave a rover that left its path, without its reading
  /// a path's small wiggle as a turn. 0 = off, 0..10 m. Off by default: at 0.1 m with
  /// curvature_lookahead_m 3 m in the conservative mode, the conservative runs of mixed and Gale
  /// seeds 1-10 all arrived with no hazard (mixed 1101 s against 1130, Gale 609 s against 692),
  /// but multi-mode got 17 of 20 (rock steps on mixed rock 16652 and Gale rock 21966, one arrival
  /// 3.23 m off the goal) against 20 of 20.
  double cross_track_slow_m{0.0};
  double min_speed_mps{0.1};        ///< floor of the regulated speed before the goal, 0..5
  double goal_tolerance_m{0.3};     ///< the end counts as reached within this distance, 0.01..10
  double search_window_m{8.0};      ///< progress search beyond the last projection, 0.5..100
  /// Rotate in place (v = 0) while the carrot lies more than this off the heading, as Nav2's
  /// Regulated Pure Pursuit does with use_rotate_to_heading; the rover turns on the spot until the
  /// error is half of it, then drives on. For skid-steered rovers: an arc swings the front wheels
  /// wide of the path the planner checked. 0 = off (arc at the curvature clamp); 0..π rad.
  double rotate_min_angle_rad{0.0};
  double rotate_yaw_rate_radps{0.3};  ///< yaw rate of the turn on the spot, (0, 10] rad/s

  template <class A>
  void Serialize(A* a) {
    a->Visit("lookahead_gain_s", &lookahead_gain_s);
    a->Visit("min_lookahead_m", &min_lookahead_m);
    a->Visit("max_lookahead_m", &max_lookahead_m);
    a->Visit("max_curvature_per_m", &max_curvature_per_m);
    a->Visit("regulated_min_radius_m", &regulated_min_radius_m);
    a->Visit("approach_distance_m", &approach_distance_m);
    a->Visit("curvature_lookahead_m", &curvature_lookahead_m);
    a->Visit("cross_track_slow_m", &cross_track_slow_m);
    a->Visit("min_speed_mps", &min_speed_mps);
    a->Visit("goal_tolerance_m", &goal_tolerance_m);
    a->Visit("search_window_m", &search_window_m);
    a->Visit("rotate_min_angle_rad", &rotate_min_angle_rad);
    a->Visit("rotate_yaw_rate_radps", &rotate_yaw_rate_radps);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

/// Progress along the tracked path; reset (default-construct) when the path changes.
struct PurePursuitState {
  int segment{0};        ///< the segment of the last projection
  bool rotating{false};  ///< turning on the spot toward the carrot (rotate_min_angle_rad)
};

struct PurePursuitOutput {
  DriveCommand cmd;
  bool goal_reached{false};   ///< within goal_tolerance_m of the path end: cmd is zero
  double cross_track_m{0.0};  ///< distance from the rover to the path (unsigned)
  double lookahead_m{0.0};
  Eigen::Vector2d carrot_W{0, 0};
  double remaining_m{0.0};        ///< arc length from the projection to the end
  double heading_error_rad{0.0};  ///< bearing of the carrot in the body frame, (−π, π]
  bool rotating_in_place{false};  ///< cmd is a turn on the spot (v = 0)
};

/// One control step toward the carrot `lookahead` ahead of the rover's projection on path_W.
/// The curvature 2·y/d² (carrot at (x, y) in the body frame, d its distance) is clamped to
/// ±max_curvature_per_m (full lock toward a carrot behind the rover); v = target speed,
/// regulated; ω = v·κ. With rotate_min_angle_rad > 0 a carrot further off the heading gives a
/// turn on the spot instead: v = 0, ω = ±min(rotate_yaw_rate_radps, 2·|error|) (slowing into the
/// heading), until the error is below half the angle.
/// @pre !path_W.empty() (demanded), state != nullptr.
PurePursuitOutput PurePursuitStep(const Eigen::Isometry2d& X_WR, const Path2& path_W,
                                  double target_speed_mps, double measured_speed_mps,
                                  const PurePursuitParams& params, PurePursuitState* state);

}  // namespace rover::nav
