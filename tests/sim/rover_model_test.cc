#include "sim/rover_model.h"

#include <doctest/doctest.h>

#include <string>

#include "nav/io/json_archive.h"

namespace rover::sim {
namespace {

TEST_CASE("The default rover model is valid and fits the paper's 3.3 x 3.2 x 1.85 m envelope") {
  const RoverModel m;
  CHECK_NOTHROW(m.Validate());
  CHECK(m.chassis.overall_length_m == doctest::Approx(3.3));
  CHECK(m.chassis.overall_width_m == doctest::Approx(3.2));
  CHECK(m.chassis.overall_height_m == doctest::Approx(1.85));
  // wheels inside the envelope
  CHECK(m.wheels.wheelbase_m + 2 * m.wheels.radius_m <= m.chassis.overall_length_m + 1e-9);
  CHECK(m.wheels.track_m + m.wheels.width_m <= m.chassis.overall_width_m + 1e-9);
  CHECK(m.camera.mount.p_R_m.z() <= m.chassis.overall_height_m + 1e-9);
  // the hub positions: front-left is ahead and to the left
  CHECK(m.WheelHub_R(0).x() > 0);
  CHECK(m.WheelHub_R(0).y() > 0);
  CHECK(m.WheelHub_R(5).x() < 0);
  CHECK(m.WheelHub_R(5).y() < 0);
}

TEST_CASE("assets/rovers/default.json holds exactly the documented defaults") {
  const RoverModel loaded = nav::io::LoadJsonFile<RoverModel>(std::string(ROVER_SOURCE_DIR) +
                                                              "/assets/rovers/default.json");
  CHECK(nav::io::ToJson(loaded) == nav::io::ToJson(RoverModel{}));
}

TEST_CASE("A bad rover field is rejected with its full name and the allowed range") {
  RoverModel m;
  SUBCASE("negative wheel radius") {
    m.wheels.radius_m = -1.0;
    CHECK_THROWS_WITH_AS(m.Validate(), doctest::Contains("wheels.radius_m: must be in"),
                         std::invalid_argument);
  }
  SUBCASE("a step the wheel cannot climb") {
    m.suspension.max_step_m = 0.5;
    CHECK_THROWS_WITH_AS(m.Validate(), doctest::Contains("suspension.max_step_m"),
                         std::invalid_argument);
  }
  SUBCASE("lidar with no beams") {
    m.lidar.beams = 0;
    CHECK_THROWS_WITH_AS(m.Validate(), doctest::Contains("lidar.beams"), std::invalid_argument);
  }
  SUBCASE("depth camera range inverted") {
    m.depth_camera.max_range_m = 0.1;
    CHECK_THROWS_WITH_AS(m.Validate(), doctest::Contains("depth_camera.max_range_m"),
                         std::invalid_argument);
  }
  SUBCASE("duplicate mode label") {
    m.power.mode_loads.push_back({"safe", 1.0, 1.0});
    CHECK_THROWS_WITH_AS(m.Validate(), doctest::Contains("power.mode_loads[3].label"),
                         std::invalid_argument);
  }
  SUBCASE("a body wider than the space between the wheels") {
    m.chassis.body_width_m = 2.9;
    CHECK_THROWS_WITH_AS(m.Validate(), doctest::Contains("chassis.body_width_m"),
                         std::invalid_argument);
  }
}

TEST_CASE("A rover JSON with an unknown key or a wrong type names the field") {
  CHECK_THROWS_WITH_AS(
      nav::io::FromJson<RoverModel>(nlohmann::json::parse(R"({"wheels": {"radius": 0.3}})")),
      doctest::Contains("wheels.radius: unknown key"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(
      nav::io::FromJson<RoverModel>(nlohmann::json::parse(R"({"lidar": {"beams": "many"}})")),
      doctest::Contains("lidar.beams: expected an integer"), std::invalid_argument);
}

TEST_CASE("A sensor mount pitched down turns its boresight below the horizon") {
  MountParams mount{{1.0, 0.0, 2.0}, 0.0, 30.0};
  const Eigen::Isometry3d X = mount.Transform();
  const Eigen::Vector3d boresight = X.linear() * Eigen::Vector3d::UnitX();
  CHECK(boresight.z() == doctest::Approx(-0.5));
  CHECK(boresight.x() == doctest::Approx(std::sqrt(3.0) / 2));
  CHECK((X.translation() - Eigen::Vector3d(1, 0, 2)).norm() < 1e-12);
}

}  // namespace
}  // namespace rover::sim
