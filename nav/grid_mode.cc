#include "nav/grid_mode.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "nav/demand.h"
#include "nav/pose2.h"
#include "nav/trail.h"
#include "nav/validate.h"

namespace rover::nav {

namespace {
// the largest heading error to the path the rover drives straight on with (SafeDrive)
constexpr double kMaxStraightErrorRad = 0.5;
// backing away when the rover can neither drive on nor turn (Recover): straight back at 0.3 m/s
constexpr DriveCommand kBackUp{-0.3, 0.0, 0.0};

// a retreat's tick (GridModeParams::retreat_m)
ModeOutput RetreatOutput(const DriveCommand& cmd) {
  ModeOutput out;
  out.cmd = cmd;
  out.motion_fallback = "retreat";
  out.status = ModeStatus::kFollowing;
  out.has_own_plan = true;  // a manoeuvre of its own: the manager waits for its end
  return out;
}
}  // namespace

void GridModeParams::Validate() const {
  CheckRange("speed_mps", speed_mps, 0.01, 10.0);
  ValidateNested("astar", astar);
  ValidateNested("smoothing", smoothing);
  ValidateNested("pursuit", pursuit);
  CheckRange("cost_tolerance", cost_tolerance, 1.0, 100.0);
  CheckRange("retry_period_s", retry_period_s, 0.0, 60.0);
  CheckRange("horizon_replan_m", horizon_replan_m, 0.0, 100.0);
  CheckRange("stop_distance_m", stop_distance_m, 0.0, 50.0);
  ValidateNested("motion_check", motion_check);
  CheckRange("track_check_from_m", track_check_from_m, 0.0, 10.0);
  CheckRange("max_backups_here", max_backups_here, 1, 100);
  CheckRange("start_track_escape_m", start_track_escape_m, 0.0, 5.0);
  ValidateNested("start_seeds", start_seeds);
  CheckRange("max_seeded_plans_here", max_seeded_plans_here, 1, 100);
  CheckRange("retreat_m", retreat_m, 0.0, 30.0);
  CheckRange("retreat_after_s", retreat_after_s, 0.1, 600.0);
  CheckRange("retreat_margin_m", retreat_margin_m, 0.0, 2.0);
  CheckRange("max_retreats_here", max_retreats_here, 1, 100);
  CheckRange("trap_radius_m", trap_radius_m, 0.0, 10.0);
  CheckRange("trap_retreat_m", trap_retreat_m, 1e-3, 30.0);
  CheckRange("max_traps", max_traps, 1, 100);
  ValidateNested("oscillation", oscillation);
  CheckRange("oscillation_hold_s", oscillation_hold_s, 1.0, 600.0);
}

GridModeParams SafeModeDefaults() {
  GridModeParams p;
  // a safe mode without a plan hands over to the conservative mode (which seeds its plans)
  // rather than drive on in clutter its binary map sees less of: on mixed multi seeds 1-5,
  // seeding both modes gave 1 success and 2 rock strikes, the conservative mode alone 0 and 0
  p.seeded_start = SeededStart::kOff;
  p.astar.inflation_band_m = 1.0;
  p.astar.inflation_band_weight = 2.0;
  p.oscillation.window_s = 60.0;
  // the safe mode plans on the obstacle map's 0.5 m cells, which place a rock's edge only to
  // within half a cell: its wheels keep that much clear (the conservative mode's 0.1 m cells,
  // 0.1 m). With the 0.1 m of the finer map, challenging safe seeds 1-5 met rock 407 in four
  // runs once the estimate's tilt was accurate (the 0.5° tilt error before had grown the rocks
  // the lidar mapped); with 0.25 m none did, rocky safe stayed 5/5 and mixed multi seeds 11-20
  // took 672 s against 694 s (10/10 both)
  p.astar.straddle.margin_m = 0.25;
  return p;
}

GridModeParams ConservativeModeDefaults() {
  GridModeParams p;
  p.speed_mps = 0.5;
  p.astar.cost_model = CostModel::kCostWeighted;
  p.astar.cost_weight = 3.0;
  p.astar.unknown_policy = UnknownPolicy::kCost;
  p.astar.unknown_cost = 60.0;
  p.astar.inflation_band_m = 1.0;
  p.astar.inflation_band_weight = 2.0;
  p.cost_tolerance = 70.0;
  p.pursuit.max_lookahead_m = 2.0;
  p.motion_check.track_margin_m = p.astar.straddle.margin_m;
  // with the pose fixed from the map (perception/scan_registration.h) the way back is where the
  // map shows it: challenging conservative seeds 1-5 went 0/5 (three no-path stops at 21-24 m)
  // to 3/5 with no hazard; without the fixes the same setting struck rocks 3 times
  p.retreat_m = 4.0;
  p.trap_radius_m = 1.5;
  return p;
}

GridModeParams WithOwnRecoveries(GridModeParams p) {
  const GridModeParams conservative = ConservativeModeDefaults();
  if (p.seeded_start == SeededStart::kOff) p.seeded_start = SeededStart::kAfterRefusal;
  if (p.retreat_m <= 0.0) p.retreat_m = conservative.retreat_m;
  if (p.trap_radius_m <= 0.0) p.trap_radius_m = conservative.trap_radius_m;
  p.oscillation.window_s = 0.0;
  return p;
}

GridMode::GridMode(Mode mode, const GridModeParams& params) : mode_(mode), params_(params) {
  ROVER_DEMAND(mode == Mode::kSafe || mode == Mode::kConservative);
  params_.Validate();  // names nested fields: before the detector checks its own
  oscillation_ = OscillationDetector(params_.oscillation);
}

void GridMode::AdoptPath(const Path2& path_W) {
  path_ = path_W;
  state_ = {};
  own_plan_ = false;
  path_projected_ = false;
  planned_for_.reset();
  last_failure_s_.reset();
  pursuit_ = {};
  backing_until_s_.reset();
  backup_place_W_.reset();
  backups_here_ = 0;
  lead_in_.reset();
  seed_next_plan_ = false;
  stalled_since_s_.reset();
  retreating_ = false;
  retreat_turn_.reset();
}

void GridMode::Reset() {
  AdoptPath({});
  retreat_place_W_.reset();
  retreats_here_ = 0;
  traps_W_.clear();
  oscillation_.Clear();
  oscillation_hold_until_s_.reset();
}

GridMode::PathState GridMode::CheckOnMap(const GridMap& map, const Eigen::Vector2d& p_W) const {
  PathState s;
  if (path_.empty()) return s;
  // blocked means: a passable cell for this mode's planner no longer is (inflation included)
  const std::vector<float> factors = StepFactors(map, "cost", params_.astar);
  const auto& cost = map.layer("cost");
  const PathProjection here = ProjectOntoPath(path_, p_W);
  double arc = 0.0, last_track_arc = -1e9;
  // the rover's own neighbourhood is exempt: A* lets it back out of an inflated band
  const double exempt_m = params_.astar.inflation_radius_m;
  for (std::size_t i = 0; i < path_.size(); ++i) {
    if (i > 0) arc += (path_[i] - path_[i - 1]).norm();
    if (arc < here.arc_length_m) continue;
    const auto c = map.CellOf(path_[i]);
    if (!c) continue;
    const int idx = map.Index(*c);
    if (cost[idx] >= 0.0f) s.max_cost = std::max(s.max_cost, cost[idx]);
    const Eigen::Vector2d dir = i + 1 < path_.size() ? Eigen::Vector2d(path_[i + 1] - path_[i])
                                : i > 0              ? Eigen::Vector2d(path_[i] - path_[i - 1])
                                                     : Eigen::Vector2d(1.0, 0.0);
    // the wheel tracks count from just ahead of the rover: a rock mapped late beside it is
    // under a wheel within a metre, and the disc's exemption would let it drive on
    // at the path's exact heading, every 0.1 m (the masks' 22.5° bins let a smoothed path run
    // a wheel 0.37 m off where they test it)
    bool tracks_blocked = false;
    if (lead_in_ && i <= 1) {
      // the lead-in's leg and its end: checked at their exact heading as they are driven
    } else if (!params_.exact_track_checks) {
      tracks_blocked = arc - here.arc_length_m > params_.track_check_from_m &&
                       !TracksClear(map, masks_, path_[i], dir.x(), dir.y());
    } else if (arc - here.arc_length_m > params_.track_check_from_m &&
               arc - last_track_arc >= 0.1 && params_.astar.straddle.enabled()) {
      last_track_arc = arc;
      tracks_blocked =
          !TracksClearAt(map, "cost", CheckTracks(),
                         MakePose2(path_[i].x(), path_[i].y(), std::atan2(dir.y(), dir.x())));
    }
    const bool inflation_blocked = factors[idx] < 0.0f && (path_[i] - p_W).norm() > exempt_m;
    if ((inflation_blocked || tracks_blocked) && !s.blocked) {
      s.blocked = true;
      s.blocked_arc_m = arc - here.arc_length_m;
    }
  }
  return s;
}

ReplanReason GridMode::Trigger(const ModeInput& in, const PathState& state) const {
  const bool retry_due =
      !last_failure_s_ || in.t_s - *last_failure_s_ >= params_.retry_period_s - 1e-9;
  if (!own_plan_)
    return in.local_map && (retry_due || in.local_map_updated) ? ReplanReason::kNoPlan
                                                               : ReplanReason::kNone;
  if (!planned_for_ || (*planned_for_ - in.waypoint_W).norm() > 1e-6)
    return ReplanReason::kNewWaypoint;
  if (in.replan_signal) return ReplanReason::kSignal;
  if (in.local_map_updated && state.blocked) return ReplanReason::kBlocked;
  if (in.local_map_updated && state.max_cost >= params_.cost_tolerance &&
      params_.cost_tolerance < 100.0)
    return ReplanReason::kCostAbove;
  if (in.local_map_updated && path_projected_) {
    const PathProjection p = ProjectOntoPath(path_, in.X_WR.translation());
    if (PathLength(path_) - p.arc_length_m < params_.horizon_replan_m)
      return ReplanReason::kHorizon;
  }
  return ReplanReason::kNone;
}

ModeOutput GridMode::Step(const ModeInput& in) {
  // going nowhere: give the place up for a while (no plan of our own), then plan afresh
  if (!oscillation_hold_until_s_ && oscillation_.Update(in.t_s, in.X_WR.translation())) {
    oscillation_hold_until_s_ = in.t_s + params_.oscillation_hold_s;
    oscillation_.Clear();
  }
  if (oscillation_hold_until_s_) {
    if (in.t_s < *oscillation_hold_until_s_ - 1e-9) {
      ModeOutput out;
      out.status = ModeStatus::kNoPath;
      out.motion_fallback = "oscillation";
      return out;
    }
    oscillation_hold_until_s_.reset();
    retreating_ = false;
    AdoptPath({});
  }
  // the path is checked against each new map (the check costs a pass over the window)
  if (in.local_map && in.local_map_updated) {
    masks_ = params_.astar.straddle.enabled()
                 ? StraddleMasks(*in.local_map, "cost", params_.astar.lethal_cost,
                                 params_.astar.straddle)
                 : std::vector<std::uint8_t>{};
    state_ = CheckOnMap(*in.local_map, in.X_WR.translation());
  }
  if (retreating_) {
    if (const auto cmd = RetreatCommand(in)) return RetreatOutput(*cmd);
    EndRetreat();
  }
  ModeOutput out = PlanAndFollow(in);
  // standing with nothing it may drive: after retreat_after_s, retrace the way it came
  const bool stalled = out.status == ModeStatus::kNoPath;
  if (!stalled) {
    stalled_since_s_.reset();
  } else if (!stalled_since_s_) {
    stalled_since_s_ = in.t_s;
  } else if (in.t_s - *stalled_since_s_ >= params_.retreat_after_s - 1e-9 &&
             (StartRetreat(in, params_.retreat_m) || AbandonTrap(in))) {
    if (const auto cmd = RetreatCommand(in)) return RetreatOutput(*cmd);
    EndRetreat();
  }
  return out;
}

bool GridMode::AbandonTrap(const ModeInput& in) {
  if (params_.trap_radius_m <= 0.0 || params_.retreat_m <= 0.0 || !retreat_place_W_ ||
      retreats_here_ < params_.max_retreats_here ||
      static_cast<int>(traps_W_.size()) >= params_.max_traps)
    return false;
  const Eigen::Vector2d p = in.X_WR.translation();
  if ((p - *retreat_place_W_).norm() > 2.0 * params_.retreat_m) return false;
  // the long retreat counts at a place of its own; refused, the place keeps its spent budget
  const std::optional<Eigen::Vector2d> place = retreat_place_W_;
  const int retreats = retreats_here_;
  retreat_place_W_.reset();
  if (!StartRetreat(in, params_.trap_retreat_m)) {
    retreat_place_W_ = place;
    retreats_here_ = retreats;
    return false;
  }
  // where it ends, the seeds and back-ups start afresh too
  seeded_place_W_.reset();
  seeded_here_ = 0;
  backup_place_W_.reset();
  backups_here_ = 0;
  traps_W_.push_back(p);
  return true;
}

const GridMap& GridMode::AvoidingTraps(const GridMap& map, const Eigen::Vector2d& p_W,
                                       GridMap* scratch) const {
  const double r = params_.trap_radius_m;
  const Eigen::Vector2i last(map.size_x() - 1, map.size_y() - 1);
  bool any = false;
  for (const Eigen::Vector2d& trap : traps_W_) {
    if ((trap - p_W).norm() <= r + 0.5) continue;  // the rover is (nearly) there
    const Eigen::Vector2i lo = map.UnboundedCellOf(trap - Eigen::Vector2d::Constant(r)).cwiseMax(0);
    const Eigen::Vector2i hi = map.UnboundedCellOf(trap + Eigen::Vector2d::Constant(r)).cwiseMin(last);
    if ((lo.array() > hi.array()).any()) continue;  // off this window
    if (!any) *scratch = map;
    any = true;
    auto& cost = scratch->layer("cost");
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x)
        if ((map.CenterOf({x, y}) - trap).norm() <= r)
          cost[map.Index({x, y})] = static_cast<float>(params_.astar.lethal_cost);
  }
  return any ? *scratch : map;
}

