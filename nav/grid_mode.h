#pragma once
/// The two map-based modes, one class with two configurations:
///  - safe (rocky terrain, §III-D): A* on the binarised local obstacle map; replans on a new
///    waypoint or when the path meets an obstacle; 0.8 m/s;
///  - conservative (challenging terrain, §III-E): A* on the local costmap (cost-weighted);
///    replans on collision or when the path meets cost above a tolerance; 0.5 m/s.
/// Both also take the map server's replan signal, and replan when the path ends on the local
/// map's border (waypoint beyond the window) and the rover nears that end.
#include <array>
#include <cstdint>
#include <optional>
#include <utility>
#include <vector>

#include "nav/astar.h"
#include "nav/bspline.h"
#include "nav/motion_check.h"
#include "nav/navigation_mode.h"
#include "nav/oscillation.h"
#include "nav/pure_pursuit.h"
#include "nav/start_seeds.h"

namespace rover::nav {

/// When the grid modes plan from the heading-aware starts (nav/start_seeds.h).
enum class SeededStart {
  kOff,
  kAfterRefusal,  ///< after the motion check refused the way a path set off (and during a lead-in)
  kAlways,        ///< every plan (an ablation: the rover then turns and drives a leg at each)
};
inline constexpr std::array<std::pair<SeededStart, const char*>, 3> kSeededStartNames{{
    {SeededStart::kOff, "off"},
    {SeededStart::kAfterRefusal, "after_refusal"},
    {SeededStart::kAlways, "always"},
}};
inline constexpr const auto& EnumNames(SeededStart) { return kSeededStartNames; }

struct GridModeParams {
  double speed_mps{0.8};  ///< path-following speed, 0.01..10
  /// The A* ends within 1.5 m of a waypoint that sits on an obstacle: inside the map server's
  /// 4 m at which an intermediate waypoint counts as passed (MapServerParams::
  /// waypoint_reached_m); the goal is passed when the mode stops at that path's end.
  AStarParams astar{.cost_model = CostModel::kBinary,
                    .unknown_policy = UnknownPolicy::kFree,
                    .goal_region_m = 1.5,
                    .straddle = {}};
  bool smooth_path{true};  ///< B-spline the A* path (staying on passable cells)
  SmoothingParams smoothing;
  PurePursuitParams pursuit{
      .lookahead_gain_s = 1.5, .min_lookahead_m = 1.0, .max_lookahead_m = 3.0};
  /// Replan when a new map shows cost ≥ this on the path; 100 = collisions only, 1..100.
  double cost_tolerance{100.0};
  double retry_period_s{1.0};  ///< after a failed plan, retry at most this often, 0..60 s
  /// Replan when the path ends on the map border and less than this remains, 0..100 m.
  double horizon_replan_m{5.0};
  /// Stop when the path is blocked within this distance and no new plan exists, 0..50 m.
  double stop_distance_m{2.0};
  /// Check a turn on the spot over the whole turn (nav/motion_check.h): one that sweeps a wheel
  /// track over a straddle or lethal cell is refused, and the rover stops and plans again from
  /// where it stands, setting off only in directions it can turn to.
  bool check_motion{true};
  /// With check_motion: also check each driving command (v ≠ 0) over motion_check.horizon_s
  /// against mapped obstacles. Pure pursuit cuts the path's corners, so the wheels do not run
  /// where the planner checked them; a refused command is retried with the tightest look-ahead
  /// (min_lookahead_m: the rover keeps to the checked path), and if that is refused too the rover
  /// stops and plans again from where it stands.
  bool check_drive{true};
  /// A turn on the spot to the carrot that the motion check refuses falls back as a refused
  /// drive does (Recover: straight on, a turn to the path's own direction, backing away) before
  /// the rover stops to plan again; else it stops at once.
  bool recover_refused_turns{true};
  /// The path check and the smoothing test the wheel tracks at the path's exact heading (every
  /// 0.1 m), else with the planner's 22.5° heading-bin masks.
  bool exact_track_checks{true};
  /// The path check tests the wheel tracks from this far ahead of the rover's projection on the
  /// path (the inflation from one half-width out, so the rover can back out of a band),
  /// 0..10 m.
  double track_check_from_m{0.3};
  /// With check_motion: plan to set off only in directions the rover can turn to on the spot
  /// (PlanInputs::start_blocked_directions); when no such plan exists, plan without it.
  bool constrain_start_turns{true};
  MotionCheckParams motion_check;
  /// Back-ups (check_drive) allowed within 1 m of the first before the mode gives the place up:
  /// it then reports no plan of its own there (the mode manager escalates, or the run stops)
  /// instead of backing and returning for ever, 1..100.
  int max_backups_here{3};
  /// With check_drive: a path that leads away behind the rover where the turn to face it is
  /// refused is followed tail first (Recover, "reverse") before backing away straight.
  bool reverse_along_path{true};
  /// When no path leaves the start, plan once more with the cells this close to it judged on
  /// the bare wheels (PlanInputs::start_track_escape_m), the cells the map shows under them
  /// where the rover stands exempt and its own heading a heading it may set off along: a rover
  /// that stopped within the planner's margin of a rock, on a mapped cell, or between the
  /// planner's heading bins is otherwise walled in where it stands. 0..5 m; 0 = off.
  double start_track_escape_m{0.5};
  /// After the motion check refused the way a path sets off (the mode stopped to plan again
  /// where it stands), plan from the heading-aware starts (nav/start_seeds.h) and drive the
  /// path's first leg as planned (a turn on the spot, then straight), checked each tick.
  SeededStart seeded_start{SeededStart::kAfterRefusal};
  StartSeedParams start_seeds;
  /// Seeded plans allowed within 1 m of the first before the mode plans as without them, 1..100.
  int max_seeded_plans_here{4};
  /// Walled in: when the mode has stood still with nothing it may drive (no path, or every way
  /// off refused) for retreat_after_s, it retraces the way it came (ModeInput::trail_W, ground
  /// its wheels have just been on) for retreat_m, tail first (or nose first if it faces the way
  /// back; a rover standing across it, more than 57° off either, first turns on the spot to the
  /// nearer of the two where that turn is clear, else arcs onto it), each step rolled out and
  /// checked, then plans again from there, seeded. 0..30 m;
  /// 0 = off, the safe mode's default (its no-plan escalates to the conservative mode); the
  /// conservative mode retreats 4 m (ConservativeModeDefaults). Driving back over ground mapped
  /// earlier needs the pose to agree with the map: on odometry alone (3 % slip on challenging
  /// ground) challenging conservative struck rocks 3 times in 5 runs doing it.
  double retreat_m{0.0};
  double retreat_after_s{4.0};  ///< 0.1..600 s
  /// Extra clearance the retreat's checks keep, 0..2 m: it drives back over ground mapped a
  /// while ago, with the pose estimate's drift since.
  double retreat_margin_m{0.3};
  /// Retreats that start within 2 × retreat_m of the first before the mode gives the place up
  /// (it then reports no plan of its own, as before), 1..100.
  int max_retreats_here{2};
  /// A trap memory: when a place's retreats are used up and the mode is still walled in there
  /// (every plan's first motion refused, the seeds and back-ups spent), it remembers the place,
  /// retreats trap_retreat_m along the way it came, and plans from then on with the cells within
  /// trap_radius_m of each remembered place lethal, so that the A* takes another gap (the
  /// rock-cluster traps of mixed and Gale: a path found every tick, its first motion refused,
  /// until the mission stopped). A place the rover stands in is not avoided. 0..10 m; 0 = off
  /// (the safe mode's default: its no-plan escalates; the conservative mode avoids 1.5 m).
  double trap_radius_m{0.0};
  double trap_retreat_m{8.0};  ///< (0, 30] m
  int max_traps{4};            ///< places remembered at most, 1..100
  /// Going nowhere (nav/oscillation.h): driving min_driven_m within radius_m for window_s, the
  /// mode gives the place up, reporting no plan of its own and holding the rover for
  /// oscillation_hold_s (the mode manager escalates), then plans afresh. Off by default (the
  /// conservative mode, which has no safer mode to hand over to, keeps its retreats and trap
  /// memory: with the check, Gale conservative seeds 6, 7 and 9, working back and forth to the
  /// goal among rocks, stopped short of it); SafeModeDefaults turns it on.
  OscillationParams oscillation{.window_s = 0.0};
  double oscillation_hold_s{15.0};  ///< 1..600 s, above the manager's escalation_timeout_s

