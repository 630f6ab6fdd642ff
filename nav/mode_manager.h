#pragma once
/// The mode manager: terrain class → navigation mode (flat → efficient, rocky → safe,
/// challenging → conservative) at the classification rate (0.2 Hz), with
///  - hysteresis: a safer mode is taken at once; a less cautious one only after N consecutive
///    classifications below the current mode (to the safest of them), each of an image that saw
///    the route ahead (an image of other ground says nothing of the route: it resets the count);
///  - escalation: a mode without a plan of its own for T seconds hands over to the next safer
///    mode; the conservative mode, when it cannot, gives up an intermediate waypoint (the next
///    one is served) and stops the rover and reports only before the final one, after the
///    longer stop_timeout_s;
///  - a classifier failure policy: a failure keeps the mode; N consecutive failures go
///    conservative.
/// A state machine over passed-in times; no clock.
#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "nav/efficient_guard.h"
#include "nav/mode.h"
#include "nav/route_view.h"
#include "nav/terrain_class.h"

namespace rover::nav {

struct ModeManagerParams {
  Mode initial_mode{Mode::kConservative};  ///< the mode before the first classification
  double classification_period_s{5.0};     ///< 0.2 Hz, 0.1..600 s
  int step_down_count{2};                  ///< N agreeing classifications to step down, 1..100
  double escalation_timeout_s{10.0};       ///< T without a plan before escalating, 0.1..600 s
  /// After an escalation, no step down below the escalated mode for this long, 0..3600 s.
  double escalation_hold_s{30.0};
  int failure_limit{3};  ///< consecutive classifier failures → conservative
  /// A step down waits while the mode driving has no plan of its own (OnPlanning): a less
  /// cautious mode, with fewer recoveries, does no better where a safer one is walled in. The
  /// agreeing classifications so far are kept: the step down follows the first one after the
  /// mode has planned again. (Mixed multi seed 5 stood walled in at (333, 58.4) for 45 s while
  /// the class went rocky and back: conservative to safe, 10 s without a plan, escalation back,
  /// each switch starting the mode's recoveries afresh; holding the step down, it left 49 s
  /// sooner. Mixed multi seeds 1-10: 674 s against 683 s, two runs changed; Gale none.)
  bool step_down_needs_plan{true};
  /// false (single-mode runs): a mode without a plan for T stops instead of escalating.
  bool allow_escalation{true};
  /// The safest mode (or a single mode) without a plan for T toward an intermediate waypoint
  /// gives that waypoint up and goes on to the next, as Nav2's waypoint follower does with
  /// stop_on_failure false: waypoints are planned on the satellite map, which does not see the
  /// rocks that can wall one in. The final waypoint is never given up, nor a second one before
  /// the mode has planned again (a rover that cannot plan to the next one either is walled in
  /// where it stands: it stops).
  bool skip_unreachable_waypoints{true};
  /// The mission stops (kStop: the safest mode, or a single mode, without a plan before the
  /// final waypoint, or again before the next one after a give-up) only after this long without
  /// a plan of its own, 0.1..3600 s; never before escalation_timeout_s. A stop ends the
  /// mission, so the mode's own recoveries get the time: a mode whose replan fails drives its
  /// old path on to where it is blocked, stands for retreat_after_s, and only then retreats
  /// (mixed multi seed 14, no path 12 m before the goal, drove 8 s and was stopped at 10 s;
  /// with 30 s it retreats twice, and stops 67 s later: its map walls the goal in).
  double stop_timeout_s{30.0};
  /// A step down counts only an image that saw the route ahead (nav/route_view.h); the caller
  /// judges it with these parameters and passes the answer to OnClassification.
  RouteViewParams route_view;
  EfficientGuardParams efficient_guard;

