#include "sim/terrain/terrain_stats.h"

#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>

namespace rover::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

// a flat terrain of sx × sy metres at `res`, no zones
TerrainModel FlatTerrain(double sx, double sy, double res) {
  TerrainModel t;
  t.spec.name = "test";
  t.spec.size_x_m = sx;
  t.spec.size_y_m = sy;
  t.spec.resolution_m = res;
  t.grid.resolution_m = res;
  t.grid.size_x = static_cast<int>(std::lround(sx / res));
  t.grid.size_y = static_cast<int>(std::lround(sy / res));
  t.height_m.assign(t.grid.num_cells(), 0.0f);
  t.ground_class.assign(t.grid.num_cells(), 0);
  return t;
}

ZoneSpec Zone(const std::string& name, GroundClass c, Eigen::Vector2d lo, Eigen::Vector2d hi) {
  ZoneSpec z;
  z.name = name;
  z.ground_class = c;
  z.min_m = lo;
  z.max_m = hi;
  return z;
}

// a convex polygon rock: `n` vertices on a circle of `radius`
Rock PolygonRock(Eigen::Vector2d c, double radius, int n, double yaw, double phase = 0.0) {
  Rock r;
  r.center_W = {c.x(), c.y(), 0.0};
  r.diameter_m = 2 * radius;
  r.yaw_rad = yaw;
  for (int i = 0; i < n; ++i) {
    const double a = phase + 2 * kPi * i / n;
    r.footprint_R.emplace_back(radius * std::cos(a), radius * std::sin(a));
  }
  return r;
}

// brute force: is p inside the convex CCW polygon (boundary counts as inside)?
bool InsideConvex(const std::vector<Eigen::Vector2d>& poly, const Eigen::Vector2d& p) {
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Eigen::Vector2d a = poly[i], b = poly[(i + 1) % poly.size()];
    const double cross = (b - a).x() * (p - a).y() - (b - a).y() * (p - a).x();
    if (cross < -1e-12) return false;
  }
  return true;
}

}  // namespace

TEST_CASE("MeasureTerrain finds the slope and height range of a tilted plane exactly") {
  TerrainModel t = FlatTerrain(20.0, 10.0, 0.1);
  const double ax = std::tan(10 * kDeg), ay = std::tan(4 * kDeg);
  for (int iy = 0; iy < t.grid.size_y; ++iy)
    for (int ix = 0; ix < t.grid.size_x; ++ix) {
      const Eigen::Vector2d p = t.grid.CenterOf(ix, iy);
      t.height_m[t.grid.Index(ix, iy)] = static_cast<float>(ax * p.x() + ay * p.y());
    }
  const TerrainStats s = MeasureTerrain(t);
  const double slope_deg = std::atan(std::hypot(ax, ay)) / kDeg;
  CHECK(s.overall.slope.mean_deg == doctest::Approx(slope_deg).epsilon(1e-4));
  CHECK(s.overall.slope.p95_deg == doctest::Approx(slope_deg).epsilon(1e-3));
  CHECK(s.overall.slope.max_deg == doctest::Approx(slope_deg).epsilon(1e-4));
  const double lo = ax * 0.05 + ay * 0.05, hi = ax * 19.95 + ay * 9.95;
  CHECK(s.overall.height.min_m == doctest::Approx(lo).epsilon(1e-5));
  CHECK(s.overall.height.max_m == doctest::Approx(hi).epsilon(1e-5));
  CHECK(s.overall.height.range_m == doctest::Approx(hi - lo).epsilon(1e-5));
  CHECK(s.overall.cells == 200 * 100);
  CHECK(s.overall.area_m2 == doctest::Approx(200.0));
  CHECK_FALSE(s.overall.core_height.has_value());
  // no zones: the background is the whole scene
  CHECK(s.background.cells == s.overall.cells);
  CHECK(s.zones.empty());
}

