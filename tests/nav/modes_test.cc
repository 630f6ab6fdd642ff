#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "nav/efficient_mode.h"
#include "nav/grid_mode.h"
#include "nav/map_server.h"
#include "nav/navigator.h"
#include "nav/pose2.h"
#include "nav/trail.h"

using namespace rover::nav;

namespace {

Eigen::Isometry2d Integrate(const Eigen::Isometry2d& X, const DriveCommand& c, double dt) {
  const double yaw = Yaw(X);
  Eigen::Vector2d p = X.translation();
  const double v = c.v_mps, w = c.omega_radps;
  if (std::abs(w) < 1e-9) {
    p += v * dt * Eigen::Vector2d(std::cos(yaw), std::sin(yaw));
  } else {
    p += v / w *
         Eigen::Vector2d(std::sin(yaw + w * dt) - std::sin(yaw),
                         -std::cos(yaw + w * dt) + std::cos(yaw));
  }
  return MakePose2(p.x(), p.y(), yaw + w * dt);
}

// a world: a truth costmap, a map server fed by a 10 m "sensor" around the rover at `map_hz`
struct World {
  GridMap truth;
  MapServer server;
  World(int size, double res) : truth({0, 0}, res, size, size), server({0, 0}, res, size, size) {
    truth.AddLayer("cost", 0.0f);
  }
  void Rock(const Eigen::Vector2d& c, double r, float cost = 100.0f) {
    for (int iy = 0; iy < truth.size_y(); ++iy)
      for (int ix = 0; ix < truth.size_x(); ++ix)
        if ((truth.CenterOf({ix, iy}) - c).norm() <= r) truth.at("cost", {ix, iy}) = cost;
  }
  double range_m{10.0};
  void Sense(const Eigen::Vector2d& p, Mode mode, double t) {
    const Eigen::Vector2i lo = truth.UnboundedCellOf(p - Eigen::Vector2d(10, 10)).cwiseMax(0);
    const Eigen::Vector2i hi =
        truth.UnboundedCellOf(p + Eigen::Vector2d(10, 10))
            .cwiseMin(Eigen::Vector2i(truth.size_x() - 1, truth.size_y() - 1));
    GridMap local(truth.CenterOf(lo) - Eigen::Vector2d::Constant(truth.resolution_m() / 2),
                  truth.resolution_m(), hi.x() - lo.x() + 1, hi.y() - lo.y() + 1);
    local.AddLayer("cost", kUnknownCost);
    for (int iy = 0; iy < local.size_y(); ++iy)
      for (int ix = 0; ix < local.size_x(); ++ix) {
        const Eigen::Vector2i c = lo + Eigen::Vector2i(ix, iy);
        if ((truth.CenterOf(c) - p).norm() <= range_m)
          local.at("cost", {ix, iy}) = truth.at("cost", c);
      }
    server.Merge(local, "cost", mode, t);
  }
};

struct Run {
  bool reached{false};
  double time_s{0};
  double min_clearance_m{1e9};  // to truth cells with cost ≥ 100
  double min_y_in_band_m{1e9};  // lowest y while 19 m < x < 21 m (the conservative test's band)
  std::vector<ReplanReason> replans;
  std::vector<ModeEvent> events;
  std::vector<Mode> modes;  // per tick
  std::vector<double> speeds;
  std::vector<std::string> fallbacks;  // the motion check's, per tick
  bool stopped{false};
  Eigen::Vector2d final_W{0, 0};
};

double Clearance(const GridMap& truth, const Eigen::Vector2d& p) {
  double best = 1e9;
  for (int iy = 0; iy < truth.size_y(); ++iy)
    for (int ix = 0; ix < truth.size_x(); ++ix)
      if (truth.at("cost", {ix, iy}) >= 100.0f)
        best = std::min(best, (truth.CenterOf({ix, iy}) - p).norm());
  return best;
}

// the closed loop of tools/ in miniature: 10 Hz control, maps at 1 Hz, path check at 1 Hz
Run Drive(Navigator* nav, World* w, Eigen::Isometry2d X, const Eigen::Vector2d& goal,
          double max_time_s, const std::function<void(double, Navigator*)>& classify = {},
          const std::function<void(const Eigen::Isometry2d&)>& on_pose = {}) {
  Run run;
  w->server.SetWaypoints({goal});
  double speed = 0.0;
  GridMap window;
  for (double t = 0.0; t < max_time_s; t += 0.1) {
    if (classify) classify(t, nav);
    const Mode m = nav->manager().mode();
    ModeInput in;
    in.t_s = t;
    in.X_WR = X;
    in.speed_mps = speed;
    const auto wp = w->server.CurrentWaypoint();
    if (!wp) {
      run.reached = true;
      run.time_s = t;
      break;
    }
    in.waypoint_W = *wp;
    in.final_waypoint = w->server.IsFinalWaypoint();
    const bool map_due = std::fmod(t + 1e-6, 1.0) < 0.05;
    if (m != Mode::kEfficient && map_due) {
      w->Sense(X.translation(), m, t);
      window = w->server.Window(X.translation(), 20.0, w->truth.resolution_m(), m);
      in.local_map_updated = true;
    }
    in.local_map = (m != Mode::kEfficient && window.num_cells() > 0) ? &window : nullptr;
    const auto check = w->server.CheckPathIfDue(t, nav->path());
    (void)check;
    in.replan_signal = w->server.replan_requested();
    const auto out = nav->Step(in);
    if (out.mode_output.replan_reason != ReplanReason::kNone) {
      run.replans.push_back(out.mode_output.replan_reason);
      w->server.ClearReplanRequest();
    }

    run.modes.push_back(out.mode);
    run.speeds.push_back(out.cmd.v_mps);
    run.fallbacks.push_back(out.mode_output.motion_fallback);
    if (out.stopped) {
      run.stopped = true;
      break;
    }
    if (out.mode_output.status == ModeStatus::kWaypointReached)
      w->server.AdvanceWaypoints(X.translation());
    X = Integrate(X, out.cmd, 0.1);
    if (on_pose) on_pose(X);
    speed = out.cmd.v_mps;
    w->server.AdvanceWaypoints(X.translation());
    run.min_clearance_m = std::min(run.min_clearance_m, Clearance(w->truth, X.translation()));
    if (X.translation().x() > 19.0 && X.translation().x() < 21.0)
      run.min_y_in_band_m = std::min(run.min_y_in_band_m, X.translation().y());
  }
  run.events = nav->manager().events();
  run.final_W = X.translation();
  return run;
}

NavParams Params(Mode initial) {
  NavParams p;
  p.manager.initial_mode = initial;
  p.map_server.waypoint_reached_m = 0.5;
  ApplyRoverLimits({.half_width_m = 0.6, .min_turn_radius_m = 1.5, .max_yaw_rate_radps = 0.6}, &p);
  return p;
}

}  // namespace