bool GridMode::StartRetreat(const ModeInput& in, double length_m) {
  stalled_since_s_.reset();
  if (params_.retreat_m <= 0.0 || !in.trail_W || !in.local_map || !params_.check_motion ||
      !params_.astar.straddle.enabled() || Rolling(in))
    return false;
  const Eigen::Vector2d p = in.X_WR.translation();
  if (!retreat_place_W_ || (p - *retreat_place_W_).norm() > 2.0 * params_.retreat_m) {
    retreat_place_W_ = p;
    retreats_here_ = 0;
  }
  if (retreats_here_ >= params_.max_retreats_here) return false;
  // the trail from the rover's place back (its end is where the rover stood last tick)
  Path2 back = WalkBack(*in.trail_W, length_m);
  if (back.size() < 2 || PathLength(back) < 0.5 * length_m) return false;
  back.front() = p;
  // tail first when the way back lies behind the rover (it drove in forward, most often), nose
  // first when ahead; chosen once, so a rover standing across the trail does not dither
  const Eigen::Vector2d away = PointAtArcLength(back, 1.0) - p;
  if (away.norm() < 1e-3) return false;
  const double bearing =
      std::remainder(std::atan2(away.y(), away.x()) - Yaw(in.X_WR), 2.0 * std::numbers::pi);
  constexpr double kMaxOffAxisRad = 1.0;  // about 57°: else the pursuit would turn on the spot
  retreat_turn_.reset();
  if (std::abs(bearing) > std::numbers::pi - kMaxOffAxisRad) {
    retreat_tail_first_ = true;
  } else if (std::abs(bearing) < kMaxOffAxisRad) {
    retreat_tail_first_ = false;
  } else {
    // standing across the way back (back-ups and lead-ins turned it there): first turn on the
    // spot to put it dead ahead or dead astern, whichever turn is the shorter, if that turn is
    // clear (mixed multi seed 5: 60° across its trail by the rock cluster before waypoint 9, it
    // stood until the mission stopped)
    const double nose = bearing;
    const double tail = bearing - std::copysign(std::numbers::pi, bearing);
    retreat_tail_first_ = std::abs(tail) < std::abs(nose);
    const double turn = retreat_tail_first_ ? tail : nose;
    // (else it arcs onto the way back, each step rolled out and checked, as any retreat)
    if (ClearSpotTurn(in, turn))
      retreat_turn_ = RetreatTurn{WrapAngle(Yaw(in.X_WR) + turn), turn > 0.0 ? 1.0 : -1.0};
  }
  ++retreats_here_;
  path_ = std::move(back);
  own_plan_ = false;
  lead_in_.reset();
  backing_until_s_.reset();
  pursuit_ = {};
  state_ = {};
  retreating_ = true;
  return true;
}

