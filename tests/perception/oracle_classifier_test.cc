#include "perception/oracle_classifier.h"

#include <doctest/doctest.h>

#include <cmath>

namespace rover::perception {
namespace {

constexpr double kPi = std::numbers::pi;

// a 60 × 60 m grid at 0.1 m: level ground, class `c`, no rocks
nav::GridMap Scene(float c = 0.0f) {
  nav::GridMap g({0.0, 0.0}, 0.1, 600, 600);
  g.AddLayer(kGroundClassLayer, c);
  g.AddLayer(kElevationLayer, 0.0f);
  g.AddLayer(kRockCoverLayer, 0.0f);
  return g;
}

CameraView ViewAt(double x, double y, double yaw) {
  CameraView v;
  v.p_WC = {x, y};
  v.yaw_rad = yaw;
  return v;
}

TerrainAssessment Answer(const OracleClassification& o) {
  REQUIRE(Ok(o.result));
  return std::get<TerrainAssessment>(o.result);
}

TEST_CASE("The oracle gives the class of uniform ground with zero complexities") {
  const auto o = ClassifyOracle(Scene(1.0f), ViewAt(30, 30, 0.3));
  const auto a = Answer(o);
  CHECK(a.terrain == nav::TerrainClass::kRocky);
  CHECK(a.source == "oracle");
  CHECK(a.rock_complexity == doctest::Approx(0.0).epsilon(1e-12));
  CHECK(a.slope_complexity == doctest::Approx(0.0).epsilon(1e-12));
  CHECK(o.class_fraction[1] == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(o.cells > 1000);
}

TEST_CASE("The oracle sees the class the camera faces, not the one behind it") {
  nav::GridMap g = Scene(0.0f);
  // challenging ground east of x = 30
  for (int iy = 0; iy < g.size_y(); ++iy)
    for (int ix = 300; ix < g.size_x(); ++ix) g.at(kGroundClassLayer, {ix, iy}) = 2.0f;
  CHECK(Answer(ClassifyOracle(g, ViewAt(29, 30, 0.0))).terrain == nav::TerrainClass::kChallenging);
  CHECK(Answer(ClassifyOracle(g, ViewAt(31, 30, kPi))).terrain == nav::TerrainClass::kFlat);
}

TEST_CASE("The footprint starts where the lower image edge meets level ground and ends at range") {
  // near edge on level ground: h / tan(pitch + vfov/2)
  const CameraView v = ViewAt(10, 30, 0.0);
  const double near_m = v.height_m / std::tan(v.pitch_down_rad + 0.5 * v.vertical_fov_rad);
  CHECK(near_m == doctest::Approx(1.70).epsilon(0.01));
  nav::GridMap g = Scene(0.0f);
  // a rocky strip just before the near edge: unseen
  for (int iy = 0; iy < g.size_y(); ++iy)
    for (int ix = 0; ix < g.size_x(); ++ix) {
      const double dx = g.CenterOf({ix, iy}).x() - 10.0;
      if (dx > 0.0 && dx < near_m - 0.15) g.at(kGroundClassLayer, {ix, iy}) = 1.0f;
      if (dx > 25.5) g.at(kGroundClassLayer, {ix, iy}) = 2.0f;  // beyond max range: unseen
    }
  const auto o = ClassifyOracle(g, v);
  CHECK(o.class_fraction[0] == doctest::Approx(1.0).epsilon(1e-12));
  // the strip just beyond the near edge is seen
  for (int iy = 0; iy < g.size_y(); ++iy)
    for (int ix = 0; ix < g.size_x(); ++ix) {
      const double dx = g.CenterOf({ix, iy}).x() - 10.0;
      if (dx > near_m + 0.15 && dx < near_m + 0.6) g.at(kGroundClassLayer, {ix, iy}) = 1.0f;
    }
  CHECK(ClassifyOracle(g, v).class_fraction[1] > 0.05);
}

TEST_CASE("The footprint spans the horizontal field of view") {
  nav::GridMap g = Scene(0.0f);
  // rocky ground only outside a ±38° wedge around +x from (30, 30); a 60° pinhole pitched down
  // 20° sees ground bearings from 29° (at 25 m) to 37° (its lower corners)
  for (int iy = 0; iy < g.size_y(); ++iy)
    for (int ix = 0; ix < g.size_x(); ++ix) {
      const Eigen::Vector2d d = g.CenterOf({ix, iy}) - Eigen::Vector2d(30, 30);
      if (std::abs(std::atan2(d.y(), d.x())) > 38.0 * kPi / 180.0)
        g.at(kGroundClassLayer, {ix, iy}) = 1.0f;
    }
  CameraView narrow = ViewAt(30, 30, 0.0);
  narrow.horizontal_fov_rad = 60.0 * kPi / 180.0;
  CHECK(ClassifyOracle(g, narrow).class_fraction[1] == doctest::Approx(0.0).epsilon(1e-12));
  CameraView wide = narrow;
  wide.horizontal_fov_rad = 90.0 * kPi / 180.0;
  CHECK(ClassifyOracle(g, wide).class_fraction[1] > 0.1);
}

TEST_CASE("Slope complexity is the mean slope of a tilted plane over its saturation") {
  nav::GridMap g = Scene(2.0f);
  const double slope = 12.0 * kPi / 180.0;
  for (int iy = 0; iy < g.size_y(); ++iy)
    for (int ix = 0; ix < g.size_x(); ++ix)
      g.at(kElevationLayer, {ix, iy}) =
          static_cast<float>(std::tan(slope) * g.CenterOf({ix, iy}).y());
  const auto o = ClassifyOracle(g, ViewAt(30, 30, 0.5));
  CHECK(o.mean_slope_deg == doctest::Approx(12.0).epsilon(0.002));
  CHECK(Answer(o).slope_complexity == doctest::Approx(12.0 / 40.0).epsilon(0.002));
}

TEST_CASE("Rock complexity is the rock cover in view over its saturation") {
  nav::GridMap g = Scene(1.0f);
  for (auto& v : g.layer(kRockCoverLayer)) v = 0.05f;
  const auto o = ClassifyOracle(g, ViewAt(30, 30, 1.0));
  CHECK(o.rock_cover == doctest::Approx(0.05).epsilon(1e-5));
  CHECK(Answer(o).rock_complexity == doctest::Approx(0.5).epsilon(1e-5));
  for (auto& v : g.layer(kRockCoverLayer)) v = 0.5f;
  CHECK(Answer(ClassifyOracle(g, ViewAt(30, 30, 1.0))).rock_complexity == 1.0);
}

TEST_CASE("The oracle reports no data off the map and rejects a grid without its layers") {
  const auto off = ClassifyOracle(Scene(), ViewAt(-5, 30, 0.0));
  REQUIRE_FALSE(Ok(off.result));
  CHECK(std::get<ClassifierError>(off.result).status == ClassifierStatus::kNoData);
  nav::GridMap bare({0.0, 0.0}, 0.1, 10, 10);
  bare.AddLayer(kElevationLayer, 0.0f);
  CHECK_THROWS_WITH_AS(ClassifyOracle(bare, ViewAt(0.5, 0.5, 0.0)),
                       doctest::Contains("ground_class"), std::invalid_argument);
  CameraView bad = ViewAt(30, 30, 0.0);
  bad.height_m = -1.0;
  CHECK_THROWS_WITH_AS(ClassifyOracle(Scene(), bad), doctest::Contains("height_m"),
                       std::invalid_argument);
}

}  // namespace
}  // namespace rover::perception