TEST_CASE("The efficient mode drives a B-spline to a waypoint at 2 m/s and stops there") {
  World w(60, 0.5);
  Navigator nav(Params(Mode::kEfficient));
  const auto run = Drive(&nav, &w, MakePose2(5, 5, 0), {25, 15}, 60.0);
  CHECK(run.reached);
  // straight-line 22.4 m at 2 m/s is 11.2 s; the curve and the final approach add a little
  CHECK(run.time_s < 16.0);
  CHECK(*std::max_element(run.speeds.begin(), run.speeds.end()) == doctest::Approx(2.0));
  CHECK(run.replans.front() == ReplanReason::kNoPlan);
}

TEST_CASE("The safe mode replans when a rock it discovers blocks its path") {
  World w(60, 0.5);
  w.range_m = 5.0;
  w.Rock({11, 10}, 1.0);
  Navigator nav(Params(Mode::kSafe));
  const auto run = Drive(&nav, &w, MakePose2(5, 10, 0), {15, 10}, 100.0);
  CHECK(run.reached);
  CHECK(run.replans.front() == ReplanReason::kNoPlan);
  // the discovered rock is noticed on the path: by the mode's own check or the map server's
  CHECK(std::count(run.replans.begin(), run.replans.end(), ReplanReason::kBlocked) +
            std::count(run.replans.begin(), run.replans.end(), ReplanReason::kSignal) >=
        1);
  CHECK(run.min_clearance_m > 0.6 - 0.25);
}

