#include "nav/mode_manager.h"

#include <algorithm>

#include "nav/validate.h"

namespace rover::nav {

void ModeManagerParams::Validate() const {
  CheckRange("classification_period_s", classification_period_s, 0.1, 600.0);
  CheckRange("step_down_count", step_down_count, 1, 100);
  CheckRange("escalation_timeout_s", escalation_timeout_s, 0.1, 600.0);
  CheckRange("escalation_hold_s", escalation_hold_s, 0.0, 3600.0);
  CheckRange("failure_limit", failure_limit, 1, 100);
  CheckRange("stop_timeout_s", stop_timeout_s, 0.1, 3600.0);
  ValidateNested("route_view", route_view);
  ValidateNested("efficient_guard", efficient_guard);
}

ModeManager::ModeManager(const ModeManagerParams& params)
    : params_(params), mode_(params.initial_mode) {
  params_.Validate();
}

bool ModeManager::ClassificationDue(double t_s) const {
  return !stopped_ &&
         (!last_request_s_ || t_s - *last_request_s_ >= params_.classification_period_s - 1e-9);
}

void ModeManager::NoteClassificationRequested(double t_s) { last_request_s_ = t_s; }

ModeEvent ModeManager::SwitchTo(double t_s, Mode to, SwitchReason reason) {
  ModeEvent e{t_s, mode_, to, reason};
  mode_ = to;
  down_count_ = 0;
  no_plan_since_s_ = t_s;  // the new mode gets T from now to find a plan
  events_.push_back(e);
  return e;
}

std::optional<ModeEvent> ModeManager::OnClassification(double t_s,
                                                       std::optional<TerrainClass> terrain,
                                                       bool view_covers_route,
                                                       bool efficient_path_clear) {
  guard_held_ = false;
  if (stopped_) return std::nullopt;
  // failure policy: keep the mode; N in a row → conservative
  if (!terrain) {
    ++failures_;
    down_count_ = 0;  // a failure is not an agreeing classification
    if (failures_ >= params_.failure_limit && mode_ != Mode::kConservative)
      return SwitchTo(t_s, Mode::kConservative, SwitchReason::kClassifierFailure);
    return std::nullopt;
  }
  failures_ = 0;
  Mode wanted = ModeForClass(*terrain);
  // an escalation holds its floor for a while
  if (escalated_at_s_ && t_s - *escalated_at_s_ < params_.escalation_hold_s)
    wanted = std::max(wanted, escalation_floor_);
  // hysteresis: up at once, down after N agreeing classifications
  if (IsSaferThan(wanted, mode_)) return SwitchTo(t_s, wanted, SwitchReason::kClassification);
  if (wanted == mode_ || !view_covers_route) {
    down_count_ = 0;
    return std::nullopt;
  }
  down_target_ = down_count_ == 0 ? wanted : std::max(down_target_, wanted);
  if (++down_count_ < params_.step_down_count) return std::nullopt;
  if (params_.step_down_needs_plan && no_plan_since_s_) {
    down_count_ = params_.step_down_count - 1;
    return std::nullopt;
  }
  Mode to = down_target_;
  // the blind mode only where the map shows its path clear: else the safe mode, or, already in
  // it, the count kept so that the step down follows the first agreeing classification that
  // finds the path clear
  if (to == Mode::kEfficient && !efficient_path_clear && params_.efficient_guard.enabled) {
    to = Mode::kSafe;
    guard_held_ = true;
  }
  if (to == mode_) return std::nullopt;
  return SwitchTo(t_s, to, SwitchReason::kClassification);
}

std::optional<ModeEvent> ModeManager::OnEfficientPathBlocked(double t_s) {
  if (stopped_ || mode_ != Mode::kEfficient || !params_.efficient_guard.enabled)
    return std::nullopt;
  return SwitchTo(t_s, Mode::kSafe, SwitchReason::kPathBlocked);
}

std::optional<ModeEvent> ModeManager::OnPlanning(double t_s, bool has_own_plan,
                                                  bool final_waypoint) {
  if (stopped_) return std::nullopt;
  if (has_own_plan) {
    no_plan_since_s_.reset();
    skipped_since_plan_ = false;
    return std::nullopt;
  }
  if (!no_plan_since_s_) {
    no_plan_since_s_ = t_s;
    return std::nullopt;
  }
  if (t_s - *no_plan_since_s_ < params_.escalation_timeout_s - 1e-9) return std::nullopt;
  const auto safer = SaferMode(mode_);
  if (!safer || !params_.allow_escalation) {
    // one skip until the mode plans again: a rover that cannot plan to the next waypoint either
    // is walled in where it stands, and giving the rest of the route up would not free it
    if (params_.skip_unreachable_waypoints && !final_waypoint && !skipped_since_plan_) {
      // the next waypoint gets the full timeout again
      no_plan_since_s_.reset();
      skipped_since_plan_ = true;
      ModeEvent e{t_s, mode_, mode_, SwitchReason::kSkipWaypoint};
      events_.push_back(e);
      return e;
    }
    if (t_s - *no_plan_since_s_ < params_.stop_timeout_s - 1e-9) return std::nullopt;
    stopped_ = true;
    ModeEvent e{t_s, mode_, mode_, SwitchReason::kStop};
    events_.push_back(e);
    return e;
  }
  escalated_at_s_ = t_s;
  escalation_floor_ = *safer;
  return SwitchTo(t_s, *safer, SwitchReason::kEscalation);
}

}  // namespace rover::nav