std::optional<DriveCommand> GridMode::RetreatCommand(const ModeInput& in) {
  if (!in.local_map || path_.size() < 2) return std::nullopt;
  const PurePursuitParams& pp = params_.pursuit;
  // the turn that lines the rover up with the way back (StartRetreat), re-checked each tick
  if (retreat_turn_) {
    const double remaining = WrapAngle(retreat_turn_->heading_rad - Yaw(in.X_WR));
    constexpr double kHeadingTolRad = 0.05;
    // the way it was checked; an overshoot (the body's yaw inertia) ends it
    if (std::abs(remaining) > kHeadingTolRad && remaining * retreat_turn_->sign > 0.0) {
      if (Rolling(in)) return DriveCommand{};
      return ClearSpotTurn(in, remaining);
    }
    retreat_turn_.reset();
  }
  const PathProjection here = ProjectOntoPath(path_, in.X_WR.translation(), pursuit_.segment);
  if (PathLength(path_) - here.arc_length_m < pp.goal_tolerance_m) return std::nullopt;
  // the ground the wheels had under them on the way in does not refuse the way back: the rover
  // stood there, so a cell mapped on it since is the map's error (a rock's edge seen from
  // another place, or the estimate corrected by a fix), which would otherwise wall the rover in
  // where it stands (mixed multi seed 1: both retreats refused at their first step by a cell
  // 0.3 m outside the start's wheel tracks, at the cluster before waypoint 8)
  const std::vector<int> trail_cells =
      PathTrackCells(*in.local_map, "cost", CheckTracks(), path_);
  if (retreat_tail_first_) {
    // unobserved ground does not stop it: the wheels have just been there, and a mode switched
    // to on the way (its map just started) has not seen what lies behind
    const StraddleParams tracks = RetreatTracks();
    if (const auto cmd = ReverseAlongPath(in, pp, &tracks, &pursuit_, &trail_cells)) return cmd;
    // the pursuit's swing back onto the trail is refused (its nose swings out over ground the
    // way in did not cover): straight back while that is clear, then the pursuit again
    const DriveCommand straight{-0.5 * params_.speed_mps, 0.0, 0.0};
    const bool rolling_forward = in.speed_mps > params_.motion_check.max_turn_start_speed_mps;
    if (!rolling_forward &&
        PosesClear(*in.local_map, "cost", tracks, in.X_WR,
                   ProjectCommand(in.X_WR, straight, params_.motion_check.horizon_s,
                                  params_.motion_check),
                   nullptr, &trail_cells))
      return straight;
    return std::nullopt;
  }
  // facing the way back: drive it nose first, arcs only
  PurePursuitParams arc = pp;
  arc.rotate_min_angle_rad = 0.0;
  arc.approach_distance_m = 0.0;
  PurePursuitState scratch = pursuit_;
  const StraddleParams retreat_tracks = RetreatTracks();
  const PurePursuitOutput step = PurePursuitStep(in.X_WR, path_, 0.5 * params_.speed_mps,
                                                 std::max(0.0, in.speed_mps), arc, &scratch);
  if (step.goal_reached || step.cmd.v_mps <= 0.0 ||
      std::abs(step.heading_error_rad) > 0.5 * std::numbers::pi ||
      !PursuitClear(in, arc, nullptr, &retreat_tracks, &trail_cells))
    return std::nullopt;
  pursuit_ = scratch;
  return step.cmd;
}

