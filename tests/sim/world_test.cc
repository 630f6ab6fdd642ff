#include "sim/world.h"

#include <doctest/doctest.h>

#include <cmath>
#include <cstdio>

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
    REQUIRE(sim.Step() == StepStatus::kOk);
    lo = std::min(lo, sim.truth().forward_speed_mps());
    hi = std::max(hi, sim.truth().forward_speed_mps());
  }
  MESSAGE("speed held in [" << lo << ", " << hi << "] m/s");
  CHECK(lo > 0.5 * 0.97);
  CHECK(hi < 0.5 * 1.03);
  CHECK(std::abs(sim.truth().X_WR.translation().y() - 6.0) < 0.05);
  CHECK(sim.safety().events().empty());
}

}  // namespace
}  // namespace rover::sim