TEST_CASE("MeasureTerrain's slope mean and 95th percentile match a brute-force sort") {
  TerrainModel t = FlatTerrain(12.0, 9.0, 0.1);
  std::mt19937_64 rng(21);
  std::normal_distribution<float> n(0.0f, 0.02f);
  for (auto& h : t.height_m) h = n(rng);
  const TerrainStats s = MeasureTerrain(t);
  // brute force: the same central differences, sorted
  std::vector<double> slopes;
  const int nx = t.grid.size_x, ny = t.grid.size_y;
  for (int iy = 0; iy < ny; ++iy)
    for (int ix = 0; ix < nx; ++ix) {
      const int xm = std::max(ix - 1, 0), xp = std::min(ix + 1, nx - 1);
      const int ym = std::max(iy - 1, 0), yp = std::min(iy + 1, ny - 1);
      const double gx =
          (t.height_m[t.grid.Index(xp, iy)] - t.height_m[t.grid.Index(xm, iy)]) / ((xp - xm) * 0.1);
      const double gy =
          (t.height_m[t.grid.Index(ix, yp)] - t.height_m[t.grid.Index(ix, ym)]) / ((yp - ym) * 0.1);
      slopes.push_back(std::atan(std::hypot(gx, gy)) / kDeg);
    }
  std::sort(slopes.begin(), slopes.end());
  double mean = 0.0;
  for (double v : slopes) mean += v / slopes.size();
  const double p95 = slopes[static_cast<std::size_t>(std::ceil(0.95 * slopes.size())) - 1];
  CHECK(s.overall.slope.mean_deg == doctest::Approx(mean).epsilon(1e-6));
  CHECK(std::abs(s.overall.slope.p95_deg - p95) <= 0.01);
  CHECK(s.overall.slope.max_deg == doctest::Approx(slopes.back()).epsilon(1e-6));
  CHECK(s.overall.slope.mean_deg > 5.0);  // the noise is rough enough to test something
}

TEST_CASE("ZoneMembership gives each cell to the last zone holding its centre") {
  TerrainModel t = FlatTerrain(20.0, 10.0, 0.5);
  t.spec.zones = {Zone("a", GroundClass::kFlat, {0, 0}, {10, 10}),
                  Zone("b", GroundClass::kRocky, {8, 0}, {14, 10})};
  const std::vector<int> m = ZoneMembership(t.spec, t.grid);
  CHECK(m[t.grid.Index(15, 3)] == 0);  // x = 7.75
  CHECK(m[t.grid.Index(16, 3)] == 1);  // x = 8.25: b wins
  CHECK(m[t.grid.Index(27, 3)] == 1);  // x = 13.75
  CHECK(m[t.grid.Index(28, 3)] == -1);
  const TerrainStats s = MeasureTerrain(t);
  REQUIRE(s.zones.size() == 2);
  CHECK(s.zones[0].cells == 16 * 20);
  CHECK(s.zones[1].cells == 12 * 20);
  CHECK(s.background.cells == 12 * 20);
  CHECK(s.zones[1].ground_class == "rocky");
  CHECK(s.zones[1].name == "b");
  CHECK(s.overall.ground_class == "mixed");
}

TEST_CASE("The core of a zone and of the background leave out the blend band") {
  TerrainModel t = FlatTerrain(20.0, 20.0, 0.5);
  t.spec.zone_blend_m = 2.0;  // band: 1 m each side of the border
  t.spec.zones = {Zone("a", GroundClass::kChallenging, {5, 5}, {15, 15})};
  // a 3 m step just inside the zone's border and a 2 m one just outside: only in the band
  for (int iy = 0; iy < t.grid.size_y; ++iy)
    for (int ix = 0; ix < t.grid.size_x; ++ix) {
      const Eigen::Vector2d p = t.grid.CenterOf(ix, iy);
      if (p.x() > 5.0 && p.x() < 5.9 && p.y() > 7 && p.y() < 12)
        t.height_m[t.grid.Index(ix, iy)] = 3;
      if (p.x() > 4.2 && p.x() < 5.0 && p.y() > 7 && p.y() < 12)
        t.height_m[t.grid.Index(ix, iy)] = 2;
    }
  const TerrainStats s = MeasureTerrain(t);
  REQUIRE(s.zones.size() == 1);
  // zone core: centres 6.25 … 13.75 on both axes
  CHECK(s.zones[0].core_cells == 16 * 16);
  REQUIRE(s.zones[0].core_height.has_value());
  CHECK(s.zones[0].core_height->range_m == doctest::Approx(0.0));
  CHECK(s.zones[0].height.range_m == doctest::Approx(3.0));
  // background core: 1600 − 400 (zone) − 160 (band along the sides) − 12 (corner cells within
  // 1 m of a corner: offsets (0.25, 0.25), (0.25, 0.75), (0.75, 0.25); (0.75, 0.75) is farther)
  CHECK(s.background.core_cells == 1600 - 400 - 160 - 12);
  REQUIRE(s.background.core_height.has_value());
  CHECK(s.background.core_height->range_m == doctest::Approx(0.0));
  CHECK(s.background.height.range_m == doctest::Approx(2.0));
}

TEST_CASE("A later zone's border cuts into an earlier zone's core") {
  TerrainModel t = FlatTerrain(30.0, 10.0, 0.5);
  t.spec.zone_blend_m = 2.0;
  t.spec.zones = {Zone("a", GroundClass::kFlat, {0, 0}, {30, 10}),
                  Zone("b", GroundClass::kRocky, {10, 0}, {20, 10})};
  const TerrainStats s = MeasureTerrain(t);
  // a: x in (1, 9) ∪ (21, 29), y in (1, 9): 16 + 16 columns × 16 rows
  CHECK(s.zones[0].core_cells == 32 * 16);
  CHECK(s.zones[1].core_cells == 16 * 16);
  CHECK(s.background.cells == 0);
  CHECK_FALSE(s.background.core_height.has_value());
}