TEST_CASE("The safe mode crosses a rock field it discovers on the way") {
  World w(80, 0.5);
  // a rock field across the straight line, seen only when within 10 m
  w.Rock({20, 10}, 1.5);
  w.Rock({20, 14}, 1.0);
  w.Rock({20, 6}, 1.0);
  w.Rock({30, 10}, 1.2);
  Navigator nav(Params(Mode::kSafe));
  const auto run = Drive(&nav, &w, MakePose2(5, 10, 0), {38, 10}, 200.0);
  CHECK(run.reached);
  // the inflation radius (0.6 m) from rock cell centres, less half a cell of tracking slack
  CHECK(run.min_clearance_m > 0.6 - 0.25);
  // the waypoint lies beyond the 20 m window: the path is re-extended as the rover nears its end
  CHECK(std::count(run.replans.begin(), run.replans.end(), ReplanReason::kHorizon) >= 1);
  CHECK(*std::max_element(run.speeds.begin(), run.speeds.end()) == doctest::Approx(0.8));
}

// The safe mode alone for the default rover (3.3 m long, 2.8 m track, 0.4 m wheels,
// skid-steered), with cost-90 cells as rocks the wheel tracks straddle
NavParams DefaultRoverSafeParams() {
  NavParams p;
  p.manager.initial_mode = Mode::kSafe;
  p.map_server.waypoint_reached_m = 0.5;
  ApplyRoverLimits({.half_width_m = 1.6,
                    .min_turn_radius_m = 0.0,
                    .max_yaw_rate_radps = 0.6,
                    .track_m = 2.8,
                    .wheel_width_m = 0.4,
                    .length_m = 3.3},
                   &p);
  p.safe.astar.straddle.obstacle_cost = 90.0;
  p.map_server.safe_straddle_cost = 90.0;
  return p;
}

// Random fields of rocks a wheel must not touch (cost 90 < lethal), on the route of the default
// rover (3.3 m long, 2.8 m track, 0.4 m wheels, skid-steered), in the safe mode alone. Returns
// the ticks after which a wheel (bare, no clearance) stands on a rock cell of the truth map.
struct FieldRun {
  Run run;
  int ticks{0}, ticks_on_rock{0};
  long safe_ticks{0};
};
FieldRun DriveRockField(unsigned seed, int rocks, bool check_drive) {
  World w(120, 0.5);
  w.range_m = 10.0;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> ux(12.0, 40.0), uy(14.0, 26.0);
  for (int k = 0; k < rocks; ++k) w.Rock({ux(rng), uy(rng)}, 0.2, 90.0f);
  NavParams p = DefaultRoverSafeParams();
  p.safe.check_drive = check_drive;
  // the planner's clearance of a finer map than the safe mode's 0.5 m default assumes: paths
  // threaded this close, the drive check is what keeps the corner-cutting wheels off the rocks
  p.safe.astar.straddle.margin_m = 0.1;
  StraddleParams bare = p.safe.astar.straddle;
  bare.margin_m = 0.0;
  Navigator nav(p);
  FieldRun f;
  f.run = Drive(&nav, &w, MakePose2(4.0, 20.0, 0.0), {46.0, 20.0}, 400.0, {},
                [&](const Eigen::Isometry2d& X) {
                  ++f.ticks;
                  f.ticks_on_rock += !TracksClearAt(w.truth, "cost", bare, X);
                });
  f.safe_ticks = std::count(f.run.modes.begin(), f.run.modes.end(), Mode::kSafe);
  return f;
}

TEST_CASE("Through fields of straddle-only rocks the safe mode never drives a wheel onto one") {
  int reached = 0, on_rock_unchecked = 0;
  for (const int rocks : {40, 60, 80})
    for (unsigned seed = 1; seed <= 4; ++seed) {
      const FieldRun f = DriveRockField(seed, rocks, true);
      INFO(rocks, " rocks, seed ", seed, ": final position ", f.run.final_W.transpose(),
           ", safe-mode ticks ", f.safe_ticks, " of ", f.run.modes.size(), ", on a rock ",
           f.ticks_on_rock, " of ", f.ticks);
      reached += f.run.reached;
      CHECK(f.run.reached);
      CHECK(f.safe_ticks == static_cast<long>(f.run.modes.size()));  // no escalation
      CHECK(f.ticks > 100);
      CHECK(f.ticks_on_rock == 0);
      on_rock_unchecked += DriveRockField(seed, rocks, false).ticks_on_rock;
    }
  CHECK(reached == 12);
  // pure pursuit unchecked cuts the corners the planner threaded between the rocks
  CHECK(on_rock_unchecked > 0);
}