void GridMode::EndRetreat() {
  retreat_turn_.reset();
  retreating_ = false;
  path_.clear();  // the trail back is not a path to the waypoint
  state_ = {};
  pursuit_ = {};
  own_plan_ = false;
  last_failure_s_.reset();
  seed_next_plan_ = true;
}

ModeOutput GridMode::PlanAndFollow(const ModeInput& in) {
  ModeOutput out;
  const Eigen::Vector2d p = in.X_WR.translation();
  PathState& state = state_;
  // backing away (Recover): on until the horizon it was checked over has passed, then plan
  // again from where it ends
  if (backing_until_s_) {
    if (in.t_s + 1e-9 < *backing_until_s_ && in.local_map &&
        CommandClear(*in.local_map, "cost", CheckTracks(), in.X_WR, kBackUp,
                     *backing_until_s_ - in.t_s, params_.motion_check)) {
      out.cmd = kBackUp;
      out.motion_fallback = "back_up";
      out.status = ModeStatus::kFollowing;
      out.has_own_plan = own_plan_;
      return out;
    }
    backing_until_s_.reset();
    own_plan_ = false;
    last_failure_s_.reset();
  }
  out.replan_reason = Trigger(in, state);

  // plan on the local map; keep the current path if the attempt fails
  if (out.replan_reason != ReplanReason::kNone && in.local_map) {
    // the places given up stay out of the plans (trap_radius_m)
    GridMap trap_scratch;
    const GridMap& plan_map = AvoidingTraps(*in.local_map, p, &trap_scratch);
    PlanInputs inputs;
    inputs.straddle_masks = &masks_;
    // set off only where the rover can turn to without sweeping a wheel over an obstacle
    if (params_.check_motion && params_.constrain_start_turns) {
      const StraddleParams check_tracks = CheckTracks();
      inputs.start_blocked_directions = BlockedTurnDirections(
          *in.local_map, "cost", TurnTracks(), in.X_WR, params_.motion_check, &check_tracks);
    }
    // after a refusal: from the motions the rover can make here (nav/start_seeds.h)
    StartSeeds seeds;
    last_plan_ = {};
    // a replan while driving a lead-in is seeded too: the rover is still getting out
    if (lead_in_ || params_.seeded_start == SeededStart::kAlways) seed_next_plan_ = true;
    if (seed_next_plan_ && params_.check_motion && params_.astar.straddle.enabled() &&
        SeededPlanAllowed(p)) {
      seeds = ComputeStartSeeds(
          plan_map, "cost", CheckTracks(), TurnTracks(), in.X_WR,
          params_.pursuit.rotate_yaw_rate_radps,
          params_.speed_mps / std::max(1e-3, params_.pursuit.rotate_yaw_rate_radps),
          params_.motion_check, params_.start_seeds);
      if (!seeds.seeds.empty()) {
        PlanInputs seeded = inputs;
        seeded.seeds = seeds.seeds;
        last_plan_ = planner_.Plan(plan_map, "cost", p, in.waypoint_W, params_.astar, seeded);
      }
    }
    seed_next_plan_ = false;
    if (last_plan_.status != PlanStatus::kFound)
      last_plan_ = planner_.Plan(plan_map, "cost", p, in.waypoint_W, params_.astar, inputs);
    if (last_plan_.status == PlanStatus::kNoPath && inputs.start_blocked_directions != 0) {
      inputs.start_blocked_directions = 0;
      last_plan_ = planner_.Plan(plan_map, "cost", p, in.waypoint_W, params_.astar, inputs);
    }
    // walled in by the planner's margin where the rover stands: set off on the bare wheels
    if (last_plan_.status == PlanStatus::kNoPath && params_.start_track_escape_m > 0.0 &&
        params_.astar.straddle.enabled()) {
      inputs.start_track_escape_m = params_.start_track_escape_m;
      StraddleParams bare = params_.astar.straddle;
      bare.margin_m = 0.0;
      inputs.start_exempt_cells = TrackObstacleCells(*in.local_map, "cost", bare, in.X_WR);
      inputs.start_heading_rad = Yaw(in.X_WR);
      last_plan_ = planner_.Plan(plan_map, "cost", p, in.waypoint_W, params_.astar, inputs);
    }
    out.plan_status = last_plan_.status;
    if (last_plan_.status == PlanStatus::kFound) {
      // a seeded path's lead-in leg stays as planned; the rest is smoothed from its end
      const std::size_t keep = last_plan_.seed >= 0 ? 1 : 0;
      Path2 rest(last_plan_.path_W.begin() + keep, last_plan_.path_W.end());
      if (params_.smooth_path && rest.size() > 1)
        rest = SmoothPathInFreeSpace(rest, plan_map, planner_.factors(), params_.smoothing,
                                     &planner_.straddle_masks(),
                                     params_.exact_track_checks ? &params_.astar.straddle : nullptr)
                   .path_W;
      path_.assign(last_plan_.path_W.begin(), last_plan_.path_W.begin() + keep);
      path_.insert(path_.end(), rest.begin(), rest.end());
      lead_in_.reset();
      if (last_plan_.seed >= 0) {
        const StartMotion& motion = seeds.motions[last_plan_.seed];
        lead_in_ = LeadIn{motion, motion.turn_rad != 0.0};
        ++seeded_here_;
      }
      own_plan_ = true;
      path_projected_ = last_plan_.goal_projected;
      planned_for_ = in.waypoint_W;
      last_failure_s_.reset();
      pursuit_ = {};
      state = PathState{};  // the new path is passable on this map by construction
    } else {
      own_plan_ = false;
      last_failure_s_ = in.t_s;
      lead_in_.reset();
    }
  } else if (out.replan_reason != ReplanReason::kNone) {
    out.replan_reason = ReplanReason::kNone;  // no map yet: nothing to plan on
  }
  out.has_own_plan = own_plan_;
  out.following_adopted = !own_plan_ && !path_.empty();

  // stop only when needed: nothing to follow, or a known block close ahead
  if (path_.empty() || (state.blocked && state.blocked_arc_m < params_.stop_distance_m)) {
    out.status = ModeStatus::kNoPath;
    return out;
  }
  // a seeded plan's first leg, as planned
  if (lead_in_ && in.local_map) {
    DriveCommand cmd;
    std::string fallback;
    switch (LeadInCommand(in, &cmd, &fallback)) {
      case LeadInStep::kCommand:
        out.cmd = cmd;
        out.motion_fallback = fallback;
        out.status = ModeStatus::kFollowing;
        return out;
      case LeadInStep::kDone:
        lead_in_.reset();
        pursuit_ = {};
        break;
      case LeadInStep::kRefused:
        // the map changed under the leg: stop, and plan again from here
        lead_in_.reset();
        out.motion_fallback = fallback;
        StopToReplan(&out);
        return out;
    }
  }
  PurePursuitParams pp = params_.pursuit;
  if (!in.final_waypoint || path_projected_) pp.approach_distance_m = 0.0;
  const auto pursuit =
      PurePursuitStep(in.X_WR, path_, params_.speed_mps, in.speed_mps, pp, &pursuit_);
  out.cross_track_m = pursuit.cross_track_m;
  out.cmd = pursuit.cmd;
  out.status = ModeStatus::kFollowing;
  if (!pursuit.goal_reached) {
    const SafeChoice safe = SafeCommand(in, pursuit, pp);
    out.motion_blocked_at_W = safe.blocked_at_W;
    out.motion_fallback = safe.fallback;
    if (!safe.cmd) {
      // the turn the path needs here is not clear: stop, and plan again from here at once
      StopToReplan(&out);
      return out;
    }
    out.cmd = *safe.cmd;
  }
  if (pursuit.goal_reached) {
    // the end of a border-projected path is not the waypoint: wait for the next plan there
    // (a path into the A*'s goal region ends there: the waypoint is passed within it)
    const bool at_waypoint =
        !path_projected_ &&
        (path_.back() - in.waypoint_W).norm() <=
            std::max(params_.astar.goal_tolerance_m, params_.astar.goal_region_m) + 1e-6;
    out.status = at_waypoint ? ModeStatus::kWaypointReached : ModeStatus::kNoPath;
  }
  return out;
}