  template <class A>
  void Serialize(A* a) {
    a->Visit("speed_mps", &speed_mps);
    a->Visit("astar", &astar);
    a->Visit("smooth_path", &smooth_path);
    a->Visit("smoothing", &smoothing);
    a->Visit("pursuit", &pursuit);
    a->Visit("cost_tolerance", &cost_tolerance);
    a->Visit("retry_period_s", &retry_period_s);
    a->Visit("horizon_replan_m", &horizon_replan_m);
    a->Visit("stop_distance_m", &stop_distance_m);
    a->Visit("check_motion", &check_motion);
    a->Visit("check_drive", &check_drive);
    a->Visit("recover_refused_turns", &recover_refused_turns);
    a->Visit("exact_track_checks", &exact_track_checks);
    a->Visit("track_check_from_m", &track_check_from_m);
    a->Visit("constrain_start_turns", &constrain_start_turns);
    a->Visit("motion_check", &motion_check);
    a->Visit("max_backups_here", &max_backups_here);
    a->Visit("reverse_along_path", &reverse_along_path);
    a->Visit("start_track_escape_m", &start_track_escape_m);
    a->Visit("seeded_start", &seeded_start);
    a->Visit("start_seeds", &start_seeds);
    a->Visit("max_seeded_plans_here", &max_seeded_plans_here);
    a->Visit("retreat_m", &retreat_m);
    a->Visit("retreat_after_s", &retreat_after_s);
    a->Visit("retreat_margin_m", &retreat_margin_m);
    a->Visit("max_retreats_here", &max_retreats_here);
    a->Visit("trap_radius_m", &trap_radius_m);
    a->Visit("trap_retreat_m", &trap_retreat_m);
    a->Visit("max_traps", &max_traps);
    a->Visit("oscillation", &oscillation);
    a->Visit("oscillation_hold_s", &oscillation_hold_s);
  }
  void Validate() const;  ///< names nested fields ("astar.cost_weight")
};

/// The safe mode's defaults: binary A*, unknown cells free (the obstacle map marks what it saw),
/// a 1 m band past the inflation where steps cost up to 3×, 0.8 m/s, no seeded starts (its
/// no-plan escalates to the conservative mode, which has them).
GridModeParams SafeModeDefaults();
/// The conservative mode's defaults: cost-weighted A* (α = 3), unknown cells costly, replan on
/// cost ≥ 70, 0.5 m/s. It rolls its drives out as the safe mode does (check_drive): over seeds
/// 1–5 of rocky and challenging conservative and mixed conservative and multi, 3 rock strikes
/// against 10 without it, and rocky conservative 4 of 5 against 3 of 5. The checks keep the
/// planner's clearance. The exact track checks and the A* turn sweep are on, as in the safe
/// mode: with the heading bins alone the A* kept proposing a gap the motion check, at the exact
/// heading, then refused (mixed multi seed 2, in a run with another safe-mode variant, ran at
/// the rocks at (383, 45.7) four times in 160 s; mixed conservative seed 7 spent 19 s there);
/// with them, mixed seeds 1-10 arrive 10/10 in both multi-mode (683 s against 708 s)
/// and the conservative baseline (1063 s against 1094 s, one rock step before), Gale multi
/// 10/10 in 541 s against 561 s. (When the mode had none of its recoveries, they stopped 23 of
/// 30 runs with no path against 17.)
GridModeParams ConservativeModeDefaults();
/// `p` with the recoveries a walled-in mode that cannot hand over needs (a single-mode run):
/// seeded starts after a refusal, 4 m retreats and the trap memory, as the conservative mode
/// has them (fields already set are kept). The safe mode leaves them off where it can escalate:
/// with them, mixed and Gale multi seeds 1–10 gave one rock strike and one arrival 3.03 m off
/// the goal against none; alone, on rocky and challenging seeds 1–5, they take it from 2/5 and
/// 1/5 to 5/5 and 5/5, no hazard. The oscillation check is turned off: giving a place up only
/// helps a mode that can hand over (alone on challenging, seeds 1–3, it gave waypoints up and
/// took 294–583 s where the recoveries took 215–366 s).
GridModeParams WithOwnRecoveries(GridModeParams p);

class GridMode final : public NavigationMode {
 public:
  /// `mode` is kSafe or kConservative (demanded). @throws std::invalid_argument for bad params.
  GridMode(Mode mode, const GridModeParams& params);
  Mode mode() const override { return mode_; }
  ModeOutput Step(const ModeInput& in) override;
  /// Retreating along the trail (retreat_m).
  bool retreating() const { return retreating_; }
  const Path2& path() const override { return path_; }
  void AdoptPath(const Path2& path_W) override;
  void Reset() override;