TEST_CASE("The conservative mode detours around cost above its tolerance") {
  World w(80, 0.5);
  // a costly (80) band across the route with a cheap gap to the north, inside the 10 m range
  for (int iy = 0; iy < 30; ++iy)
    for (int ix = 38; ix < 42; ++ix) w.truth.at("cost", {ix, iy}) = 80.0f;
  NavParams p = Params(Mode::kConservative);
  p.conservative.astar.cost_weight = 30.0;  // 2 m at factor 25 dwarfs the 20 m detour
  Navigator nav(p);
  const auto run = Drive(&nav, &w, MakePose2(5, 10, 0), {35, 10}, 400.0);
  INFO("final position " << run.final_W.transpose());
  CHECK(run.reached);
  CHECK(run.min_clearance_m > 1e6);  // no lethal cell in this world at all
  // never drove through the band: the route went round y ≥ 15
  // (the band ends at y = 15; pure pursuit may shave its corner by a few centimetres)
  CHECK(run.min_y_in_band_m > 14.8);
  CHECK(std::count(run.replans.begin(), run.replans.end(), ReplanReason::kCostAbove) +
            std::count(run.replans.begin(), run.replans.end(), ReplanReason::kNoPlan) >=
        1);
  CHECK(*std::max_element(run.speeds.begin(), run.speeds.end()) == doctest::Approx(0.5));
}

TEST_CASE("A switch keeps the rover moving on the old path until the new mode has a plan") {
  World w(80, 0.5);
  Navigator nav(Params(Mode::kEfficient));
  // classified rocky at t = 3 s: safe mode, whose first map arrives at t = 4 s
  const auto classify = [](double t, Navigator* n) {
    if (std::abs(t - 3.0) < 0.05) n->OnClassification(t, TerrainClass::kRocky);
  };
  const auto run = Drive(&nav, &w, MakePose2(5, 10, 0), {35, 10}, 120.0, classify);
  CHECK(run.reached);
  REQUIRE(run.events.size() == 1u);
  CHECK(run.events[0].from == Mode::kEfficient);
  CHECK(run.events[0].to == Mode::kSafe);
  // from the switch (tick 31) to the first map (tick 40) the rover drove on at the safe speed
  for (int k = 31; k < 40; ++k) {
    INFO("tick " << k);
    CHECK(run.modes[k] == Mode::kSafe);
    CHECK(run.speeds[k] > 0.7);  // about the safe speed (0.8), regulated a little in the turn
  }
}

TEST_CASE("A walled-in waypoint escalates safe → conservative, then stops and reports") {
  World w(60, 0.5);
  // a closed ring of rock around the goal
  for (int iy = 0; iy < 60; ++iy)
    for (int ix = 0; ix < 60; ++ix) {
      const double r = (w.truth.CenterOf({ix, iy}) - Eigen::Vector2d(15, 10)).norm();
      if (r > 2.0 && r < 3.0) w.truth.at("cost", {ix, iy}) = 100.0f;
    }
  NavParams p = Params(Mode::kSafe);
  p.manager.escalation_timeout_s = 5.0;
  Navigator nav(p);
  const auto run = Drive(&nav, &w, MakePose2(3, 10, 0), {15, 10}, 120.0);
  CHECK_FALSE(run.reached);
  CHECK(run.stopped);
  REQUIRE(run.events.size() == 2u);
  CHECK(run.events[0].reason == SwitchReason::kEscalation);
  CHECK(run.events[0].to == Mode::kConservative);
  CHECK(run.events[1].reason == SwitchReason::kStop);
  CHECK(run.min_clearance_m > 0.3);  // it never drove into the ring
}

TEST_CASE("Mode params validate with the full field path") {
  NavParams p;
  p.safe.astar.cost_weight = -1;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("safe.astar.cost_weight"),
                       std::invalid_argument);
  p = {};
  p.efficient.pursuit.min_lookahead_m = 0;
  CHECK_THROWS_WITH_AS(Navigator{p}, doctest::Contains("efficient.pursuit.min_lookahead_m"),
                       std::invalid_argument);
}