StraddleParams GridMode::CheckTracks() const {
  StraddleParams tracks = params_.astar.straddle;
  tracks.margin_m = params_.motion_check.track_margin_m;
  return tracks;
}

StraddleParams GridMode::RetreatTracks() const {
  StraddleParams tracks = CheckTracks();
  tracks.margin_m += params_.retreat_margin_m;
  return tracks;
}

StraddleParams GridMode::TurnTracks() const {
  StraddleParams tracks = CheckTracks();
  tracks.margin_m += params_.motion_check.turn_margin_m;
  return tracks;
}

bool GridMode::Rolling(const ModeInput& in) const {
  return std::abs(in.speed_mps) > params_.motion_check.max_turn_start_speed_mps;
}

bool GridMode::Reversing(const ModeInput& in) const {
  return in.speed_mps < -params_.motion_check.max_turn_start_speed_mps;
}

GridMode::SafeChoice GridMode::Settle() {
  SafeChoice choice;
  choice.cmd = DriveCommand{};
  choice.fallback = "settle";
  return choice;
}

bool GridMode::TurnClear(const ModeInput& in, const DriveCommand& turn, double turn_s,
                         bool unknown_blocks, Eigen::Vector2d* blocking_W) const {
  // the start pose is judged with the plain check tracks, the sweep with the turn's margin
  const StraddleParams start = CheckTracks();
  return CommandClear(*in.local_map, "cost", TurnTracks(), in.X_WR, turn, turn_s,
                      params_.motion_check, blocking_W, unknown_blocks, &start);
}

