#include "nav/mode_manager.h"

#include <doctest/doctest.h>

#include <optional>
#include <stdexcept>
#include <vector>

using rover::nav::Mode;
using rover::nav::ModeManager;
using rover::nav::ModeManagerParams;
using rover::nav::SwitchReason;
using rover::nav::TerrainClass;

namespace {

constexpr auto F = TerrainClass::kFlat;
constexpr auto R = TerrainClass::kRocky;
constexpr auto C = TerrainClass::kChallenging;
constexpr auto E = Mode::kEfficient;
constexpr auto S = Mode::kSafe;
constexpr auto K = Mode::kConservative;

// one classification per 5 s; std::nullopt is a classifier failure
struct Row {
  const char* name;
  Mode initial;
  std::vector<std::optional<TerrainClass>> results;
  std::vector<Mode> modes_after;            // the mode after each result
  std::optional<SwitchReason> last_reason;  // reason of the last switch (nullopt: none)
};

}  // namespace

TEST_CASE("Mode manager: every class-driven transition, with hysteresis and failure policy") {
  const std::vector<Row> table = {
      // up at once
      {"efficient → safe at once", E, {R}, {S}, SwitchReason::kClassification},
      {"efficient → conservative at once", E, {C}, {K}, SwitchReason::kClassification},
      {"safe → conservative at once", S, {C}, {K}, SwitchReason::kClassification},
      // down after N = 2 agreeing classifications
      {"safe → efficient after two flats", S, {F, F}, {S, E}, SwitchReason::kClassification},
      {"conservative → safe after two rockies", K, {R, R}, {K, S}, SwitchReason::kClassification},
      {"conservative → efficient after two flats",
       K,
       {F, F},
       {K, E},
       SwitchReason::kClassification},
      {"a mixed run of lower classes steps down to the safest of them",
       K,
       {F, R},
       {K, S},
       SwitchReason::kClassification},
      {"an agreeing class in between resets the count", K, {F, C, F}, {K, K, K}, std::nullopt},
      {"staying in class changes nothing", S, {R, R, R}, {S, S, S}, std::nullopt},
      {"a safer class interrupts a step down", S, {F, C}, {S, K}, SwitchReason::kClassification},
      // failures
      {"a failure keeps the mode", E, {std::nullopt}, {E}, std::nullopt},
      {"three failures in a row go conservative",
       E,
       {std::nullopt, std::nullopt, std::nullopt},
       {E, E, K},
       SwitchReason::kClassifierFailure},
      {"a success resets the failure count",
       S,
       {std::nullopt, std::nullopt, R, std::nullopt, std::nullopt},
       {S, S, S, S, S},
       std::nullopt},
      {"a failure breaks a step down", K, {F, std::nullopt, F}, {K, K, K}, std::nullopt},
      {"failures while conservative change nothing",
       K,
       {std::nullopt, std::nullopt, std::nullopt},
       {K, K, K},
       std::nullopt},
  };
  for (const auto& row : table) {
    INFO(row.name);
    ModeManagerParams p;
    p.initial_mode = row.initial;
    ModeManager m(p);
    REQUIRE(row.results.size() == row.modes_after.size());
    for (std::size_t i = 0; i < row.results.size(); ++i) {
      const double t = 5.0 * i;
      CHECK(m.ClassificationDue(t));
      m.NoteClassificationRequested(t);
      CHECK_FALSE(m.ClassificationDue(t + 4.9));
      m.OnClassification(t, row.results[i]);
      CHECK(m.mode() == row.modes_after[i]);
    }
    if (row.last_reason) {
      REQUIRE_FALSE(m.events().empty());
      CHECK(m.events().back().reason == *row.last_reason);
      CHECK(m.events().back().to == row.modes_after.back());
    } else {
      CHECK(m.events().empty());
    }
  }
}

TEST_CASE("Mode manager step-down count N is configurable") {
  for (int n : {1, 3, 5}) {
    ModeManagerParams p;
    p.initial_mode = K;
    p.step_down_count = n;
    ModeManager m(p);
    for (int i = 0; i < n - 1; ++i) {
      m.OnClassification(5.0 * i, F);
      CHECK(m.mode() == K);
    }
    m.OnClassification(5.0 * n, F);
    CHECK(m.mode() == E);
  }
}

