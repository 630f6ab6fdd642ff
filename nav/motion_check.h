#pragma once
/// Motion check: does a velocity command keep the wheels off what they must not touch?
///
/// The planner checks the wheel tracks along each step of its path (nav/straddle.h), but the
/// rover does not move along the path's steps: it turns on the spot where the path bends, arcs
/// where pure pursuit cuts a corner, and starts from wherever it stands. On a skid-steered rover
/// 3.3 m long a turn on the spot swings the corner wheels through a circle 1.9 m in radius: a
/// rock just straddled is then under a rear wheel. Like Nav2's Regulated Pure Pursuit with
/// use_collision_detection, the grid modes project each command forward over a short horizon
/// (the unicycle model, exact arcs) and test the wheel tracks at every projected pose at its exact
/// heading on the map they plan on (the planner's heading-bin masks are 22.5° coarse: a wheel
/// 1.9 m out moves 0.37 m across a bin).
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "nav/grid_map.h"
#include "nav/pure_pursuit.h"
#include "nav/straddle.h"

namespace rover::nav {

struct MotionCheckParams {
  double horizon_s{1.5};  ///< how far ahead a command is projected, (0, 30] s
  double dt_s{0.1};       ///< spacing of the projected poses, (0, 1] s
  /// Heading change between projected poses at most this (a turn on the spot is sampled finer
  /// than dt_s allows at a fast yaw rate), (0, 1] rad; a heading bin is 0.39 rad wide.
  double max_yaw_step_rad{0.1};
  /// A turn on the spot begins only below this speed (the rover stops first), [0, 5] m/s.
  double max_turn_start_speed_mps{0.05};
  /// Clearance added to the tracks' margin_m when checking a turn on the spot, [0, 2] m: the
  /// turn swings the rear wheels 1.9 m out, where the estimate's heading and position errors and
  /// those of rocks mapped from afar add up (0.4 m seen on mixed after 120 m). 0 by default:
  /// 0.2 m saved one mixed run and lost one rocky run in twelve (no net gain measured).
  double turn_margin_m{0.0};
  /// Clearance the checks keep between a wheel and a cell it must not touch, [0, 2] m; less
  /// than the planner's (StraddleParams::margin_m, 0.1 m), so that a path the planner threads
  /// between rocks leaves room for the rover's tracking error: with equal clearances a rover a
  /// few centimetres off such a path, or a few degrees off its heading, could neither drive on
  /// nor turn (Nav2 plans on an inflated costmap and checks the bare footprint, alike).
  double track_margin_m{0.05};