  /// The last A* result (for reports and tests).
  const AStarResult& last_plan() const { return last_plan_; }

 private:
  struct PathState {
    bool blocked{false};
    double blocked_arc_m{0.0};  ///< arc length from the rover's projection to the first block
    float max_cost{kUnknownCost};
  };
  PathState CheckOnMap(const GridMap& map, const Eigen::Vector2d& p_W) const;
  /// The wheel tracks the path, drive and turn checks use (the planner's, with
  /// motion_check.track_margin_m for margin_m).
  StraddleParams CheckTracks() const;
  /// The wheel tracks a turn on the spot is checked with (CheckTracks + turn_margin_m).
  StraddleParams TurnTracks() const;
  struct SafeChoice {
    std::optional<DriveCommand> cmd;
    std::string fallback;  ///< empty when the pursuit command itself is sent
    std::optional<Eigen::Vector2d> blocked_at_W;
  };
  /// The command to send: `pursuit`'s, unless it is a turn on the spot while the rover still
  /// rolls (then a stop first: "settle"), one that CommandClear refuses (then nullopt:
  /// "replan"), or one over unobserved ground (then pure pursuit's arc: "arc_unobserved"); a
  /// driving command CommandClear refuses (check_drive) is replaced by the tight-look-ahead one
  /// ("tight") or, if that is refused too, by nullopt ("replan_drive").
  SafeChoice SafeCommand(const ModeInput& in, const PurePursuitOutput& pursuit,
                         const PurePursuitParams& pp);
  /// True when the rover still rolls faster than a turn on the spot may start from.
  bool Rolling(const ModeInput& in) const;
  /// True when the rover rolls backward so fast (ReverseAlongPath).
  bool Reversing(const ModeInput& in) const;
  /// A stop before a turn on the spot ("settle").
  static SafeChoice Settle();
  /// CommandClear for a turn on the spot: the sweep with TurnTracks, the start with CheckTracks.
  bool TurnClear(const ModeInput& in, const DriveCommand& turn, double turn_s, bool unknown_blocks,
                 Eigen::Vector2d* blocking_W = nullptr) const;
  /// The turn on the spot through `remaining_rad` (counter-clockwise positive) at the rotate
  /// yaw rate, slowing into its end (2 × the remaining angle per second), if TurnClear holds for
  /// the whole of it (unknown ground blocking); else nullopt.
  std::optional<DriveCommand> ClearSpotTurn(const ModeInput& in, double remaining_rad) const;
  /// PosesClear for pure pursuit with `pp` rolled out over motion_check.horizon_s.
  bool PursuitClear(const ModeInput& in, const PurePursuitParams& pp,
                    Eigen::Vector2d* blocking_W = nullptr,
                    const StraddleParams* tracks = nullptr,
                    const std::vector<int>* exempt_cells = nullptr) const;
  /// SafeCommand's check of a driving command (check_drive).
  SafeChoice SafeDrive(const ModeInput& in, const PurePursuitOutput& pursuit,
                       const PurePursuitParams& pp);
  /// When pure pursuit's command is refused: straight on at speed_mps if the path runs near the
  /// heading and that is clear ("straight"), else a turn on the spot to the path's direction if
  /// clear ("face_path", after "settle" while rolling), else, for a path behind the rover,
  /// reversing along it ("reverse", ReverseAlongPath), else backing away ("back_up", at most
  /// max_backups_here times in one place, then "stuck"), else nullopt ("replan_drive").
  SafeChoice Recover(const ModeInput& in, const PurePursuitParams& pp, double speed_mps,
                     const Eigen::Vector2d& blocking);
  /// Pure pursuit of the path tail first, for a path that leads away behind the rover where the
  /// turn to face it is refused: the pursuit of a rover turned round (yaw + π), sent as (−v, ω),
  /// at half the mode's speed, rolled out and its tracks checked at the real headings. nullopt
  /// when the carrot is not behind the rover or the rollout is not clear. `tracks`: what the
  /// rollout is checked with (default CheckTracks); `advanced`, when given and a command is
  /// returned, receives the pursuit state after this step; cells in `exempt_cells` do not
  /// refuse it (PosesClear).
  std::optional<DriveCommand> ReverseAlongPath(const ModeInput& in, const PurePursuitParams& pp,
                                               const StraddleParams* tracks = nullptr,
                                               PurePursuitState* advanced = nullptr,
                                               const std::vector<int>* exempt_cells = nullptr) const;
  /// The wheel tracks a retreat is checked with (CheckTracks + retreat_margin_m).
  StraddleParams RetreatTracks() const;
  ReplanReason Trigger(const ModeInput& in, const PathState& state) const;
  /// Plan if due, then follow the path (Step, less the map update and the retreat).
  ModeOutput PlanAndFollow(const ModeInput& in);
  /// Starts a retreat (retreat_m) if the mode has stood still with nothing to drive for
  /// retreat_after_s, the trail is long enough and the place has retreats left.
  bool StartRetreat(const ModeInput& in, double length_m);
  /// The trap memory (trap_radius_m): remembers the place and starts the long retreat, when the
  /// place's retreats are used up.
  bool AbandonTrap(const ModeInput& in);
  /// `map` with the cells within trap_radius_m of the remembered traps lethal (not a trap within
  /// trap_radius_m + 0.5 m of the rover), in `scratch`; `map` itself when none applies.
  const GridMap& AvoidingTraps(const GridMap& map, const Eigen::Vector2d& p_W, GridMap* scratch) const;
  /// The retreat's command this tick: tail first along the trail (ReverseAlongPath) or, for a
  /// rover facing the way back, pure pursuit along it, either rolled out and checked. nullopt
  /// once the retreat's end is reached or no step is clear: the retreat is over.
  std::optional<DriveCommand> RetreatCommand(const ModeInput& in);
  /// Ends a retreat: no plan of its own, plan again at once, seeded.
  void EndRetreat();
  /// The first leg of a seeded plan (a StartMotion), driven before pure pursuit takes over.
  struct LeadIn {
    StartMotion motion;
    bool turning{true};
  };
  enum class LeadInStep { kCommand, kDone, kRefused };
  /// The lead-in's command this tick: the turn on the spot to its heading (after a stop), then
  /// the straight leg holding that heading and line; each re-checked from the current pose
  /// (the map may have changed since the plan). kDone once the leg's end is reached.
  LeadInStep LeadInCommand(const ModeInput& in, DriveCommand* cmd, std::string* fallback);
  /// Stop, give the plan up and plan again from here at once, seeded (a refused motion).
  void StopToReplan(ModeOutput* out);
  /// A seeded plan may be made here (seeded_start, max_seeded_plans_here: those that gave a
  /// path count).
  bool SeededPlanAllowed(const Eigen::Vector2d& p_W);