// the default rover (3.3 m long, 2.8 m track) facing a row of rocks, with rows beside its
// wheels: a turn on the spot swings a corner wheel onto one, and the waypoint lies behind it
Run DriveOutOfPocket(bool reverse_along_path, int* on_rock) {
  World w(160, 0.25);
  // rocks a wheel must not touch (the tracks straddle them): a row ahead, rows beside
  for (double y = 17.0; y <= 23.0; y += 0.25) w.Rock({23.3, y}, 0.2, 90.0f);
  for (double x = 17.2; x <= 23.3; x += 0.25)
    for (const double y : {17.8, 22.2}) w.Rock({x, y}, 0.2, 90.0f);
  NavParams p = DefaultRoverSafeParams();
  p.safe.reverse_along_path = reverse_along_path;
  StraddleParams bare = p.safe.astar.straddle;
  bare.margin_m = 0.0;
  Navigator nav(p);
  *on_rock = 0;
  return Drive(
      &nav, &w, MakePose2(20.0, 20.0, 0.0), {6.0, 20.0}, 200.0, {},
      [&](const Eigen::Isometry2d& X) { *on_rock += !TracksClearAt(w.truth, "cost", bare, X); });
}

TEST_CASE("Boxed in with no room to turn, the rover follows a path behind it tail first") {
  int on_rock = 0, on_rock_backing = 0;
  const Run run = DriveOutOfPocket(true, &on_rock);
  const Run backing = DriveOutOfPocket(false, &on_rock_backing);
  MESSAGE("tail first: " << run.time_s << " s; backing away and replanning: " << backing.time_s
                         << " s");
  CHECK(run.reached);
  CHECK(on_rock == 0);
  CHECK(std::count(run.fallbacks.begin(), run.fallbacks.end(), "reverse") > 10);
  // backing away straight 0.45 m at a time, stopping to plan again after each, gets out too,
  // more slowly
  CHECK(backing.reached);
  CHECK(on_rock_backing == 0);
  CHECK(std::count(backing.fallbacks.begin(), backing.fallbacks.end(), "reverse") == 0);
  CHECK(run.time_s < backing.time_s);
}

namespace {
// the default rover with a rock behind its left rear wheel's swing: a turn on the spot of more
// than about 55° to the left sweeps that wheel through it, and a row of rocks ahead-left closes
// the 8-connected ways north-east; the waypoint lies north
Run DriveOutOfTurnPocket(SeededStart seeded_start, int* on_rock) {
  World w(160, 0.25);
  const Eigen::Vector2d p0(20.0, 20.0);
  w.Rock(p0 + 2.16 * Eigen::Vector2d(std::cos(3.49), std::sin(3.49)), 0.2, 90.0f);
  w.Rock(p0 + 2.16 * Eigen::Vector2d(std::cos(-2.6), std::sin(-2.6)), 0.2, 90.0f);
  for (double x = 18.0; x <= 23.0; x += 0.25) w.Rock({x, 23.6}, 0.2, 90.0f);
  NavParams p = DefaultRoverSafeParams();
  p.safe.seeded_start = seeded_start;
  StraddleParams bare = p.safe.astar.straddle;
  bare.margin_m = 0.0;
  Navigator nav(p);
  *on_rock = 0;
  return Drive(
      &nav, &w, MakePose2(p0.x(), p0.y(), 0.0), {20.0, 34.0}, 200.0, {},
      [&](const Eigen::Isometry2d& X) { *on_rock += !TracksClearAt(w.truth, "cost", bare, X); });
}
}  // namespace

TEST_CASE("Planning from the motions it can make, the rover turns, drives the leg, then follows") {
  int on_rock = 0, on_rock_plain = 0;
  const Run run = DriveOutOfTurnPocket(SeededStart::kAlways, &on_rock);
  const Run plain = DriveOutOfTurnPocket(SeededStart::kOff, &on_rock_plain);
  const auto count = [](const Run& r, const char* f) {
    return std::count(r.fallbacks.begin(), r.fallbacks.end(), f);
  };
  MESSAGE("seeded: reached " << run.reached << " in " << run.time_s << " s, lead-in ticks "
                             << count(run, "lead_in_turn") + count(run, "lead_in")
                             << "; without: reached " << plain.reached << " in " << plain.time_s
                             << " s, stopped " << plain.stopped);
  CHECK(run.reached);
  CHECK(on_rock == 0);
  CHECK(count(run, "lead_in_turn") + count(run, "lead_in") + count(run, "lead_in_reverse") > 0);
  CHECK(on_rock_plain == 0);
}

