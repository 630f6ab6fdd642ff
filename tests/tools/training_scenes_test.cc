#include "tools/training_scenes.h"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "perception/oracle_classifier.h"
#include "sim/rover_model.h"
#include "sim/terrain/terrain_generator.h"
#include "tools/classifier_setup.h"

namespace rover::tools {
namespace {

GroupSpec Group(const std::string& name, sim::GroundClass c, double relief_m, double rocks) {
  GroupSpec g;
  g.name = name;
  g.ground_class = c;
  g.height_variation_m = {relief_m, relief_m};
  g.rock_coverage = {rocks, rocks};
  g.rock_max_diameter_m = {0.5, 0.5};
  return g;
}

// a small, coarse spec: two groups, one transition from the first into the second
TrainingSpec SmallSpec() {
  TrainingSpec spec;
  spec.name = "test";
  spec.train_scenes = 5;
  spec.train_transition_scenes = 3;
  spec.eval_scenes = 2;
  spec.poses_per_scene = 6;
  spec.scene_size_m = 40.0;
  spec.resolution_m = 0.5;
  spec.pose_margin_m = 5.0;
  spec.transition_view_m = {-4.0, 20.0};
  spec.transition_yaw_rad = 0.5;
  spec.groups = {Group("plain", sim::GroundClass::kFlat, 0.2, 0.0),
                 Group("hills", sim::GroundClass::kChallenging, 6.0, 0.0)};
  TransitionSpec t;
  t.name = "plain-to-hills";
  t.near = {"plain"};
  t.far = {"hills"};
  spec.transitions = {t};
  spec.Validate();
  return spec;
}

TEST_CASE(
    "A transition scene has the near group's class before its boundary and the far's beyond") {
  const TrainingSpec spec = SmallSpec();
  const TrainingScene ts = TrainingSceneAt(spec, 700, spec.train_scenes, spec.train_scenes);
  CHECK(ts.group == "plain-to-hills");
  // boundary after the margin and the farthest view; far ground past it and past the camera range
  CHECK(ts.boundary_x_m == doctest::Approx(25.0));
  CHECK(ts.scene.size_x_m == doctest::Approx(25.0 + 4.0 + 24.0));
  const sim::TerrainModel terrain = sim::GenerateTerrain(ts.scene);
  for (double y : {2.0, 20.0, 38.0}) {
    CHECK(terrain.ClassAt({ts.boundary_x_m - 0.5, y}) == sim::GroundClass::kFlat);
    CHECK(terrain.ClassAt({5.0, y}) == sim::GroundClass::kFlat);
    CHECK(terrain.ClassAt({ts.boundary_x_m + 0.5, y}) == sim::GroundClass::kChallenging);
    CHECK(terrain.ClassAt({ts.scene.size_x_m - 1.0, y}) == sim::GroundClass::kChallenging);
  }
  // the far group's relief (6 m) rises beyond the boundary, the near's (0.2 m) stays flat
  const auto range_at = [&](double x0, double x1) {
    double lo = 1e9, hi = -1e9;
    for (double x = x0; x <= x1; x += 0.5)
      for (double y = 5.0; y <= 35.0; y += 0.5) {
        const double h = terrain.HeightAt({x, y});
        lo = std::min(lo, h), hi = std::max(hi, h);
      }
    return hi - lo;
  };
  CHECK(range_at(0.0, ts.boundary_x_m - 8.0) < 0.5);
  CHECK(range_at(ts.boundary_x_m + 8.0, ts.scene.size_x_m) > 3.0);
}

TEST_CASE("Transition views stand before the boundary, within the view range, facing across it") {
  const TrainingSpec spec = SmallSpec();
  for (int j = 0; j < spec.train_transition_scenes; ++j) {
    const TrainingScene ts = TrainingSceneAt(spec, 700, spec.train_scenes + j, spec.train_scenes);
    REQUIRE(ts.views.size() == 6);
    for (const auto& v : ts.views) {
      const double before = ts.boundary_x_m - v.pose.x_m;
      CHECK(before >= -4.0);
      CHECK(before <= 20.0);
      CHECK(std::abs(v.pose.yaw_rad) <= 0.5);
      CHECK(v.pose.y_m >= 10.0);
      CHECK(v.pose.y_m <= 30.0);
    }
  }
}

TEST_CASE("The oracle labels a transition view by the ground that fills it") {
  const TrainingSpec spec = SmallSpec();
  const TrainingScene ts = TrainingSceneAt(spec, 700, spec.train_scenes, spec.train_scenes);
  const sim::TerrainModel terrain = sim::GenerateTerrain(ts.scene);
  const nav::GridMap truth = OracleGrid(terrain);
  const auto label_at = [&](double before_m) {
    const NavCamera cam =
        NavCameraAt(terrain, sim::RoverModel{}, ts.boundary_x_m - before_m, 20.0, 0.0);
    const auto r = perception::ClassifyOracle(truth, cam.view, spec.oracle);
    REQUIRE(perception::Ok(r.result));
    return std::get<perception::TerrainAssessment>(r.result).terrain;
  };
  // 20 m before it the hills are only the far part of the picture; 2 m past it they fill it
  CHECK(label_at(20.0) == nav::TerrainClass::kFlat);
  CHECK(label_at(-2.0) == nav::TerrainClass::kChallenging);
}

TEST_CASE("Adding transitions to a spec leaves its group scenes and their poses as they were") {
  TrainingSpec with = SmallSpec();
  TrainingSpec without = with;
  without.transitions.clear();
  without.train_transition_scenes = 0;
  without.Validate();
  for (int k = 0; k < with.train_scenes; ++k) {
    const TrainingScene a = TrainingSceneAt(with, 700, k, with.train_scenes);
    const TrainingScene b = TrainingSceneAt(without, 700, k, without.train_scenes);
    CHECK(a.scene.name == b.scene.name);
    CHECK(a.scene.zones.empty());
    CHECK(a.scene.terrain.height_variation_m == b.scene.terrain.height_variation_m);
    REQUIRE(a.views.size() == b.views.size());
    for (std::size_t i = 0; i < a.views.size(); ++i) {
      CHECK(a.views[i].pose.x_m == b.views[i].pose.x_m);
      CHECK(a.views[i].pose.yaw_rad == b.views[i].pose.yaw_rad);
    }
  }
}

TEST_CASE("A transition naming no known group, or seeds that overlap, is refused with the field") {
  TrainingSpec spec = SmallSpec();
  spec.transitions[0].far = {"mountains"};
  try {
    spec.Validate();
    FAIL("no error");
  } catch (const std::invalid_argument& e) {
    CHECK(std::string(e.what()).find("transitions[0].far") != std::string::npos);
    CHECK(std::string(e.what()).find("mountains") != std::string::npos);
  }
  spec = SmallSpec();
  spec.transitions.clear();
  CHECK_THROWS_WITH_AS(spec.Validate(), doctest::Contains("transitions"), std::invalid_argument);
  spec = SmallSpec();
  spec.eval_seed = spec.train_seed + spec.train_scenes + 1;  // inside the transition scenes'
  CHECK_THROWS_WITH_AS(spec.Validate(), doctest::Contains("eval_seed"), std::invalid_argument);
  spec = SmallSpec();
  spec.transition_view_m = {10.0, 5.0};
  CHECK_THROWS_WITH_AS(spec.Validate(), doctest::Contains("transition_view_m"),
                       std::invalid_argument);
}

}  // namespace
}  // namespace rover::tools