  template <class A>
  void Serialize(A* a) {
    a->Visit("initial_mode", &initial_mode);
    a->Visit("classification_period_s", &classification_period_s);
    a->Visit("step_down_count", &step_down_count);
    a->Visit("escalation_timeout_s", &escalation_timeout_s);
    a->Visit("escalation_hold_s", &escalation_hold_s);
    a->Visit("failure_limit", &failure_limit);
    a->Visit("step_down_needs_plan", &step_down_needs_plan);
    a->Visit("allow_escalation", &allow_escalation);
    a->Visit("skip_unreachable_waypoints", &skip_unreachable_waypoints);
    a->Visit("stop_timeout_s", &stop_timeout_s);
    a->Visit("route_view", &route_view);
    a->Visit("efficient_guard", &efficient_guard);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

enum class SwitchReason {
  kClassification,     ///< the class asked for another mode (hysteresis applied)
  kEscalation,         ///< no plan for escalation_timeout_s
  kClassifierFailure,  ///< failure_limit consecutive classifier failures
  kStop,  ///< no plan for stop_timeout_s in the conservative mode (or without escalation)
  kSkipWaypoint,  ///< as kStop, but before an intermediate waypoint: it is given up
  kPathBlocked,   ///< the efficient mode's path crosses a mapped rock (EfficientGuardParams)
};
inline constexpr std::array<std::pair<SwitchReason, const char*>, 6> kSwitchReasonNames{{
    {SwitchReason::kClassification, "classification"},
    {SwitchReason::kEscalation, "escalation"},
    {SwitchReason::kClassifierFailure, "classifier_failure"},
    {SwitchReason::kStop, "stop"},
    {SwitchReason::kSkipWaypoint, "skip_waypoint"},
    {SwitchReason::kPathBlocked, "path_blocked"},
}};
inline constexpr const auto& EnumNames(SwitchReason) { return kSwitchReasonNames; }
inline const char* ToString(SwitchReason r) {
  return kSwitchReasonNames[static_cast<int>(r)].second;
}

/// A mode change (from ≠ to) or, for kStop and kSkipWaypoint, the decision to stop or to give the
/// current waypoint up (from = to).
struct ModeEvent {
  double t_s{0.0};
  Mode from{Mode::kConservative};
  Mode to{Mode::kConservative};
  SwitchReason reason{SwitchReason::kClassification};
};

class ModeManager {
 public:
  /// @throws std::invalid_argument for bad params.
  explicit ModeManager(const ModeManagerParams& params = {});

  Mode mode() const { return mode_; }
  bool stopped() const { return stopped_; }
  const std::vector<ModeEvent>& events() const { return events_; }

  /// True when a classification should be requested at t_s (the first always is).
  bool ClassificationDue(double t_s) const;
  /// Records that a classification was requested at t_s (its result may arrive later).
  void NoteClassificationRequested(double t_s);

  /// A classifier result; std::nullopt is a failure (timeout, bad answer, …). view_covers_route
  /// false: the image did not see the route ahead, so a class below the current mode does not
  /// count toward a step down (a safer one is still taken at once). efficient_path_clear false:
  /// the efficient mode's curve from the pose crosses a mapped rock (EfficientGuardParams), so a
  /// step down that would end in the efficient mode ends in the safe mode (none from the safe
  /// mode); ignored when the guard is disabled.
  std::optional<ModeEvent> OnClassification(double t_s, std::optional<TerrainClass> terrain,
                                            bool view_covers_route = true,
                                            bool efficient_path_clear = true);
  /// The efficient mode's path ahead crosses a mapped rock: the safe mode takes over (kPathBlocked).
  /// std::nullopt, and nothing changes, in another mode, once stopped or with the guard disabled.
  std::optional<ModeEvent> OnEfficientPathBlocked(double t_s);
  /// Called every control tick with whether the active mode has a plan of its own, and whether
  /// the waypoint it plans for is the final one (only an intermediate one can be given up).
  std::optional<ModeEvent> OnPlanning(double t_s, bool has_own_plan, bool final_waypoint = true);

  int consecutive_failures() const { return failures_; }
  /// The last OnClassification() would have stepped down to the efficient mode but the guard
  /// (efficient_path_clear false) held it in, or took it to, the safe mode.
  bool guard_held_last() const { return guard_held_; }
  int pending_step_down() const { return down_count_; }

 private:
  ModeEvent SwitchTo(double t_s, Mode to, SwitchReason reason);

  ModeManagerParams params_;
  Mode mode_;
  bool stopped_{false};
  std::optional<double> last_request_s_;
  int failures_{0};
  int down_count_{0};
  Mode down_target_{Mode::kEfficient};
  std::optional<double> no_plan_since_s_;
  bool guard_held_{false};
  bool skipped_since_plan_{false};  // a waypoint was given up and no plan has come since
  std::optional<double> escalated_at_s_;
  Mode escalation_floor_{Mode::kEfficient};
  std::vector<ModeEvent> events_;
};

}  // namespace rover::nav