namespace {
// the default rover drives east toward a waypoint ringed by rock that it sees only 4 m off:
// it goes round the ring looking for a way in and stands walled out with no path
Run DriveToRingedGoal(double retreat_m, int* on_rock, std::vector<Eigen::Vector2d>* poses,
                      double trap_radius_m = 0.0) {
  World w(160, 0.25);
  w.range_m = 4.0;
  for (int iy = 0; iy < w.truth.size_y(); ++iy)
    for (int ix = 0; ix < w.truth.size_x(); ++ix) {
      const double r = (w.truth.CenterOf({ix, iy}) - Eigen::Vector2d(32, 20)).norm();
      if (r > 2.0 && r < 3.5) w.truth.at("cost", {ix, iy}) = 100.0f;
    }
  NavParams p = DefaultRoverSafeParams();
  p.manager.allow_escalation = false;
  p.manager.escalation_timeout_s = 10.0;
  p.safe.retreat_m = retreat_m;
  p.safe.retreat_after_s = 3.0;
  p.safe.max_retreats_here = 2;
  p.safe.retreat_margin_m = 0.0;  // its path round the ring keeps only the planner margin
  p.safe.trap_radius_m = trap_radius_m;
  p.safe.max_traps = 1;
  StraddleParams bare = p.safe.astar.straddle;
  bare.margin_m = 0.0;
  Navigator nav(p);
  *on_rock = 0;
  poses->assign(1, Eigen::Vector2d(4.0, 20.0));  // poses[i]: where tick i starts
  return Drive(&nav, &w, MakePose2(4.0, 20.0, 0.0), {32.0, 20.0}, 300.0, {},
               [&](const Eigen::Isometry2d& X) {
                 *on_rock += !TracksClearAt(w.truth, "cost", bare, X);
                 poses->push_back(X.translation());
               });
}
}  // namespace

TEST_CASE("Walled out where it stands, the rover retraces the way it came, twice at most") {
  int on_rock = 0, on_rock_standing = 0;
  std::vector<Eigen::Vector2d> poses, poses_standing;
  const Run run = DriveToRingedGoal(4.0, &on_rock, &poses);
  const Run standing = DriveToRingedGoal(0.0, &on_rock_standing, &poses_standing);
  CHECK_FALSE(standing.reached);
  CHECK(standing.stopped);
  CHECK(std::count(standing.fallbacks.begin(), standing.fallbacks.end(), "retreat") == 0);
  CHECK(on_rock_standing == 0);
  // the same run up to the first stand; then two retreats of 4 m each, tail first, and it gives
  // up (the manager stops the run 10 s after the last)
  CHECK_FALSE(run.reached);
  CHECK(run.stopped);
  CHECK(on_rock == 0);
  const auto first = std::find(run.fallbacks.begin(), run.fallbacks.end(), "retreat");
  REQUIRE(first != run.fallbacks.end());
  const std::size_t k = static_cast<std::size_t>(first - run.fallbacks.begin());
  REQUIRE(poses.size() == run.fallbacks.size());
  CHECK((poses[k] - standing.final_W).norm() < 0.05);
  double retreated_m = 0.0;
  int retreats = 0, backward = 0, ticks = 0;
  for (std::size_t i = k; i + 1 < run.fallbacks.size(); ++i) {
    if (run.fallbacks[i] != "retreat") continue;
    retreats += run.fallbacks[i - 1] != "retreat";
    ++ticks;
    backward += run.speeds[i] < 0.0;
    retreated_m += (poses[i + 1] - poses[i]).norm();
  }
  MESSAGE("stood at (" << standing.final_W.transpose() << "); retreated " << retreated_m << " m in "
                       << retreats << " retreats to (" << run.final_W.transpose() << ")");
  CHECK(retreats == 2);
  CHECK(backward == ticks);
  CHECK(retreated_m == doctest::Approx(2 * (4.0 - 0.3)).epsilon(0.04));  // each to 0.3 m of its end
  // along the way it came: the end lies on the path driven before the first stand
  double off_m = 1e9;
  for (std::size_t i = 0; i < k; ++i) off_m = std::min(off_m, (poses[i] - run.final_W).norm());
  CHECK(off_m < 0.3);
}