  Mode mode_;
  GridModeParams params_;
  AStarPlanner planner_;
  AStarResult last_plan_;
  Path2 path_;
  bool own_plan_{false};
  bool path_projected_{false};  ///< the own path ends on the map border, not at the waypoint
  std::optional<Eigen::Vector2d> planned_for_;
  std::optional<Eigen::Vector2d> backup_place_W_;  ///< where the back-ups counted began
  int backups_here_{0};
  std::optional<double> backing_until_s_;  ///< backing away (Recover) until then
  std::optional<double> last_failure_s_;
  PathState state_;  ///< the path against the latest map
  PurePursuitState pursuit_;
  std::vector<std::uint8_t> masks_;  ///< track masks of the latest local map (motion check)
  std::optional<LeadIn> lead_in_;
  bool seed_next_plan_{false};  ///< seed the next plan (if seeded_start allows it)
  std::optional<Eigen::Vector2d> seeded_place_W_;
  int seeded_here_{0};
  std::optional<double> stalled_since_s_;  ///< standing with nothing to drive since
  bool retreating_{false};                 ///< path_ is the trail back (retreat_m)
  bool retreat_tail_first_{true};
  /// A retreat that starts across the way back first turns on the spot to this heading.
  struct RetreatTurn {
    double heading_rad{0.0};
    double sign{1.0};  ///< the direction the turn was checked in
  };
  std::optional<RetreatTurn> retreat_turn_;
  std::optional<Eigen::Vector2d> retreat_place_W_;
  int retreats_here_{0};
  std::vector<Eigen::Vector2d> traps_W_;  ///< places given up (trap_radius_m)
  OscillationDetector oscillation_;
  std::optional<double> oscillation_hold_until_s_;  ///< giving the place up until then
};

}  // namespace rover::nav