std::optional<DriveCommand> GridMode::ClearSpotTurn(const ModeInput& in,
                                                   double remaining_rad) const {
  const double rate =
      std::min(params_.pursuit.rotate_yaw_rate_radps, 2.0 * std::abs(remaining_rad));
  const DriveCommand turn{0.0, std::copysign(rate, remaining_rad), 0.0};
  if (!TurnClear(in, turn, std::min(std::abs(remaining_rad) / rate, 30.0),
                 /*unknown_blocks=*/true))
    return std::nullopt;
  return turn;
}

bool GridMode::PursuitClear(const ModeInput& in, const PurePursuitParams& pp,
                            Eigen::Vector2d* blocking_W, const StraddleParams* tracks,
                            const std::vector<int>* exempt_cells) const {
  return PosesClear(*in.local_map, "cost", tracks ? *tracks : CheckTracks(), in.X_WR,
                    RolloutPursuit(in.X_WR, path_, params_.speed_mps, in.speed_mps, pp, pursuit_,
                                   params_.motion_check.horizon_s, params_.motion_check),
                    blocking_W, exempt_cells);
}

GridMode::SafeChoice GridMode::SafeCommand(const ModeInput& in, const PurePursuitOutput& pursuit,
                                           const PurePursuitParams& pp) {
  SafeChoice choice;
  choice.cmd = pursuit.cmd;
  if (!params_.check_motion || !in.local_map || !params_.astar.straddle.enabled()) return choice;
  if (!pursuit.rotating_in_place) {
    if (params_.check_drive && pursuit.cmd.v_mps != 0.0) return SafeDrive(in, pursuit, pp);
    return choice;
  }
  // a turn on the spot starts from standstill: a rover still rolling would skid on past the
  // place the turn was checked at
  // (reversing along the path goes on until the turn is clear: see Recover)
  const bool reversing = Reversing(in);
  if (Rolling(in) && !reversing) return Settle();
  // the whole turn to the carrot's bearing must be clear (a turn stopped half-way leaves the
  // rover no better placed); else stop and plan again from here, where the planner knows which
  // directions the rover can turn to (PlanInputs::start_blocked_directions)
  const double rate = std::max(1e-3, std::abs(pursuit.cmd.omega_radps));
  const double turn_s = std::min(std::abs(pursuit.heading_error_rad) / rate, 30.0);
  Eigen::Vector2d blocking;
  // one pass when the turn is clear of obstacles and unobserved ground alike (the usual case);
  // a second only to tell which refused it
  if (TurnClear(in, pursuit.cmd, turn_s, /*unknown_blocks=*/true, &blocking))
    return reversing ? Settle() : choice;
  if (!TurnClear(in, pursuit.cmd, turn_s, /*unknown_blocks=*/false, &blocking)) {
    // the turn to the carrot is not clear: the path's own direction, nearer, may be (the carrot
    // lies a look-ahead along a bending path); else stop and plan again from here
    if (!params_.recover_refused_turns) {
      choice.cmd.reset();
      choice.fallback = "replan";
      choice.blocked_at_W = blocking;
      return choice;
    }
    SafeChoice recovered = Recover(in, pp, 0.5 * params_.speed_mps, blocking);
    if (!recovered.cmd) recovered.fallback = "replan";
    return recovered;
  }
  // the turn would swing a wheel over ground never observed (a blind spot near the rover, or a
  // map just started after a mode switch): arc instead, the wheels following the front ones over
  // ground the sensors ahead have seen
  if (reversing) return Settle();
  PurePursuitParams arc = pp;
  arc.rotate_min_angle_rad = 0.0;
  PurePursuitState scratch = pursuit_;
  choice.cmd = PurePursuitStep(in.X_WR, path_, params_.speed_mps, in.speed_mps, arc, &scratch).cmd;
  choice.fallback = "arc_unobserved";
  choice.blocked_at_W = blocking;
  return choice;
}