TEST_CASE("A step down counts only images that saw the route ahead; a safer class applies regardless") {
  ModeManagerParams p;
  p.initial_mode = K;
  ModeManager m(p);
  // flat, but of other ground: no step down however often, and the count starts over
  m.OnClassification(0.0, F, /*view_covers_route=*/false);
  m.OnClassification(5.0, F, false);
  m.OnClassification(10.0, F, false);
  CHECK(m.mode() == K);
  CHECK(m.pending_step_down() == 0);
  m.OnClassification(15.0, F, true);
  CHECK(m.pending_step_down() == 1);
  m.OnClassification(20.0, F, false);  // an image off the route between two on it
  CHECK(m.pending_step_down() == 0);
  m.OnClassification(25.0, F, true);
  m.OnClassification(30.0, F, true);
  CHECK(m.mode() == E);
  // a safer class is taken at once even from an image off the route
  m.OnClassification(35.0, C, false);
  CHECK(m.mode() == K);
}

TEST_CASE("Mode manager escalates a mode without a plan for T seconds, then stops") {
  ModeManagerParams p;
  p.initial_mode = E;
  p.escalation_timeout_s = 10.0;
  p.stop_timeout_s = 10.0;  // (the stop's own patience: below)
  ModeManager m(p);
  struct Tick {
    double t_s;
    bool has_plan;
    Mode expected;
    bool stopped;
  };
  const std::vector<Tick> ticks = {
      {0.0, true, E, false},   {1.0, false, E, false},
      {10.9, false, E, false}, {11.0, false, S, false},  // 10 s without a plan: safe
      {15.0, true, S, false},                            // a plan resets the timer
      {16.0, false, S, false}, {25.9, false, S, false},
      {26.0, false, K, false},                          // safe could not either: conservative
      {35.0, false, K, false}, {36.0, false, K, true},  // conservative cannot: stop
      {50.0, true, K, true},                            // a stop is final
  };
  for (const auto& tk : ticks) {
    INFO("t = " << tk.t_s);
    m.OnPlanning(tk.t_s, tk.has_plan);
    CHECK(m.mode() == tk.expected);
    CHECK(m.stopped() == tk.stopped);
  }
  REQUIRE(m.events().size() == 3u);
  CHECK(m.events()[0].reason == SwitchReason::kEscalation);
  CHECK(m.events()[1].reason == SwitchReason::kEscalation);
  CHECK(m.events()[2].reason == SwitchReason::kStop);
  CHECK_FALSE(m.ClassificationDue(60.0));
  CHECK_FALSE(m.OnClassification(60.0, C).has_value());
}

TEST_CASE("Mode manager holds an escalated mode against step-downs for the hold time") {
  ModeManagerParams p;
  p.initial_mode = S;
  p.escalation_timeout_s = 5.0;
  p.escalation_hold_s = 30.0;
  p.step_down_count = 1;
  ModeManager m(p);
  m.OnPlanning(0.0, false);
  m.OnPlanning(5.0, false);
  REQUIRE(m.mode() == K);
  m.OnPlanning(6.0, true);      // the conservative mode plans
  m.OnClassification(10.0, F);  // inside the hold: stays conservative
  CHECK(m.mode() == K);
  m.OnClassification(40.0, F);  // after it: steps down
  CHECK(m.mode() == E);
}

TEST_CASE("A step down waits while the mode driving has no plan of its own, then follows") {
  ModeManagerParams p;
  p.initial_mode = K;
  CHECK(p.step_down_needs_plan);  // the default
  ModeManager m(p);
  m.OnPlanning(0.0, true);
  m.OnPlanning(1.0, false);  // walled in: no plan since 1 s
  m.OnClassification(5.0, R);
  CHECK_FALSE(m.OnClassification(10.0, R).has_value());  // two agree, but no plan: it waits
  CHECK(m.mode() == K);
  CHECK_FALSE(m.OnClassification(15.0, R).has_value());
  CHECK(m.mode() == K);
  m.OnPlanning(16.0, true);  // planned again: the next agreeing classification steps down
  const auto e = m.OnClassification(20.0, R);
  REQUIRE(e.has_value());
  CHECK(e->to == S);
  CHECK(e->reason == SwitchReason::kClassification);
  // a safer class is still taken at once, plan or none
  m.OnPlanning(21.0, false);
  const auto up = m.OnClassification(25.0, C);
  REQUIRE(up.has_value());
  CHECK(up->to == K);
  // without the option the step down does not wait
  p.step_down_needs_plan = false;
  ModeManager free(p);
  free.OnPlanning(1.0, false);
  free.OnClassification(5.0, R);
  const auto down = free.OnClassification(10.0, R);
  REQUIRE(down.has_value());
  CHECK(down->to == S);
}

