#include "nav/efficient_mode.h"

#include "nav/validate.h"

namespace rover::nav {

void EfficientModeParams::Validate() const {
  CheckRange("speed_mps", speed_mps, 0.01, 10.0);
  CheckRange("max_cross_track_m", max_cross_track_m, 0.1, 20.0);
  ValidateNested("curve", curve);
  ValidateNested("pursuit", pursuit);
}

EfficientMode::EfficientMode(const EfficientModeParams& params) : params_(params) {
  params_.Validate();
}

void EfficientMode::AdoptPath(const Path2& path_W) {
  path_ = path_W;
  own_plan_ = false;
  planned_for_.reset();
  pursuit_ = {};
}

void EfficientMode::Reset() { AdoptPath({}); }

ModeOutput EfficientMode::Step(const ModeInput& in) {
  ModeOutput out;
  // triggers: no plan of its own, a new waypoint, drifting off the curve
  if (!own_plan_) {
    out.replan_reason = ReplanReason::kNoPlan;
  } else if (!planned_for_ || (*planned_for_ - in.waypoint_W).norm() > 1e-6) {
    out.replan_reason = ReplanReason::kNewWaypoint;
  } else if (!path_.empty() &&
             ProjectOntoPath(path_, in.X_WR.translation()).distance_m > params_.max_cross_track_m) {
    out.replan_reason = ReplanReason::kOffPath;
  }
  if (out.replan_reason != ReplanReason::kNone) {
    // the curve needs nothing but the pose and the waypoint: it always exists
    path_ = CurvePathToWaypoint(in.X_WR, in.waypoint_W, params_.curve).path_W;
    own_plan_ = true;
    planned_for_ = in.waypoint_W;
    pursuit_ = {};
    out.plan_status = PlanStatus::kFound;
  }
  out.has_own_plan = own_plan_;
  // pursuit; only the final waypoint is approached slowly and stopped at
  PurePursuitParams pp = params_.pursuit;
  if (!in.final_waypoint) pp.approach_distance_m = 0.0;
  const auto pursuit =
      PurePursuitStep(in.X_WR, path_, params_.speed_mps, in.speed_mps, pp, &pursuit_);
  out.cross_track_m = pursuit.cross_track_m;
  out.cmd = pursuit.cmd;
  out.status = pursuit.goal_reached ? ModeStatus::kWaypointReached : ModeStatus::kFollowing;
  return out;
}

}  // namespace rover::nav
