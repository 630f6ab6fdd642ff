#include "perception/geometric_classifier.h"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>

#include "perception/elevation_map.h"
#include "tests/perception/synthetic_scene.h"

namespace rover::perception {
namespace {

using testing::SyntheticTerrain;

constexpr double kDeg = std::numbers::pi / 180.0;

nav::GridMap MapOf(const SyntheticTerrain& terrain) {
  ElevationMapParams params;
  params.max_range_m = 100.0;
  ElevationMap map(params);
  std::vector<Eigen::Vector3f> points;
  const Eigen::Vector2d o = map.origin_W();
  for (int iy = 0; iy < map.cells(); ++iy)
    for (int ix = 0; ix < map.cells(); ++ix) {
      const double x = o.x() + (ix + 0.5) * 0.1, y = o.y() + (iy + 0.5) * 0.1;
      points.emplace_back(float(x), float(y), float(terrain.Height(x, y)));
    }
  map.UpdateWorld(points, {0.0, 0.0, terrain.Ground(0, 0) + 2.0});
  return map.ToGridMap();
}

TEST_CASE("The geometric classifier calls a level plane flat with no rock cells and no slope") {
  SyntheticTerrain flat;
  const auto c = ClassifyGeometric(MapOf(flat), {0.0, 0.0}, {});
  REQUIRE(Ok(c.result));
  const auto& a = std::get<TerrainAssessment>(c.result);
  CHECK(a.terrain == nav::TerrainClass::kFlat);
  CHECK(a.source == "geometric");
  CHECK(c.metrics.rock_cells == 0);
  CHECK(c.metrics.mean_slope_deg == doctest::Approx(0.0).epsilon(1e-3));
  // a circle of radius 5 m at 0.1 m holds about pi·50² cells
  CHECK(c.metrics.region_cells == doctest::Approx(std::numbers::pi * 2500).epsilon(0.01));
  CHECK(c.metrics.known_cells == c.metrics.region_cells);
}

TEST_CASE(
    "The geometric classifier measures a 20 degree plane as challenging with zero slope variance") {
  SyntheticTerrain plane;
  plane.gx = std::tan(20.0 * kDeg) * std::cos(0.3);
  plane.gy = std::tan(20.0 * kDeg) * std::sin(0.3);
  GeometricClassifierParams params;
  params.rock_std_threshold_m = 0.1;  // the paper's std-dev is not detrended: keep the plane out
  const auto c = ClassifyGeometric(MapOf(plane), {0.0, 0.0}, params);
  REQUIRE(Ok(c.result));
  CHECK(std::get<TerrainAssessment>(c.result).terrain == nav::TerrainClass::kChallenging);
  CHECK(c.metrics.mean_slope_deg == doctest::Approx(20.0).epsilon(0.01));
  CHECK(c.metrics.slope_variance_deg2 < 0.01);
  CHECK(std::get<TerrainAssessment>(c.result).slope_complexity ==
        doctest::Approx(20.0 / params.slope_saturation_deg).epsilon(0.02));
}

TEST_CASE("The rock grid number equals a brute-force count of high-spread cells around boxes") {
  SyntheticTerrain rocky;
  for (int k = 0; k < 6; ++k)
    rocky.boxes.push_back({{-3.0 + 1.3 * k, 0.8 * std::sin(k)}, 0.3, 0.25, 0.4});
  const nav::GridMap map = MapOf(rocky);
  GeometricClassifierParams params;
  const auto c = ClassifyGeometric(map, {0.0, 0.0}, params);
  REQUIRE(Ok(c.result));
  // brute force: the std-dev of the 3×3 window (std_window_m 0.3 at 0.1 m) per cell in the circle
  const auto& h = map.layer("elevation_m");
  int expected = 0;
  for (int iy = 1; iy < map.size_y() - 1; ++iy) {
    for (int ix = 1; ix < map.size_x() - 1; ++ix) {
      if (map.CenterOf({ix, iy}).norm() > params.region_radius_m) continue;
      double s = 0, s2 = 0;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const double z = h[map.Index(ix + dx, iy + dy)];
          s += z, s2 += z * z;
        }
      const double sd = std::sqrt(std::max(0.0, s2 / 9 - (s / 9) * (s / 9)));
      if (sd > params.rock_std_threshold_m) ++expected;
    }
  }
  CHECK(expected > 100);
  CHECK(c.metrics.rock_cells == expected);
  CHECK(std::get<TerrainAssessment>(c.result).terrain == nav::TerrainClass::kRocky);
  CHECK(c.metrics.slope_variance_deg2 > 1.0);
}

TEST_CASE("The geometric classifier reports no data off the map, at NaN and on an empty map") {
  SyntheticTerrain flat;
  const nav::GridMap map = MapOf(flat);
  const auto off = ClassifyGeometric(map, {100.0, 0.0}, {});
  REQUIRE_FALSE(Ok(off.result));
  CHECK(std::get<ClassifierError>(off.result).status == ClassifierStatus::kNoData);
  CHECK_FALSE(Ok(ClassifyGeometric(map, {std::nan(""), 0.0}, {}).result));
  nav::GridMap empty(map.origin_W(), 0.1, map.size_x(), map.size_y());
  empty.AddLayer("elevation_m");
  const auto none = ClassifyGeometric(empty, {0.0, 0.0}, {});
  REQUIRE_FALSE(Ok(none.result));
  CHECK(std::get<ClassifierError>(none.result).reason.find("0 of") != std::string::npos);
  CHECK(none.metrics.known_cells == 0);
}

TEST_CASE("The geometric decision rule follows its thresholds") {
  GeometricClassifierParams p;
  p.rocky_rock_cells = 100;
  p.challenging_slope_deg = 15;
  p.challenging_slope_variance_deg2 = 250;
  p.challenging_min_slope_deg = 8;
  GeometricMetrics m;
  m.rock_cells = 99;
  CHECK(AssessGeometricMetrics(m, p).terrain == nav::TerrainClass::kFlat);
  m.rock_cells = 100;
  CHECK(AssessGeometricMetrics(m, p).terrain == nav::TerrainClass::kRocky);
  m.slope_variance_deg2 = 300;
  m.mean_slope_deg = 7;
  CHECK(AssessGeometricMetrics(m, p).terrain == nav::TerrainClass::kRocky);
  m.mean_slope_deg = 9;
  CHECK(AssessGeometricMetrics(m, p).terrain == nav::TerrainClass::kChallenging);
  m.slope_variance_deg2 = 0;
  m.mean_slope_deg = 15;
  CHECK(AssessGeometricMetrics(m, p).terrain == nav::TerrainClass::kChallenging);
  p.region_radius_m = -1;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("region_radius_m"), std::invalid_argument);
}

}  // namespace
}  // namespace rover::perception
