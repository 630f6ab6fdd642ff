#include "sim/world.h"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "sim/rover_sim.h"
#include "tests/sim/sim_fixtures.h"

namespace rover::sim {
namespace {

using testing::BoxRock;
using testing::PlaneTerrain;

RoverSimParams Params() { return RoverSimParams{}; }

TEST_CASE("The rover settles on flat ground at its rest height and stays put") {
  const TerrainModel t = PlaneTerrain(20, 12);
  RoverSim sim(t, RoverModel{}, Params(), {6.0, 6.0, 0.0});
  REQUIRE(sim.StepTo(3.0) == StepStatus::kOk);
  const RoverState& s = sim.truth();
  // static sag is built into the rest position: the R origin ends on the ground
  CHECK(s.X_WR.translation().z() == doctest::Approx(0.0).epsilon(0).scale(1).epsilon(0.02));
  CHECK(std::abs(s.X_WR.translation().x() - 6.0) < 0.01);
  CHECK(s.v_W.norm() < 0.01);
  double load = 0;
  for (const auto& w : s.wheels) load += w.normal_force_n;
  CHECK(load == doctest::Approx(1000.0 * 3.71).epsilon(0.02));
  CHECK(sim.safety().events().empty());
}

TEST_CASE("A commanded 0.5 m/s on flat ground is reached within 2 s and held within 3 %") {
  const TerrainModel t = PlaneTerrain(30, 12);
  RoverSim sim(t, RoverModel{}, Params(), {4.0, 6.0, 0.0});
  sim.StepTo(1.0);
  const double t0 = sim.time_s();
  sim.SetCommand({0.5, 0.0});
  REQUIRE(sim.StepTo(t0 + 2.0) == StepStatus::kOk);
  CHECK(sim.truth().forward_speed_mps() == doctest::Approx(0.5).epsilon(0.03));
  double lo = 1e9, hi = -1e9;
  while (sim.time_s() < t0 + 10.0) {
    if (sim.Step() != StepStatus::kOk) FAIL(sim.world().blowup_reason());
    lo = std::min(lo, sim.truth().forward_speed_mps());
    hi = std::max(hi, sim.truth().forward_speed_mps());
  }
  MESSAGE("speed held in [" << lo << ", " << hi << "] m/s");
  CHECK(lo > 0.5 * 0.97);
  CHECK(hi < 0.5 * 1.03);
  CHECK(std::abs(sim.truth().X_WR.translation().y() - 6.0) < 0.05);
  CHECK(sim.safety().events().empty());
}

// least-squares circle through points (Kåsa fit): returns the radius
double FitCircleRadius(const std::vector<Eigen::Vector2d>& p) {
  Eigen::MatrixXd A(p.size(), 3);
  Eigen::VectorXd b(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) {
    A.row(i) << p[i].x(), p[i].y(), 1.0;
    b(i) = -(p[i].squaredNorm());
  }
  const Eigen::Vector3d c = A.colPivHouseholderQr().solve(b);
  const Eigen::Vector2d center(-c(0) / 2, -c(1) / 2);
  return std::sqrt(center.squaredNorm() - c(2));
}

TEST_CASE("A commanded yaw rate on flat ground gives the turn radius v/w within 5 %") {
  const TerrainModel t = PlaneTerrain(24, 24);
  for (const double w : {0.1, -0.25}) {
    CAPTURE(w);
    RoverSim sim(t, RoverModel{}, Params(), {12.0, 12.0 - 0.5 / w, 0.0});
    sim.StepTo(1.0);
    sim.SetCommand({0.5, w});
    sim.StepTo(6.0);  // past the acceleration ramp and the steering transient
    std::vector<Eigen::Vector2d> path;
    const double yaw0 = sim.truth().yaw_rad();
    double yaw_travel = 0.0, prev = yaw0;
    while (sim.time_s() < 6.0 + 0.8 * 2 * M_PI / std::abs(w) * 0.5) {
      REQUIRE(sim.Step() == StepStatus::kOk);
      if (sim.world().step_count() % 24 == 0)
        path.push_back(sim.truth().X_WR.translation().head<2>());
      const double y = sim.truth().yaw_rad();
      yaw_travel += std::atan2(std::sin(y - prev), std::cos(y - prev));
      prev = y;
    }
    const double radius = FitCircleRadius(path);
    MESSAGE("w = " << w << ": radius " << radius << " m (expected " << 0.5 / std::abs(w)
                   << "), yaw travelled " << yaw_travel << " rad");
    CHECK(radius == doctest::Approx(0.5 / std::abs(w)).epsilon(0.05));
    CHECK(yaw_travel * w > 0.0);
    CHECK(sim.safety().events().empty());
  }
}

TEST_CASE("Driving at 2 m/s into a rock taller than the climbable step is stopped or deflected") {
  TerrainModel t = PlaneTerrain(24, 12);
  const RoverModel model;
  const double wheel_y = 6.0 + model.wheels.track_m / 2;  // the left wheels' line
  double half = 0.0;
  SUBCASE("a rock in the left wheels' path") {
    half = 0.4;
    t.rocks.push_back(BoxRock(7, {16.0, wheel_y, 0.0}, 2 * half, 2 * half, 0.4));
  }
  SUBCASE("a rock ahead of the body, between the wheel rows") {
    half = 0.6;
    t.rocks.push_back(BoxRock(7, {16.0, 6.0, 0.0}, 2 * half, 2 * half, 1.0));
  }
  const Rock& rock = t.rocks.back();
  REQUIRE(rock.height_m > model.suspension.max_step_m);
  RoverSim sim(t, model, Params(), {3.0, 6.0, 0.0});
  sim.StepTo(0.5);
  sim.SetCommand({2.0, 0.0});
  double top_speed = 0.0, max_yaw = 0.0;
  int wheels_inside_rock = 0;
  while (sim.time_s() < 12.0) {
    REQUIRE(sim.Step() == StepStatus::kOk);
    const RoverState& s = sim.truth();
    top_speed = std::max(top_speed, s.forward_speed_mps());
    max_yaw = std::max(max_yaw, std::abs(s.yaw_rad()));
    // no wheel hub below the rock's top may be inside its footprint: it was not driven through
    for (int i = 0; i < RoverModel::kNumWheels; ++i) {
      const Eigen::Vector3d hub = s.X_WR * model.WheelHub_R(i);
      const bool inside = std::abs(hub.x() - rock.center_W.x()) < half &&
                          std::abs(hub.y() - rock.center_W.y()) < half && hub.z() < rock.height_m;
      wheels_inside_rock += inside;
    }
  }
  const double x_end = sim.truth().X_WR.translation().x();
  MESSAGE("top speed " << top_speed << " m/s, rover at x = " << x_end << ", max |yaw| "
                       << max_yaw * 180 / M_PI << " deg");
  CHECK(top_speed > 1.9);
  CHECK(wheels_inside_rock == 0);
  // stopped (the body stays behind the rock) or deflected (turned away by the strike)
  CHECK((x_end + model.chassis.body_length_m / 2 < rock.center_W.x() - half + 0.05 ||
         max_yaw > 10.0 * M_PI / 180.0));
  int rock_hazards = 0;
  for (const auto& e : sim.safety().events()) {
    MESSAGE(std::string(ToString(e.kind))
            << " " << e.object << " " << e.part << " t=" << e.t_s << " magnitude=" << e.magnitude);
    if (e.object == "rock 7" &&
        (e.kind == HazardKind::kRockStrike || e.kind == HazardKind::kRockStep))
      ++rock_hazards;
  }
  CHECK(rock_hazards >= 1);
}

TEST_CASE("A rover pushing against a wall is stuck after stuck_time_s, and no longer once it backs away") {
  TerrainModel t = PlaneTerrain(24, 12);
  const RoverModel model;
  t.rocks.push_back(BoxRock(7, {10.0, 6.0, 0.0}, 1.0, 8.0, 1.5));  // a wall across the way
  RoverSim sim(t, model, Params(), {5.0, 6.0, 0.0});
  sim.StepTo(0.5);
  sim.SetCommand({0.3, 0.0});
  double longest = 0.0;
  while (sim.time_s() < 30.0) {
    REQUIRE(sim.Step() == StepStatus::kOk);
    longest = std::max(longest, sim.safety().stuck_for_s());
  }
  MESSAGE("stuck for " << sim.safety().stuck_for_s() << " s at x = "
                       << sim.truth().X_WR.translation().x());
  // it reaches the wall within about 10 s and pushes on for the rest
  CHECK(sim.safety().stuck_for_s() > model.safety.stuck_time_s);
  CHECK(sim.safety().stuck_for_s() == doctest::Approx(longest));
  CHECK(sim.safety().Count(HazardKind::kStuck) >= 1);
  // backing away is progress
  sim.SetCommand({-0.3, 0.0});
  sim.StepTo(sim.time_s() + 3.0);
  CHECK(sim.safety().stuck_for_s() < 1.0);
  // standing with no command is not stuck
  sim.SetCommand({0.0, 0.0});
  sim.StepTo(sim.time_s() + 12.0);
  CHECK(sim.safety().stuck_for_s() == 0.0);
}

TEST_CASE("Driving at 2 m/s over rocks well below the climbable step raises no hazard") {
  TerrainModel t = PlaneTerrain(30, 12);
  const RoverModel model;
  int id = 0;
  for (double x = 10.0; x < 22.0; x += 2.5) {
    t.rocks.push_back(BoxRock(id++, {x, 6.0 + model.wheels.track_m / 2, 0.0}, 0.25, 0.25, 0.12));
    t.rocks.push_back(
        BoxRock(id++, {x + 1.2, 6.0 - model.wheels.track_m / 2, 0.0}, 0.3, 0.3, 0.15));
    t.rocks.push_back(BoxRock(id++, {x + 0.6, 6.0, 0.0}, 0.3, 0.3, 0.2));  // under the belly
  }
  RoverSim sim(t, model, Params(), {3.0, 6.0, 0.0});
  sim.StepTo(0.5);
  sim.SetCommand({2.0, 0.0});
  int wheel_on_rock_steps = 0;
  while (sim.time_s() < 14.0) {
    REQUIRE(sim.Step() == StepStatus::kOk);
    for (const auto& w : sim.truth().wheels) wheel_on_rock_steps += w.rock_id >= 0;
  }
  for (const auto& e : sim.safety().events())
    MESSAGE(std::string(ToString(e.kind)) << " " << e.object << " " << e.part << " t=" << e.t_s);
  CHECK(sim.truth().X_WR.translation().x() > 24.0);  // it went over them
  CHECK(wheel_on_rock_steps > 20);                   // the wheels did ride on them
  CHECK(sim.safety().events().empty());
}

TEST_CASE("Driving at 2 m/s over rocks 0.6 to 0.9 times the climbable step raises no hazard") {
  // the chassis holds each wheel's unclimbable part at the rest position: with the suspension
  // compressed it sits lower than max_step above the ground, and a climbable rock must still
  // not meet it
  TerrainModel t = PlaneTerrain(44, 12);
  const RoverModel model;
  const double step = model.suspension.max_step_m;
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> frac(0.6, 0.9), size(0.3, 0.6), jitter(-0.15, 0.15);
  int id = 0;
  double lowest = 1e9, highest = 0.0;
  for (double x = 9.0; x < 34.0; x += 1.7) {
    for (const double side : {1.0, -1.0}) {
      const double h = frac(rng) * step;
      lowest = std::min(lowest, h);
      highest = std::max(highest, h);
      const double y = 6.0 + side * model.wheels.track_m / 2 + jitter(rng);
      t.rocks.push_back(BoxRock(id++, {x + (side > 0 ? 0.0 : 0.85), y, 0.0}, size(rng), size(rng),
                                h, 0.1, jitter(rng)));
    }
  }
  REQUIRE(highest < 0.9 * step + 1e-9);
  REQUIRE(lowest > 0.6 * step - 1e-9);
  RoverSim sim(t, model, Params(), {3.0, 6.0, 0.0});
  sim.StepTo(0.5);
  sim.SetCommand({2.0, 0.0});
  int wheel_on_rock_steps = 0;
  double max_suspension = 0.0;
  while (sim.time_s() < 20.0) {
    REQUIRE(sim.Step() == StepStatus::kOk);
    for (const auto& w : sim.truth().wheels) {
      wheel_on_rock_steps += w.rock_id >= 0;
      max_suspension = std::max(max_suspension, w.suspension_m);
    }
  }
  for (const auto& e : sim.safety().events())
    MESSAGE(std::string(ToString(e.kind))
            << " " << e.object << " " << e.part << " t=" << e.t_s << " magnitude=" << e.magnitude);
  MESSAGE(t.rocks.size() << " rocks " << lowest << ".." << highest
                         << " m; rover at x = " << sim.truth().X_WR.translation().x()
                         << ", wheels on rocks for " << wheel_on_rock_steps
                         << " wheel-steps, max suspension " << max_suspension << " m");
  CHECK(sim.truth().X_WR.translation().x() > 36.0);  // it drove over all of them
  CHECK(wheel_on_rock_steps > 100);                  // on them, not around them
  CHECK(max_suspension > 0.6 * step - 0.05);         // the suspension took the steps
  CHECK(sim.safety().events().empty());
}

TEST_CASE(
    "A slope steeper than the tilt limit makes the rover slide, stall or tip, with a hazard") {
  const RoverModel model;
  const TerrainModel t = PlaneTerrain(24, 12, 35.0);
  RoverSim sim(t, model, Params(), {10.0, 6.0, 0.0});
  sim.SetCommand({0.5, 0.0});
  REQUIRE(sim.StepTo(10.0) == StepStatus::kOk);
  const double progress = sim.truth().X_WR.translation().x() - 10.0;
  MESSAGE("progress up a 35 deg slope in 10 s: " << progress << " m");
  CHECK(progress < 2.0);  // 5 m if it climbed
  CHECK(sim.safety().Count(HazardKind::kTipOver) >= 1);
}

TEST_CASE("A 10 degree slope is climbed, with positive wheel slip") {
  const RoverModel model;
  const TerrainModel t = PlaneTerrain(24, 12, 10.0);
  RoverSim sim(t, model, Params(), {4.0, 6.0, 0.0});
  sim.StepTo(0.5);
  sim.SetCommand({0.5, 0.0});
  sim.StepTo(3.0);
  double slip_sum = 0.0;
  int n = 0;
  const double x0 = sim.truth().X_WR.translation().x();
  while (sim.time_s() < 13.0) {
    REQUIRE(sim.Step() == StepStatus::kOk);
    for (const auto& w : sim.truth().wheels) slip_sum += w.slip, ++n;
  }
  const double climbed = sim.truth().X_WR.translation().x() - x0;
  const double slip = slip_sum / n;
  MESSAGE("10 deg slope: climbed " << climbed << " m in 10 s, mean slip " << slip);
  CHECK(climbed > 4.0);
  CHECK(slip > 0.005);
  CHECK(slip < 0.3);
  CHECK(sim.safety().events().empty());
}

TEST_CASE("A 0.1 m/s command climbs 18 degrees of loose soil; a proportional-only servo stalls") {
  // 1000 kg × 3.71 m/s² × (sin 18° + 0.12 cos 18°) = 1570 N, 105 N·m per wheel at r = 0.4 m:
  // more than the proportional servo's 400 × 0.25 rad/s = 100 N·m at a stalled wheel, within
  // the motor's 150 N·m and the soil's μ = 0.6
  TerrainModel t = PlaneTerrain(24, 12, 18.0);
  t.ground_class.assign(t.grid.num_cells(), 2);  // challenging: rolling resistance 0.12
  const auto climb = [&](double integral_time_s) {
    RoverModel model;
    model.drive.speed_integral_time_s = integral_time_s;
    RoverSim sim(t, model, Params(), {6.0, 6.0, 0.0});
    sim.StepTo(0.5);
    sim.SetCommand({0.1, 0.0});
    REQUIRE(sim.StepTo(5.0) == StepStatus::kOk);
    const double x0 = sim.truth().X_WR.translation().x();
    REQUIRE(sim.StepTo(25.0) == StepStatus::kOk);
    return sim.truth().X_WR.translation().x() - x0;
  };
  const double pi = climb(0.5), p_only = climb(0.0);
  MESSAGE("20 s at 0.1 m/s up 18 deg: PI servo " << pi << " m, proportional only " << p_only
                                                 << " m (2 m commanded)");
  // traction: the soil must give 0.42 / 0.6 = 70 % of μN, slip 0.7 × slip_at_peak 0.15 over
  // v_ref 0.25 m/s = 2.6 cm/s below the wheels' 0.1: 0.074 m/s, 1.48 m in 20 s
  CHECK(pi > 1.2);
  CHECK(pi < 1.8);
  CHECK(p_only < 0.5);
}

TEST_CASE("A rover stopped on a 20 degree slope holds, facing up it or across it; without the hold it creeps") {
  // the slip law alone is a damper: μN·(v/(slip_at_peak·v_ref)) balances m·g·sin θ only at
  // v = tan θ/μ · slip_at_peak · v_ref ≈ 2.3 cm/s down a 20° slope with the default soil
  const TerrainModel t = PlaneTerrain(24, 12, 20.0);
  const auto drift = [&](double yaw, double hold_deflection_m) {
    RoverModel model;
    model.soil.hold_deflection_m = hold_deflection_m;
    RoverSim sim(t, model, Params(), {12.0, 6.0, yaw});
    sim.SetCommand({0.0, 0.0});
    REQUIRE(sim.StepTo(3.0) == StepStatus::kOk);
    const Eigen::Vector3d p0 = sim.truth().X_WR.translation();
    REQUIRE(sim.StepTo(23.0) == StepStatus::kOk);
    return (sim.truth().X_WR.translation() - p0).norm();
  };
  const double up = drift(0.0, 0.01), across = drift(M_PI / 2, 0.01);
  const double up_off = drift(0.0, 0.0), across_off = drift(M_PI / 2, 0.0);
  MESSAGE("20 s on a 20 deg slope: facing up " << up << " m, across " << across
                                               << " m; without the hold " << up_off << " m, "
                                               << across_off << " m");
  CHECK(up < 0.02);
  CHECK(across < 0.02);
  CHECK(up_off > 0.2);
  CHECK(across_off > 0.2);
}

TEST_CASE("The same seed and commands give the same run bit for bit") {
  TerrainModel t = PlaneTerrain(20, 12);
  t.rocks.push_back(BoxRock(1, {9.0, 7.4, 0.0}, 0.3, 0.3, 0.15));
  auto run = [&](std::uint64_t seed) {
    RoverSimParams p = Params();
    p.seed = seed;
    RoverSim sim(t, RoverModel{}, p, {3.0, 6.0, 0.0});
    std::vector<double> trace;
    sim.SetCommand({1.0, 0.05});
    while (sim.time_s() < 6.0) {
      sim.Step();
      if (sim.world().step_count() % 12 == 0) {
        const auto& X = sim.truth().X_WR.matrix();
        trace.insert(trace.end(), X.data(), X.data() + 16);
        const auto& E = sim.estimate().X_WR.matrix();
        trace.insert(trace.end(), E.data(), E.data() + 16);
        for (const auto& w : sim.truth().wheels) trace.push_back(w.spin_radps);
      }
    }
    return trace;
  };
  const auto a = run(5), b = run(5), c = run(6);
  REQUIRE(a.size() == b.size());
  CHECK(std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
  CHECK(std::memcmp(a.data(), c.data(), a.size() * sizeof(double)) != 0);
}

TEST_CASE("A physics blow-up stops the run with a reason") {
  RoverModel model;
  // valid values, but c·dt/m ≫ 2 at 240 Hz (a 1 kg rover on 1e6 N·s/m dampers): the explicit
  // spring-damper force diverges within a few steps of touching the ground
  model.chassis.mass_kg = 1.0;
  model.suspension.damping_nspm = 1e6;
  model.suspension.max_force_n = 1e7;
  const TerrainModel t = PlaneTerrain(12, 12);
  RoverSim sim(t, model, Params(), {6.0, 6.0, 0.0});
  const StepStatus status = sim.StepTo(5.0);
  CHECK(status == StepStatus::kBlowUp);
  MESSAGE(sim.world().blowup_reason());
  CHECK(sim.world().blowup_reason().find("t = ") != std::string::npos);
  CHECK(sim.truth().X_WR.matrix().allFinite());
}

}  // namespace
}  // namespace rover::sim