TEST_CASE("RockFootprintMask marks exactly the cells whose centre is under a footprint") {
  const RasterGeometry grid{0.1, 100, 80};
  SUBCASE("an axis-aligned 1 m square covers 10 × 10 cells") {
    const Rock square = PolygonRock({5.0, 4.0}, std::sqrt(0.5), 4, 0.0, kPi / 4);
    const auto mask = RockFootprintMask({square}, grid);
    int cells = 0;
    for (auto v : mask) cells += v;
    CHECK(cells == 100);
    CHECK(mask[grid.Index(45, 35)] == 1);  // (4.55, 3.55)
    CHECK(mask[grid.Index(44, 35)] == 0);  // (4.45, 3.55)
  }
  SUBCASE("random rotated polygons agree with a brute-force inside test") {
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> ux(0.0, 10.0), uy(0.0, 8.0), ur(0.05, 1.2),
        ua(0.0, 2 * kPi);
    std::uniform_int_distribution<int> un(3, 12);
    std::vector<Rock> rocks;
    for (int i = 0; i < 40; ++i)
      rocks.push_back(PolygonRock({ux(rng), uy(rng)}, ur(rng), un(rng), ua(rng), ua(rng)));
    const auto mask = RockFootprintMask(rocks, grid);
    int mismatches = 0, covered = 0;
    for (int iy = 0; iy < grid.size_y; ++iy)
      for (int ix = 0; ix < grid.size_x; ++ix) {
        const Eigen::Vector2d p = grid.CenterOf(ix, iy);
        bool inside = false;
        for (const Rock& r : rocks) {
          std::vector<Eigen::Vector2d> poly;
          for (const auto& f : r.footprint_R)
            poly.push_back(r.center_W.head<2>() + Eigen::Rotation2Dd(r.yaw_rad) * f);
          inside = inside || InsideConvex(poly, p);
        }
        mismatches += (inside != (mask[grid.Index(ix, iy)] != 0)) ? 1 : 0;
        covered += inside ? 1 : 0;
      }
    CHECK(mismatches == 0);
    CHECK(covered > 500);
  }
}

TEST_CASE("MeasureTerrain counts rocks and hazards per zone and measures coverage once") {
  TerrainModel t = FlatTerrain(20.0, 10.0, 0.1);
  t.spec.zones = {Zone("rocks", GroundClass::kRocky, {10, 0}, {20, 10})};
  t.spec.zones[0].rocks.coverage = 0.05;
  t.spec.rocks.coverage = 0.0;
  // two identical 1 m squares in the zone (overlap counted once), one in the background
  const Rock a = PolygonRock({15.0, 5.0}, std::sqrt(0.5), 4, 0.0, kPi / 4);
  const Rock b = PolygonRock({3.0, 3.0}, std::sqrt(0.5), 4, 0.0, kPi / 4);
  t.rocks = {a, a, b};
  Rock off_raster = a;
  off_raster.center_W = {25.0, 5.0, 0.0};
  t.rocks.push_back(off_raster);
  t.craters = {Crater{{12.0, 5.0}, 4.0, 0.5, 0.1, 0}};
  t.pits = {Pit{{2.0, 2.0}, 1.0, 0.5, -1}, Pit{{18.0, 8.0}, 1.0, 0.5, 0}};
  t.cracks = {Crack{{{8.0, 5.0}, {14.0, 5.0}}, 0.3, 0.4, 0}};  // midpoint (11, 5): in the zone
  const TerrainStats s = MeasureTerrain(t);
  REQUIRE(s.zones.size() == 1);
  CHECK(s.zones[0].rock_count == 2);
  CHECK(s.background.rock_count == 1);
  CHECK(s.overall.rock_count == 4);
  CHECK(s.zones[0].rock_coverage == doctest::Approx(100.0 / 10000.0));
  CHECK(s.background.rock_coverage == doctest::Approx(100.0 / 10000.0));
  CHECK(s.overall.rock_coverage == doctest::Approx(200.0 / 20000.0));
  CHECK(s.zones[0].crater_count == 1);
  CHECK(s.zones[0].pit_count == 1);
  CHECK(s.background.pit_count == 1);
  CHECK(s.zones[0].crack_count == 1);
  CHECK(s.background.crack_count == 0);
  REQUIRE(s.zones[0].requested_rock_coverage.has_value());
  CHECK(*s.zones[0].requested_rock_coverage == doctest::Approx(0.05));
  CHECK_FALSE(s.overall.requested_rock_coverage.has_value());
}

}  // namespace rover::sim
