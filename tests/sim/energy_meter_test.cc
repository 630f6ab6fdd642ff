#include "sim/energy_meter.h"

#include <doctest/doctest.h>

#include "sim/rover_sim.h"
#include "tests/sim/sim_fixtures.h"

namespace rover::sim {
namespace {

using testing::PlaneTerrain;

TEST_CASE("Standing still, the meter integrates the base and mode loads exactly") {
  const RoverModel model;
  const TerrainModel t = PlaneTerrain(12, 12);
  RoverSimParams p;
  p.initial_mode = "safe";
  RoverSim sim(t, model, p, {6, 6, 0});
  REQUIRE(sim.StepTo(36.0) == StepStatus::kOk);
  const double loads_w = model.power.avionics_base_w + 20.0 + 15.0;
  // 36 s of 75 W = 0.75 Wh; the wheels hold the rover with almost no torque on the flat
  CHECK(sim.energy().total_wh() == doctest::Approx(loads_w * 36.0 / 3600.0).epsilon(0.01));
  CHECK(sim.energy().wheels_wh() < 0.005);
  CHECK(sim.energy().by_mode_wh().at("safe") == doctest::Approx(sim.energy().total_wh()));
}

TEST_CASE(
    "Climbing 10 degrees costs m g v sin(10 deg) / efficiency more wheel power than the flat") {
  const RoverModel model;
  auto wheel_power = [&](double slope_deg) {
    const TerrainModel t = PlaneTerrain(24, 12, slope_deg);
    RoverSim sim(t, model, RoverSimParams{}, {4, 6, 0});
    sim.SetCommand({0.5, 0.0});
    sim.StepTo(5.0);
    double sum = 0;
    int n = 0;
    while (sim.time_s() < 12.0) {
      REQUIRE(sim.Step() == StepStatus::kOk);
      sum += sim.power().wheels_w;
      ++n;
    }
    return sum / n;
  };
  const double flat = wheel_power(0.0), slope = wheel_power(10.0);
  const double expected = model.chassis.mass_kg * 3.71 * 0.5 * std::sin(10.0 * M_PI / 180.0) /
                          model.drive.motor_efficiency;
  MESSAGE("wheel power: flat " << flat << " W, 10 deg " << slope << " W, difference expected ~"
                               << expected << " W (+ slip and copper losses)");
  CHECK(flat > 0.0);
  CHECK(slope - flat == doctest::Approx(expected).epsilon(0.25));
}

TEST_CASE("Energy is split by the mode label the caller sets, and an unknown label is an error") {
  const RoverModel model;
  const TerrainModel t = PlaneTerrain(12, 12);
  RoverSim sim(t, model, RoverSimParams{}, {6, 6, 0});
  sim.StepTo(10.0);
  sim.SetMode("conservative");
  sim.StepTo(20.0);
  const auto& by = sim.energy().by_mode_wh();
  REQUIRE(by.size() == 2);
  CHECK(by.at("efficient") == doctest::Approx((40.0 + 10.0) * 10.0 / 3600.0).epsilon(0.02));
  CHECK(by.at("conservative") == doctest::Approx((40.0 + 55.0) * 10.0 / 3600.0).epsilon(0.02));
  CHECK_THROWS_WITH_AS(sim.SetMode("turbo"), doctest::Contains("unknown label \"turbo\""),
                       std::invalid_argument);
}

}  // namespace
}  // namespace rover::sim
