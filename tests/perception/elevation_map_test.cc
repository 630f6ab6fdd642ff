#include "perception/elevation_map.h"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <random>

#include "tests/perception/synthetic_scene.h"

namespace rover::perception {
namespace {

using testing::SampleGrid;
using testing::SyntheticTerrain;

constexpr float kNaNf = std::numeric_limits<float>::quiet_NaN();

ElevationMapParams SmallMap() {
  ElevationMapParams p;
  p.size_m = 4.0;
  p.resolution_m = 0.1;
  p.inpaint_passes = 0;
  return p;
}

TEST_CASE(
    "ElevationMap fuses two equal-variance measurements into their mean with half the variance") {
  ElevationMap map(SmallMap());
  const Eigen::Vector3d sensor(0.05, 0.05, 3.0);  // 2 m above both points
  map.UpdateWorld({Eigen::Vector3f(0.05f, 0.05f, 1.0f)}, sensor);
  map.UpdateWorld({Eigen::Vector3f(0.05f, 0.05f, 1.02f)}, Eigen::Vector3d(0.05, 0.05, 3.02));
  const double sigma = map.params().noise_base_m + map.params().noise_per_m * 2.0;
  REQUIRE(map.HeightAt({0.05, 0.05}).has_value());
  CHECK(*map.HeightAt({0.05, 0.05}) == doctest::Approx(1.01).epsilon(1e-5));
  CHECK(*map.VarianceAt({0.05, 0.05}) == doctest::Approx(0.5 * sigma * sigma).epsilon(1e-4));
}

TEST_CASE("ElevationMap weights a measurement by its range-dependent variance") {
  ElevationMap map(SmallMap());
  // near point: range 1 m; far point (same cell): range 11 m
  map.UpdateWorld({Eigen::Vector3f(0.05f, 0.05f, 0.0f)}, Eigen::Vector3d(0.05, 0.05, 1.0));
  map.UpdateWorld({Eigen::Vector3f(0.05f, 0.05f, 0.02f)}, Eigen::Vector3d(0.05, 0.05, 11.02));
  const double s1 = 0.01 + 0.002 * 1.0, s2 = 0.01 + 0.002 * 11.0;
  const double v1 = s1 * s1, v2 = s2 * s2;
  const double expected = (0.0 * v2 + 0.02 * v1) / (v1 + v2);
  CHECK(*map.HeightAt({0.05, 0.05}) == doctest::Approx(expected).epsilon(1e-4));
  CHECK(*map.VarianceAt({0.05, 0.05}) == doctest::Approx(v1 * v2 / (v1 + v2)).epsilon(1e-3));
}

TEST_CASE(
    "ElevationMap resets a cell to a much higher surface and only inflates it for a lower one") {
  ElevationMap map(SmallMap());
  const Eigen::Vector3d sensor(0.05, 0.05, 2.0);
  map.UpdateWorld({Eigen::Vector3f(0.05f, 0.05f, 0.0f)}, sensor);
  const float v0 = *map.VarianceAt({0.05, 0.05});
  auto stats = map.UpdateWorld({Eigen::Vector3f(0.05f, 0.05f, -0.5f)}, sensor);
  CHECK(stats.points_lower == 1);
  CHECK(*map.HeightAt({0.05, 0.05}) == doctest::Approx(0.0));
  CHECK(*map.VarianceAt({0.05, 0.05}) == doctest::Approx(v0 + map.params().outlier_variance_m2));
  stats = map.UpdateWorld({Eigen::Vector3f(0.05f, 0.05f, 0.4f)}, sensor);
  CHECK(stats.cells_reset == 1);
  CHECK(*map.HeightAt({0.05, 0.05}) == doctest::Approx(0.4));
}

TEST_CASE(
    "ElevationMap keeps every overlapping cell across shifts and forgets the cells that left") {
  ElevationMapParams params = SmallMap();
  ElevationMap map(params);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  // reference: a brute-force dictionary of world cells that the window currently holds
  std::map<std::pair<long, long>, float> reference;
  Eigen::Vector2d center(0.0, 0.0);
  for (int step = 0; step < 12; ++step) {
    // fill the window with a known height per world cell
    std::vector<Eigen::Vector3f> points;
    const Eigen::Vector2d o = map.origin_W();
    for (int iy = 0; iy < map.cells(); iy += 2) {
      for (int ix = 0; ix < map.cells(); ix += 3) {
        const double x = o.x() + (ix + 0.5) * 0.1, y = o.y() + (iy + 0.5) * 0.1;
        const long gx = std::lround(std::floor(x / 0.1)), gy = std::lround(std::floor(y / 0.1));
        if (reference.count({gx, gy})) continue;
        const float z = static_cast<float>(0.01 * (gx % 17) + 0.02 * (gy % 13));
        points.emplace_back(float(x), float(y), z);
        reference[{gx, gy}] = z;
      }
    }
    map.UpdateWorld(points, Eigen::Vector3d(center.x(), center.y(), 10.0));
    // move by a random, sometimes large, shift
    center += Eigen::Vector2d(u(rng), u(rng)) * (step % 3 == 2 ? 1.0 : 0.25);
    map.MoveTo(center);
    const Eigen::Vector2d lo = map.origin_W();
    const long gx0 = std::lround(lo.x() / 0.1), gy0 = std::lround(lo.y() / 0.1);
    for (auto it = reference.begin(); it != reference.end();) {
      const auto [gx, gy] = it->first;
      const bool inside =
          gx >= gx0 && gy >= gy0 && gx < gx0 + map.cells() && gy < gy0 + map.cells();
      it = inside ? std::next(it) : reference.erase(it);
    }
    // every remembered cell is intact, every other cell is empty
    const nav::GridMap grid = map.ToGridMap();
    int known = 0;
    for (int iy = 0; iy < grid.size_y(); ++iy) {
      for (int ix = 0; ix < grid.size_x(); ++ix) {
        const auto key = std::make_pair(gx0 + ix, gy0 + iy);
        const float h = grid.at("elevation_m", {ix, iy});
        const auto it = reference.find(key);
        if (it == reference.end()) {
          CHECK(std::isnan(h));
        } else {
          ++known;
          CHECK(h == doctest::Approx(it->second));
          CHECK(*map.HeightAt(grid.CenterOf({ix, iy})) == doctest::Approx(it->second));
        }
      }
    }
    CHECK(known == static_cast<int>(reference.size()));
  }
}

TEST_CASE("ElevationMap centres its window on the rover") {
  ElevationMap map(SmallMap());
  map.MoveTo({12.34, -5.67});
  CHECK((map.center_W() - Eigen::Vector2d(12.34, -5.67)).cwiseAbs().maxCoeff() <= 0.05 + 1e-9);
  const nav::GridMap grid = map.ToGridMap();
  CHECK(grid.Contains({12.34, -5.67}));
  CHECK(grid.size_x() == 40);
  CHECK(grid.origin_W().x() == doctest::Approx(12.3 - 2.0));
}

TEST_CASE("ElevationMap inpaints a small hole and leaves a large one empty") {
  ElevationMapParams params = SmallMap();
  params.inpaint_passes = 2;
  ElevationMap map(params);
  SyntheticTerrain flat;
  flat.z0 = 0.3;
  std::vector<Eigen::Vector3f> points;
  for (const auto& p : SampleGrid(flat, {-1.95, -1.95}, {1.95, 1.95}, 0.1)) {
    const bool small_hole = std::abs(p.x() - 0.5f) < 0.1f && std::abs(p.y() - 0.5f) < 0.1f;  // 2×2
    const bool large_hole = p.x() < -0.5f && p.y() < -0.5f && p.x() > -1.5f && p.y() > -1.5f;
    if (!small_hole && !large_hole) points.push_back(p);
  }
  map.UpdateWorld(points, {0.0, 0.0, 2.0});
  const nav::GridMap grid = map.ToGridMap();
  const auto cell_small = *grid.CellOf({0.45, 0.45});
  CHECK(grid.at("elevation_m", cell_small) == doctest::Approx(0.3));
  CHECK(grid.at("inpainted", cell_small) == 1.0f);
  CHECK(std::isnan(grid.at("elevation_m", *grid.CellOf({-1.0, -1.0}))));
  CHECK(grid.at("inpainted", *grid.CellOf({1.5, 1.5})) == 0.0f);
  // inpainting happens in the copy only: the fused state still has the hole
  CHECK_FALSE(map.HeightAt({0.45, 0.45}).has_value());
}

TEST_CASE("ElevationMap counts NaN points, empty clouds and bad poses without changing the map") {
  ElevationMap map(SmallMap());
  auto stats = map.Update({}, Eigen::Isometry3d::Identity());
  CHECK(stats.points_in == 0);
  stats = map.UpdateWorld({Eigen::Vector3f(kNaNf, 0.0f, 0.0f), Eigen::Vector3f(0.1f, 0.1f, 0.0f),
                           Eigen::Vector3f(50.0f, 0.0f, 0.0f), Eigen::Vector3f(0.1f, 0.1f, 1.9f)},
                          {0.0, 0.0, 2.0});
  CHECK(stats.points_invalid == 1);
  CHECK(stats.points_fused == 1);
  CHECK(stats.points_out_of_range == 2);  // 50 m away and 0.14 m from the sensor
  Eigen::Isometry3d bad = Eigen::Isometry3d::Identity();
  bad.translation().x() = std::numeric_limits<double>::quiet_NaN();
  stats = map.Update({Eigen::Vector3f(1.0f, 0.0f, -1.0f)}, bad);
  CHECK(stats.points_invalid == 1);
  map.MoveTo({std::numeric_limits<double>::quiet_NaN(), 0.0});
  CHECK(map.HeightAt({0.15, 0.15}).has_value());
  CHECK_FALSE(map.HeightAt({100.0, 0.0}).has_value());
  CHECK_FALSE(map.HeightAt({kNaNf, 0.0}).has_value());
  stats = map.UpdateWorld({Eigen::Vector3f(3.0f, 0.0f, 0.0f)}, {3.0, 0.0, 2.0});
  CHECK(stats.points_off_map == 1);
}

TEST_CASE("ElevationMapParams rejects bad values naming the field") {
  ElevationMapParams p;
  p.resolution_m = 0.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("resolution_m"), std::invalid_argument);
  p = {};
  p.min_range_m = 20.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("min_range_m"), std::invalid_argument);
  p = {};
  p.inpaint_min_neighbors = 9;
  CHECK_THROWS_WITH_AS(ElevationMap{p}, doctest::Contains("inpaint_min_neighbors"),
                       std::invalid_argument);
}

}  // namespace
}  // namespace rover::perception