GridMode::SafeChoice GridMode::SafeDrive(const ModeInput& in, const PurePursuitOutput& pursuit,
                                         const PurePursuitParams& pp) {
  SafeChoice choice;
  choice.cmd = pursuit.cmd;
  Eigen::Vector2d blocking;
  // the drive as pure pursuit would steer it (closed loop), not the constant arc of this tick;
  // unobserved ground does not refuse a drive: the sensors look ahead of the wheels
  if (PursuitClear(in, pp, &blocking)) return choice;
  choice.blocked_at_W = blocking;
  // keep to the path the planner checked: the shortest look-ahead cuts its corners least
  PurePursuitParams tight = pp;
  tight.lookahead_gain_s = 0.0;
  tight.max_lookahead_m = tight.min_lookahead_m;
  PurePursuitState scratch = pursuit_;
  const PurePursuitOutput near =
      PurePursuitStep(in.X_WR, path_, params_.speed_mps, in.speed_mps, tight, &scratch);
  if (!near.goal_reached && !near.rotating_in_place && PursuitClear(in, tight)) {
    choice.cmd = near.cmd;
    choice.fallback = "tight";
    return choice;
  }
  return Recover(in, pp, near.goal_reached ? 0.0 : near.cmd.v_mps, blocking);
}

GridMode::SafeChoice GridMode::Recover(const ModeInput& in, const PurePursuitParams& pp,
                                       double speed_mps, const Eigen::Vector2d& blocking) {
  SafeChoice choice;
  choice.blocked_at_W = blocking;
  const StraddleParams tracks = CheckTracks();
  // the direction the path runs in a little ahead (not the chord from the rover, which holds
  // the rover's offset from it)
  const PathProjection here = ProjectOntoPath(path_, in.X_WR.translation());
  const double reach = params_.pursuit.min_lookahead_m;
  const Eigen::Vector2d ahead = PointAtArcLength(path_, here.arc_length_m + 1.5 * reach) -
                                PointAtArcLength(path_, here.arc_length_m + 0.5 * reach);
  const double error =
      ahead.norm() > 1e-6
          ? std::remainder(std::atan2(ahead.y(), ahead.x()) - Yaw(in.X_WR), 2.0 * std::numbers::pi)
          : 0.0;
  // straight on, when the path runs within kMaxStraightErrorRad of the heading: the steering
  // back onto the path is what clips the obstacle (the rover stands a few centimetres off a path
  // that passes it by a few); the pursuit takes over once its steering is clear
  if (std::abs(error) <= kMaxStraightErrorRad && speed_mps > 0.0) {
    const DriveCommand straight{speed_mps, 0.0, 0.0};
    if (CommandClear(*in.local_map, "cost", tracks, in.X_WR, straight,
                     params_.motion_check.horizon_s, params_.motion_check)) {
      choice.cmd = straight;
      choice.fallback = "straight";
      return choice;
    }
  }
  // turn on the spot to the path's own direction (the planner set it off in a direction the
  // rover can turn to, and checked the tracks along it), then drive along it
  if (std::abs(error) > 0.02) {
    // rolling forward: stop first. Reversing (below) goes on until the turn is clear here
    const bool reversing = Reversing(in);
    if (Rolling(in) && !reversing) return Settle();
    if (const auto turn = ClearSpotTurn(in, error)) {
      if (reversing) return Settle();
      choice.cmd = *turn;
      choice.fallback = "face_path";
      return choice;
    }
  }
  // the path leads away behind the rover and it cannot turn round here: follow it tail first
  // (the rover came in along it, most often) until a turn to face it is clear
  if (params_.reverse_along_path && std::abs(error) > 0.5 * std::numbers::pi &&
      in.speed_mps <= params_.motion_check.max_turn_start_speed_mps) {
    if (const auto reverse = ReverseAlongPath(in, pp)) {
      choice.cmd = *reverse;
      choice.fallback = "reverse";
      return choice;
    }
  }
  // neither on nor round: back away along the line the rover came in on (the sensors saw it,
  // and the wheels have just been there), then plan again from there
  const Eigen::Vector2d p = in.X_WR.translation();
  if (!backup_place_W_ || (p - *backup_place_W_).norm() > 1.0) {
    backup_place_W_ = p;
    backups_here_ = 0;
  }
  if (backups_here_ >= params_.max_backups_here) {
    // backed away and came back here too often: give the place up (no plan of our own)
    choice.cmd.reset();
    choice.fallback = "stuck";
    return choice;
  }
  if (!Rolling(in) && CommandClear(*in.local_map, "cost", tracks, in.X_WR, kBackUp,
                                   params_.motion_check.horizon_s, params_.motion_check)) {
    choice.cmd = kBackUp;
    choice.fallback = "back_up";
    backing_until_s_ = in.t_s + params_.motion_check.horizon_s;
    ++backups_here_;
    return choice;
  }
  // nothing clear from here: stop, and plan again from where the rover stands
  choice.cmd.reset();
  choice.fallback = "replan_drive";
  return choice;
}