TEST_CASE("Walled out after its retreats, the rover remembers the place, backs 8 m, keeps off it") {
  int on_rock = 0, on_rock_plain = 0;
  std::vector<Eigen::Vector2d> poses, poses_plain;
  const Run run = DriveToRingedGoal(4.0, &on_rock, &poses, 1.5);
  const Run plain = DriveToRingedGoal(4.0, &on_rock_plain, &poses_plain);
  CHECK(on_rock == 0);
  CHECK(run.stopped);
  REQUIRE(poses.size() == run.fallbacks.size());
  // the retreats: start tick and length of each
  std::vector<std::pair<std::size_t, double>> retreats;
  for (std::size_t i = 1; i + 1 < run.fallbacks.size(); ++i) {
    if (run.fallbacks[i] != "retreat") continue;
    if (run.fallbacks[i - 1] != "retreat") retreats.push_back({i, 0.0});
    retreats.back().second += (poses[i + 1] - poses[i]).norm();
  }
  MESSAGE(retreats.size() << " retreats; the third " << (retreats.size() > 2 ? retreats[2].second : 0.0)
                          << " m from (" << (retreats.size() > 2 ? poses[retreats[2].first] : Eigen::Vector2d(0, 0)).transpose() << ")");
  // as without the memory up to the second retreat's end; then the long one, from where the
  // plain run gave up
  REQUIRE(retreats.size() >= 3);
  CHECK(retreats[0].second < 4.0);
  CHECK(retreats[1].second < 4.0);
  CHECK(retreats[2].second == doctest::Approx(8.0 - 0.3).epsilon(0.05));
  const Eigen::Vector2d trap = poses[retreats[2].first];
  CHECK((trap - plain.final_W).norm() < 0.05);
  // from the long retreat's end on, the rover keeps out of the remembered place
  std::size_t end = retreats[2].first;
  while (end < run.fallbacks.size() && run.fallbacks[end] == "retreat") ++end;
  double nearest = 1e9;
  for (std::size_t i = end; i < poses.size(); ++i) nearest = std::min(nearest, (poses[i] - trap).norm());
  MESSAGE("nearest to the remembered place after the long retreat: " << nearest << " m");
  CHECK(nearest > 1.5);
}

TEST_CASE("A safe mode that cannot hand over takes the conservative mode's recoveries") {
  const GridModeParams safe = SafeModeDefaults();
  CHECK(safe.seeded_start == SeededStart::kOff);
  CHECK(safe.retreat_m == 0.0);
  CHECK(safe.trap_radius_m == 0.0);
  const GridModeParams alone = WithOwnRecoveries(safe);
  const GridModeParams conservative = ConservativeModeDefaults();
  CHECK(alone.seeded_start == SeededStart::kAfterRefusal);
  CHECK(alone.retreat_m == conservative.retreat_m);
  CHECK(alone.trap_radius_m == conservative.trap_radius_m);
  // the oscillation check hands a place over: on where the safe mode can escalate, off alone
  // and in the conservative mode
  CHECK(safe.oscillation.window_s > 0.0);
  CHECK(alone.oscillation.window_s == 0.0);
  CHECK(conservative.oscillation.window_s == 0.0);
  CHECK(alone.speed_mps == safe.speed_mps);  // the rest is the safe mode's own
  CHECK(alone.astar.cost_model == safe.astar.cost_model);
  // what is set already stays
  GridModeParams set = safe;
  set.seeded_start = SeededStart::kAlways;
  set.retreat_m = 2.0;
  set.trap_radius_m = 0.5;
  const GridModeParams kept = WithOwnRecoveries(set);
  CHECK(kept.seeded_start == SeededStart::kAlways);
  CHECK(kept.retreat_m == 2.0);
  CHECK(kept.trap_radius_m == 0.5);
  CHECK_NOTHROW(alone.Validate());
}