  template <class A>
  void Serialize(A* a) {
    a->Visit("horizon_s", &horizon_s);
    a->Visit("dt_s", &dt_s);
    a->Visit("max_yaw_step_rad", &max_yaw_step_rad);
    a->Visit("max_turn_start_speed_mps", &max_turn_start_speed_mps);
    a->Visit("turn_margin_m", &turn_margin_m);
    a->Visit("track_margin_m", &track_margin_m);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

/// The poses of a rover starting at X_WR under the constant command `cmd` (v, ω) for
/// `duration_s`, spaced by at most dt_s and max_yaw_step_rad, the last at duration_s; the start
/// pose is not included.
std::vector<Eigen::Isometry2d> ProjectCommand(const Eigen::Isometry2d& X_WR,
                                              const DriveCommand& cmd, double duration_s,
                                              const MotionCheckParams& params);

/// What the motions out of X_WR are judged with: `tracks` when the start pose is clear with
/// `start_tracks`; else the bare wheels (no margin), with the cells under them at X_WR exempt:
/// a rover that came within its clearance of a rock may move on, one that the map shows with a
/// wheel on a cell may move off it, and no wheel may move onto any other cell. (Every motion was
/// allowed there once: on Gale, multi seed 4, a wheel standing at the edge of mapped rock 8047
/// made the turn on the spot that swung the rear wheel into it.) The start seeds' legs and the
/// planner's start escape judge by the same rule.
struct StartJudgement {
  StraddleParams tracks;
  std::vector<int> exempt;  ///< ascending cell indices
};
StartJudgement JudgeStart(const GridMap& map, const std::string& layer,
                          const StraddleParams& tracks, const StraddleParams& start_tracks,
                          const Eigen::Isometry2d& X_WR);

/// True when the wheel tracks are clear (TracksClearAt on `layer`, at the exact heading) at every
/// pose ProjectCommand gives for `duration_s`. When the start pose's own tracks are blocked (the
/// map shows something under a wheel that the rover stands beside or on), the cells under the
/// bare wheels there do not refuse a command, since refusing every motion would leave it there
/// (the planner's start exemption, for the same reason); any other cell still does. `blocking_W`, when given and the command is refused, receives the blocking cell.
/// With `unknown_blocks`, the tracks must also stay on observed cells, but for those under the
/// rover at its start pose (a turn on the spot swings the rear wheels over ground no sensor has
/// seen). `start_tracks`, when given, is what the start pose is tested with (e.g. without the
/// extra clearance a turn is checked with), else `tracks`.
bool CommandClear(const GridMap& map, const std::string& layer, const StraddleParams& tracks,
                  const Eigen::Isometry2d& X_WR, const DriveCommand& cmd, double duration_s,
                  const MotionCheckParams& params, Eigen::Vector2d* blocking_W = nullptr,
                  bool unknown_blocks = false, const StraddleParams* start_tracks = nullptr);

/// The poses pure pursuit would drive the rover through over `duration_s` (closed loop: the
/// controller re-run every dt_s on the unicycle model from X_WR, as Nav2's controllers roll
/// out their candidate commands), for checking a drive rather than a constant arc, which
/// overstates how far a small steering correction takes the wheels off the path. The rover is
/// taken to reach each command's speed at once. Stops early where pure pursuit reaches the
/// path's end. `state` is copied, not changed. The start pose is not included.
std::vector<Eigen::Isometry2d> RolloutPursuit(const Eigen::Isometry2d& X_WR, const Path2& path_W,
                                              double target_speed_mps, double measured_speed_mps,
                                              const PurePursuitParams& pursuit,
                                              const PurePursuitState& state, double duration_s,
                                              const MotionCheckParams& params);

/// True when TracksClearAt holds at every pose of `poses` (see CommandClear for the start-pose
/// exemption and for blocking_W). Cells in `exempt_cells` (ascending indices) do not block
/// either (e.g. PathTrackCells of the way the rover came).
bool PosesClear(const GridMap& map, const std::string& layer, const StraddleParams& tracks,
                const Eigen::Isometry2d& X_WR, const std::vector<Eigen::Isometry2d>& poses,
                Eigen::Vector2d* blocking_W = nullptr,
                const std::vector<int>* exempt_cells = nullptr);

/// The cells (ascending indices, each once) of `layer` with cost >= tracks.obstacle_cost under
/// the bare tracks (no margin) of a rover on `path_W`, heading along it, every spacing_m of its
/// length: the ground a rover that drove the path had under its wheels.
std::vector<int> PathTrackCells(const GridMap& map, const std::string& layer,
                                const StraddleParams& tracks, const Path2& path_W,
                                double spacing_m = 0.1);

/// The eight grid directions (bit k: k·45° counter-clockwise from +x) a rover at X_WR cannot
/// turn to on the spot, the shorter way, without sweeping a track over a cell TracksClearAt
/// refuses (the headings sampled every max_yaw_step_rad / 2). 0 when the pose's own tracks are
/// blocked already (nothing to judge by) and when every direction is: the planner then plans
/// as if unconstrained, rather than not at all.
std::uint8_t BlockedTurnDirections(const GridMap& map, const std::string& layer,
                                   const StraddleParams& tracks, const Eigen::Isometry2d& X_WR,
                                   const MotionCheckParams& params,
                                   const StraddleParams* start_tracks = nullptr);

}  // namespace rover::nav