TEST_CASE("Mode manager without escalation stops the mode it was given") {
  ModeManagerParams p;
  p.initial_mode = E;
  p.allow_escalation = false;
  p.escalation_timeout_s = 2.0;
  p.stop_timeout_s = 2.0;
  ModeManager m(p);
  m.OnPlanning(0.0, false);
  const auto e = m.OnPlanning(2.0, false);
  REQUIRE(e.has_value());
  CHECK(e->reason == SwitchReason::kStop);
  CHECK(m.mode() == E);
  CHECK(m.stopped());
}

TEST_CASE("The safest mode gives up an intermediate waypoint it cannot plan to, never the last, and once until it plans again") {
  ModeManagerParams p;
  p.initial_mode = K;
  p.escalation_timeout_s = 2.0;
  p.stop_timeout_s = 2.0;
  ModeManager m(p);
  // before an intermediate waypoint: after T without a plan, a skip, and the clock restarts
  CHECK_FALSE(m.OnPlanning(0.0, false, false).has_value());
  CHECK_FALSE(m.OnPlanning(1.9, false, false).has_value());
  const auto skip = m.OnPlanning(2.0, false, false);
  REQUIRE(skip.has_value());
  CHECK(skip->reason == SwitchReason::kSkipWaypoint);
  CHECK(skip->from == K);
  CHECK(skip->to == K);
  CHECK_FALSE(m.stopped());
  CHECK_FALSE(m.OnPlanning(2.1, false, false).has_value());
  CHECK_FALSE(m.OnPlanning(4.0, false, false).has_value());  // 1.9 s after the skip
  // a plan to the next waypoint, lost again: that waypoint can be given up too
  CHECK_FALSE(m.OnPlanning(4.05, true, false).has_value());
  CHECK_FALSE(m.OnPlanning(4.1, false, false).has_value());
  CHECK(m.OnPlanning(6.1, false, false)->reason == SwitchReason::kSkipWaypoint);
  // before the final waypoint: a stop
  m.OnPlanning(6.15, true, true);
  CHECK_FALSE(m.OnPlanning(6.2, false, true).has_value());
  const auto stop = m.OnPlanning(8.2, false, true);
  REQUIRE(stop.has_value());
  CHECK(stop->reason == SwitchReason::kStop);
  CHECK(m.stopped());
  // and with skipping off, the intermediate waypoint stops the mission too
  p.skip_unreachable_waypoints = false;
  ModeManager strict(p);
  strict.OnPlanning(0.0, false, false);
  CHECK(strict.OnPlanning(2.0, false, false)->reason == SwitchReason::kStop);
  // no plan since the last skip: the next waypoint is not given up, the rover is walled in
  p.skip_unreachable_waypoints = true;
  ModeManager walled(p);
  walled.OnPlanning(0.0, false, false);
  CHECK(walled.OnPlanning(2.0, false, false)->reason == SwitchReason::kSkipWaypoint);
  walled.OnPlanning(2.1, false, false);
  CHECK(walled.OnPlanning(4.1, false, false)->reason == SwitchReason::kStop);
  CHECK(walled.stopped());
  // a mode that can still escalate escalates first
  p.initial_mode = S;
  ModeManager multi(p);
  multi.OnPlanning(0.0, false, false);
  CHECK(multi.OnPlanning(2.0, false, false)->reason == SwitchReason::kEscalation);
  CHECK(multi.mode() == K);
}

TEST_CASE("A step down to the blind mode whose path crosses a mapped rock ends in the safe mode") {
  ModeManagerParams p;
  p.initial_mode = K;
  ModeManager m(p);
  // conservative, two flats, the efficient curve blocked: safe instead of efficient
  m.OnClassification(0.0, F, true, /*efficient_path_clear=*/false);
  const auto ev = m.OnClassification(5.0, F, true, false);
  REQUIRE(ev);
  CHECK(ev->from == K);
  CHECK(ev->to == S);
  CHECK(m.mode() == S);
  CHECK(m.guard_held_last());
  // in the safe mode (which plans) a blocked path holds it; the count is kept, so the first
  // clear flat steps down at once
  m.OnPlanning(6.0, true);
  m.OnClassification(10.0, F, true, false);
  CHECK_FALSE(m.OnClassification(15.0, F, true, false));
  CHECK(m.mode() == S);
  CHECK(m.pending_step_down() == 2);
  CHECK(m.guard_held_last());
  const auto down = m.OnClassification(20.0, F, true, true);
  REQUIRE(down);
  CHECK(down->to == E);
  CHECK_FALSE(m.guard_held_last());
  // a step down to the safe mode is not the guard's business
  ModeManager r(p);
  r.OnClassification(0.0, R, true, false);
  CHECK(r.OnClassification(5.0, R, true, false)->to == S);
  // disabled, the class alone decides
  p.efficient_guard.enabled = false;
  ModeManager off(p);
  off.OnClassification(0.0, F, true, false);
  CHECK(off.OnClassification(5.0, F, true, false)->to == E);
}