namespace {
// the default rover walled off its waypoint (a closed ring of rock round it), standing with its
// way back `bearing_rad` off its heading (counter-clockwise): the trail runs 6 m straight from
// there; the mode plans on the whole truth map and has no path
struct AcrossRun {
  std::vector<DriveCommand> cmds;  // per tick
  std::vector<std::string> fallbacks;
  std::vector<Eigen::Isometry2d> poses;  // where each tick starts
  int on_rock{0};
};
AcrossRun StandAcrossTrail(double bearing_rad) {
  World w(160, 0.25);
  for (int iy = 0; iy < w.truth.size_y(); ++iy)
    for (int ix = 0; ix < w.truth.size_x(); ++ix) {
      const double r = (w.truth.CenterOf({ix, iy}) - Eigen::Vector2d(32, 20)).norm();
      if (r > 2.0 && r < 3.5) w.truth.at("cost", {ix, iy}) = 100.0f;
    }
  GridModeParams p = WithOwnRecoveries(DefaultRoverSafeParams().safe);
  p.retreat_after_s = 2.0;
  p.retreat_margin_m = 0.0;
  p.trap_radius_m = 0.0;
  GridMode mode(Mode::kSafe, p);
  const double yaw0 = 0.5 * std::numbers::pi;
  Eigen::Isometry2d X = MakePose2(20.0, 20.0, yaw0);
  const Eigen::Vector2d u(std::cos(yaw0 + bearing_rad), std::sin(yaw0 + bearing_rad));
  Trail trail;
  for (double s = 6.0; s >= 0.0; s -= 0.1) trail.Add(X.translation() + s * u);
  StraddleParams bare = p.astar.straddle;
  bare.margin_m = 0.0;
  AcrossRun run;
  double speed = 0.0;
  for (double t = 0.0; t < 40.0; t += 0.1) {
    trail.Add(X.translation());
    ModeInput in;
    in.t_s = t;
    in.X_WR = X;
    in.speed_mps = speed;
    in.waypoint_W = {32.0, 20.0};
    in.final_waypoint = true;
    in.local_map = &w.truth;
    in.local_map_updated = std::fmod(t + 1e-6, 1.0) < 0.05;
    in.trail_W = &trail.points();
    const ModeOutput out = mode.Step(in);
    run.poses.push_back(X);
    run.cmds.push_back(out.cmd);
    run.fallbacks.push_back(out.motion_fallback);
    X = Integrate(X, out.cmd, 0.1);
    speed = out.cmd.v_mps;
    run.on_rock += !TracksClearAt(w.truth, "cost", bare, X);
  }
  return run;
}
}  // namespace

TEST_CASE("Standing across the way it came, the walled-in rover turns onto it, then retraces it") {
  // 80° off the heading: the nearer alignment is nose first, a turn of 80° to the left
  const double bearing = 80.0 * std::numbers::pi / 180.0;
  const AcrossRun run = StandAcrossTrail(bearing);
  const auto first = std::find(run.fallbacks.begin(), run.fallbacks.end(), "retreat");
  REQUIRE(first != run.fallbacks.end());
  const std::size_t k = static_cast<std::size_t>(first - run.fallbacks.begin());
  // first the turn on the spot, to the left
  CHECK(run.cmds[k].v_mps == 0.0);
  CHECK(run.cmds[k].omega_radps > 0.0);
  std::size_t drive = k;
  while (drive < run.cmds.size() && run.fallbacks[drive] == "retreat" && run.cmds[drive].v_mps == 0.0)
    ++drive;
  REQUIRE(drive < run.cmds.size());
  REQUIRE(run.fallbacks[drive] == "retreat");
  // then nose first along the trail, lined up with it
  const double trail_heading = 0.5 * std::numbers::pi + bearing;
  CHECK(std::abs(WrapAngle(Yaw(run.poses[drive]) - trail_heading)) < 0.06);
  CHECK(run.cmds[drive].v_mps > 0.0);
  std::size_t end = drive;
  while (end < run.cmds.size() && run.fallbacks[end] == "retreat") ++end;
  // along the way it came, 4 m less the pursuit's 0.3 m goal tolerance
  const Eigen::Vector2d start = run.poses[k].translation();
  const Eigen::Vector2d stop = run.poses[end - 1].translation();
  const Eigen::Vector2d u(std::cos(trail_heading), std::sin(trail_heading));
  const Eigen::Vector2d off = stop - start;
  MESSAGE("turned " << drive - k << " ticks, retreated " << off.norm() << " m, "
                    << std::abs(u.x() * off.y() - u.y() * off.x()) << " m off the trail");
  CHECK(off.dot(u) == doctest::Approx(4.0 - 0.3).epsilon(0.05));
  CHECK(std::abs(u.x() * off.y() - u.y() * off.x()) < 0.15);
  CHECK(run.on_rock == 0);
  // 100° off: the nearer alignment is tail first, a turn of 80° to the right, then backwards
  const AcrossRun tail = StandAcrossTrail(100.0 * std::numbers::pi / 180.0);
  const auto tfirst = std::find(tail.fallbacks.begin(), tail.fallbacks.end(), "retreat");
  REQUIRE(tfirst != tail.fallbacks.end());
  std::size_t t = static_cast<std::size_t>(tfirst - tail.fallbacks.begin());
  CHECK(tail.cmds[t].omega_radps < 0.0);
  while (t < tail.cmds.size() && tail.fallbacks[t] == "retreat" && tail.cmds[t].v_mps == 0.0) ++t;
  REQUIRE(t < tail.cmds.size());
  CHECK(tail.cmds[t].v_mps < 0.0);
  CHECK(tail.on_rock == 0);
}
