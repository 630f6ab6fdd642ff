#include "nav/navigator.h"

namespace rover::nav {

Navigator::Navigator(const NavParams& params)
    : manager_(params.manager), active_(params.manager.initial_mode), trail_(params.trail) {
  params.Validate();
  modes_[0] = std::make_unique<EfficientMode>(params.efficient);
  modes_[1] = std::make_unique<GridMode>(Mode::kSafe, params.safe);
  modes_[2] = std::make_unique<GridMode>(Mode::kConservative, params.conservative);
}

NavigatorOutput Navigator::Step(const ModeInput& in) {
  NavigatorOutput out;
  // a pending switch: the new mode starts on the old path
  if (manager_.mode() != active_) {
    NavigationMode& next = *modes_[static_cast<int>(manager_.mode())];
    next.Reset();
    next.AdoptPath(modes_[static_cast<int>(active_)]->path());
    active_ = manager_.mode();
  }
  out.mode = active_;
  if (manager_.stopped()) {
    out.stopped = true;
    return out;
  }
  trail_.Add(in.X_WR.translation());
  ModeInput with_trail = in;
  with_trail.trail_W = &trail_.points();
  out.mode_output = modes_[static_cast<int>(active_)]->Step(with_trail);
  out.cmd = out.mode_output.cmd;
  out.event = manager_.OnPlanning(in.t_s, out.mode_output.has_own_plan, in.final_waypoint);
  out.skip_waypoint = out.event && out.event->reason == SwitchReason::kSkipWaypoint;
  if (manager_.stopped()) {
    out.stopped = true;
    out.cmd = {};
  }
  return out;
}

}  // namespace rover::nav