TEST_CASE("The efficient mode whose path comes to cross a mapped rock hands over to the safe mode") {
  ModeManagerParams p;
  p.initial_mode = E;
  ModeManager m(p);
  const auto ev = m.OnEfficientPathBlocked(3.0);
  REQUIRE(ev);
  CHECK(ev->from == E);
  CHECK(ev->to == S);
  CHECK(ev->reason == SwitchReason::kPathBlocked);
  CHECK(m.mode() == S);
  // only the efficient mode hands over
  CHECK_FALSE(m.OnEfficientPathBlocked(4.0));
  CHECK(m.mode() == S);
  p.efficient_guard.enabled = false;
  ModeManager off(p);
  CHECK_FALSE(off.OnEfficientPathBlocked(3.0));
  CHECK(off.mode() == E);
}

TEST_CASE("ModeManagerParams::Validate names the bad field") {
  ModeManagerParams p;
  p.step_down_count = 0;
  CHECK_THROWS_WITH_AS(ModeManager{p}, doctest::Contains("step_down_count"), std::invalid_argument);
  p = {};
  p.classification_period_s = -5;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("classification_period_s"),
                       std::invalid_argument);
  p = {};
  p.route_view.ahead_m = 0.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("route_view.ahead_m"),
                       std::invalid_argument);
  p = {};
  p.efficient_guard.blocking_cost = 0.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("efficient_guard.blocking_cost"),
                       std::invalid_argument);
}

TEST_CASE("The mission stops only after stop_timeout_s without a plan; a give-up still comes at T") {
  ModeManagerParams p;
  p.initial_mode = K;
  p.escalation_timeout_s = 10.0;
  p.stop_timeout_s = 30.0;
  // before the final waypoint: no stop at T, nor until 30 s without a plan
  ModeManager m(p);
  CHECK_FALSE(m.OnPlanning(0.0, false, true).has_value());
  CHECK_FALSE(m.OnPlanning(10.0, false, true).has_value());
  CHECK_FALSE(m.OnPlanning(29.9, false, true).has_value());
  CHECK_FALSE(m.stopped());
  // a plan (a retreat, say) in that time starts the clock again
  CHECK_FALSE(m.OnPlanning(20.0, true, true).has_value());
  CHECK_FALSE(m.OnPlanning(20.1, false, true).has_value());
  CHECK_FALSE(m.OnPlanning(50.0, false, true).has_value());
  const auto stop = m.OnPlanning(50.1, false, true);
  REQUIRE(stop.has_value());
  CHECK(stop->reason == SwitchReason::kStop);
  CHECK(m.stopped());
  // before an intermediate waypoint: the give-up at T, then the stop 30 s after it
  ModeManager w(p);
  w.OnPlanning(0.0, false, false);
  CHECK(w.OnPlanning(10.0, false, false)->reason == SwitchReason::kSkipWaypoint);
  CHECK_FALSE(w.OnPlanning(10.1, false, false).has_value());
  CHECK_FALSE(w.OnPlanning(40.0, false, false).has_value());
  CHECK(w.OnPlanning(40.1, false, false)->reason == SwitchReason::kStop);
  // never before T, whatever the stop timeout
  p.stop_timeout_s = 1.0;
  ModeManager quick(p);
  quick.OnPlanning(0.0, false, true);
  CHECK_FALSE(quick.OnPlanning(5.0, false, true).has_value());
  CHECK(quick.OnPlanning(10.0, false, true)->reason == SwitchReason::kStop);
  // the range is checked, by name
  p.stop_timeout_s = 0.0;
  CHECK_THROWS_WITH_AS(ModeManager{p}, doctest::Contains("stop_timeout_s"), std::invalid_argument);
}