std::optional<DriveCommand> GridMode::ReverseAlongPath(const ModeInput& in,
                                                       const PurePursuitParams& pp,
                                                       const StraddleParams* tracks,
                                                       PurePursuitState* advanced,
                                                       const std::vector<int>* exempt_cells) const {
  const Eigen::Isometry2d X_turned = in.X_WR * Eigen::Rotation2Dd(std::numbers::pi);
  PurePursuitParams arc = pp;
  arc.rotate_min_angle_rad = 0.0;  // arcs only: a turn on the spot is what was refused
  arc.approach_distance_m = 0.0;
  const double speed = 0.5 * params_.speed_mps;
  const double measured = std::max(0.0, -in.speed_mps);
  PurePursuitState scratch = pursuit_;
  const PurePursuitOutput step = PurePursuitStep(X_turned, path_, speed, measured, arc, &scratch);
  if (step.goal_reached || step.cmd.v_mps <= 0.0 ||
      std::abs(step.heading_error_rad) > 0.5 * std::numbers::pi)
    return std::nullopt;
  std::vector<Eigen::Isometry2d> poses =
      RolloutPursuit(X_turned, path_, speed, measured, arc, pursuit_,
                     params_.motion_check.horizon_s, params_.motion_check);
  for (auto& X : poses) X = X * Eigen::Rotation2Dd(std::numbers::pi);
  if (!PosesClear(*in.local_map, "cost", tracks ? *tracks : CheckTracks(), in.X_WR, poses,
                  nullptr, exempt_cells))
    return std::nullopt;
  if (advanced) *advanced = scratch;
  DriveCommand cmd = step.cmd;
  cmd.v_mps = -step.cmd.v_mps;
  cmd.curvature_per_m = -step.cmd.curvature_per_m;  // ω / v with v reversed
  return cmd;
}

void GridMode::StopToReplan(ModeOutput* out) {
  out->cmd = {};
  own_plan_ = false;
  last_failure_s_.reset();
  seed_next_plan_ = true;  // from the motions the rover can make here (SeededPlanAllowed)
  out->has_own_plan = false;
  out->status = ModeStatus::kNoPath;
}

bool GridMode::SeededPlanAllowed(const Eigen::Vector2d& p_W) {
  if (params_.seeded_start == SeededStart::kOff) return false;
  if (!seeded_place_W_ || (p_W - *seeded_place_W_).norm() > 1.0) {
    seeded_place_W_ = p_W;
    seeded_here_ = 0;
  }
  return seeded_here_ < params_.max_seeded_plans_here;
}

GridMode::LeadInStep GridMode::LeadInCommand(const ModeInput& in, DriveCommand* cmd,
                                             std::string* fallback) {
  const StartMotion& m = lead_in_->motion;
  const double yaw = Yaw(in.X_WR);
  const double err = WrapAngle(m.heading_rad - yaw);
  constexpr double kTwoPi = 2.0 * std::numbers::pi;
  constexpr double kHeadingTolRad = 0.03;
  if (lead_in_->turning) {
    // what remains of the turn the way it was checked (a small overshoot turns back)
    double remaining =
        m.turn_rad > 0.0 ? std::fmod(err + kTwoPi, kTwoPi) : -std::fmod(kTwoPi - err, kTwoPi);
    if (std::abs(remaining) > kTwoPi - 0.2) remaining -= std::copysign(kTwoPi, remaining);
    if (std::abs(remaining) > kHeadingTolRad) {
      if (Rolling(in)) {
        *cmd = {};
        *fallback = "settle";
        return LeadInStep::kCommand;
      }
      *fallback = "lead_in_turn";
      const auto turn = ClearSpotTurn(in, remaining);
      if (!turn) return LeadInStep::kRefused;
      *cmd = *turn;
      return LeadInStep::kCommand;
    }
    lead_in_->turning = false;
  }
  // the leg: hold the heading and the line from the start to the leg's end
  const double sign = m.distance_m < 0.0 ? -1.0 : 1.0;
  const Eigen::Vector2d u(std::cos(m.heading_rad), std::sin(m.heading_rad));
  const Eigen::Vector2d d = sign * u;  // direction of travel
  const Eigen::Vector2d off = in.X_WR.translation() - m.end_W;
  const double to_go = -off.dot(d);
  if (to_go < 0.05) return LeadInStep::kDone;
  const double lateral = d.x() * off.y() - d.y() * off.x();  // left of the travel direction
  // steer the heading toward the line: a heading offset δ moves the rover sideways at
  // |v|·sin δ forward and backward alike, so the same target offset −0.5 rad/m × lateral serves
  const double target = std::clamp(-0.5 * lateral, -0.3, 0.3);
  const double omega = std::clamp(err + target, -0.3, 0.3);
  const double speed = (sign > 0.0 ? 1.0 : 0.5) * params_.speed_mps;
  const double v = sign * std::min(speed, 0.5 * to_go + 0.1);
  *cmd = {v, omega, omega / v};
  *fallback = sign > 0.0 ? "lead_in" : "lead_in_reverse";
  if (!CommandClear(*in.local_map, "cost", CheckTracks(), in.X_WR, *cmd,
                    std::min(params_.motion_check.horizon_s, to_go / std::abs(v)),
                    params_.motion_check))
    return LeadInStep::kRefused;
  return LeadInStep::kCommand;
}

}  // namespace rover::nav
