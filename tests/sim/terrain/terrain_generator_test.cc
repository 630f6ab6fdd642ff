#include "sim/terrain/terrain_generator.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <numeric>

#include "sim/terrain/perlin_noise.h"
#include "sim/terrain/rock_field.h"

using namespace rover::sim;

namespace {

SceneSpec SmallScene(double size_m = 40.0) {
  SceneSpec s;
  s.name = "test";
  s.size_x_m = size_m;
  s.size_y_m = size_m;
  s.resolution_m = 0.1;
  s.start = {2.0, size_m / 2, 0.0};
  s.goal_m = {size_m - 2.0, size_m / 2};
  s.clear_radius_m = 2.0;
  return s;
}

// fraction of cells whose centre lies in some rock footprint
double MeasuredCoverage(const TerrainModel& t) {
  std::vector<char> covered(t.grid.num_cells(), 0);
  for (const auto& r : t.rocks) {
    const double R = FootprintRadius(r);
    const int x0 = std::max(0, static_cast<int>((r.center_W.x() - R) / t.grid.resolution_m));
    const int x1 =
        std::min(t.grid.size_x - 1, static_cast<int>((r.center_W.x() + R) / t.grid.resolution_m));
    const int y0 = std::max(0, static_cast<int>((r.center_W.y() - R) / t.grid.resolution_m));
    const int y1 =
        std::min(t.grid.size_y - 1, static_cast<int>((r.center_W.y() + R) / t.grid.resolution_m));
    for (int iy = y0; iy <= y1; ++iy)
      for (int ix = x0; ix <= x1; ++ix)
        if (FootprintContains(r, t.grid.CenterOf(ix, iy))) covered[t.grid.Index(ix, iy)] = 1;
  }
  return std::accumulate(covered.begin(), covered.end(), 0.0) / t.grid.num_cells();
}

double MeanSlopeDeg(const TerrainModel& t) {
  double sum = 0.0;
  int n = 0;
  const auto& g = t.grid;
  for (int iy = 1; iy + 1 < g.size_y; iy += 2)
    for (int ix = 1; ix + 1 < g.size_x; ix += 2) {
      const double gx = (t.height_m[g.Index(ix + 1, iy)] - t.height_m[g.Index(ix - 1, iy)]) /
                        (2 * g.resolution_m);
      const double gy = (t.height_m[g.Index(ix, iy + 1)] - t.height_m[g.Index(ix, iy - 1)]) /
                        (2 * g.resolution_m);
      sum += std::atan(std::hypot(gx, gy)) * 180.0 / M_PI;
      ++n;
    }
  return sum / n;
}

}  // namespace

TEST_CASE("Perlin noise is zero on the lattice and bounded by one") {
  const PerlinNoise noise(42);
  for (int i = -5; i < 5; ++i) CHECK(noise(i, 3 * i) == doctest::Approx(0.0));
  double lo = 1e9, hi = -1e9;
  for (int i = 0; i < 20000; ++i) {
    const double v = noise(0.0137 * i, 0.0291 * i + 0.5);
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  CHECK(lo >= -1.0);
  CHECK(hi <= 1.0);
  CHECK(hi - lo > 0.8);  // it does vary
}

TEST_CASE("the relief spans exactly the requested height variation") {
  for (const double h : {0.2, 1.0, 5.0, 10.0}) {
    SceneSpec s = SmallScene();
    s.terrain.height_variation_m = h;
    const TerrainModel t = GenerateTerrain(s);
    const auto [lo, hi] = std::minmax_element(t.height_m.begin(), t.height_m.end());
    CHECK(*hi - *lo == doctest::Approx(h).epsilon(0.001));
  }
}

TEST_CASE("mean slope grows in proportion to height variation and base frequency") {
  SceneSpec s = SmallScene();
  s.terrain.height_variation_m = 1.0;
  const double base = MeanSlopeDeg(GenerateTerrain(s));
  s.terrain.height_variation_m = 2.0;
  const double doubled_height = MeanSlopeDeg(GenerateTerrain(s));
  CHECK(doubled_height / base == doctest::Approx(2.0).epsilon(0.08));
  s.terrain.height_variation_m = 1.0;
  s.terrain.base_frequency_per_m *= 2.0;
  const double doubled_frequency = MeanSlopeDeg(GenerateTerrain(s));
  CHECK(doubled_frequency > 1.3 * base);
}

TEST_CASE("more octaves at lacunarity 2 make the ground rougher at small scales") {
  SceneSpec s = SmallScene();
  s.terrain.height_variation_m = 1.0;
  s.terrain.octaves = 1;
  const double smooth = MeanSlopeDeg(GenerateTerrain(s));
  s.terrain.octaves = 8;
  s.terrain.lacunarity = 2.0;
  s.terrain.persistence = 0.6;
  const double rough = MeanSlopeDeg(GenerateTerrain(s));
  CHECK(rough > 1.5 * smooth);
}

TEST_CASE("the same spec generates the same terrain bit for bit, another seed another one") {
  SceneSpec s = SmallScene();
  s.rocks.coverage = 0.05;
  s.hazards.pit_count = 3;
  s.craters.count = 2;
  const TerrainModel a = GenerateTerrain(s), b = GenerateTerrain(s);
  CHECK(a.height_m == b.height_m);
  CHECK(a.albedo_rgb == b.albedo_rgb);
  REQUIRE(a.rocks.size() == b.rocks.size());
  for (std::size_t i = 0; i < a.rocks.size(); ++i) {
    CHECK(a.rocks[i].center_W == b.rocks[i].center_W);
    CHECK(a.rocks[i].hull_R == b.rocks[i].hull_R);
  }
  s.seed = 2;
  const TerrainModel c = GenerateTerrain(s);
  CHECK(c.height_m != a.height_m);
}

TEST_CASE("measured rock coverage is within 15 % of the request") {
  for (const double coverage : {0.02, 0.04, 0.06, 0.08}) {
    SceneSpec s = SmallScene(50.0);
    s.rocks.coverage = coverage;
    const TerrainModel t = GenerateTerrain(s);
    const double measured = MeasuredCoverage(t);
    INFO("coverage " << coverage << " measured " << measured << " rocks " << t.rocks.size());
    CHECK(measured == doctest::Approx(coverage).epsilon(0.15));
  }
}

TEST_CASE("rocks never overlap and keep clear of start and goal") {
  SceneSpec s = SmallScene();
  s.rocks.coverage = 0.08;
  const TerrainModel t = GenerateTerrain(s);
  REQUIRE(t.rocks.size() > 100);
  const Eigen::Vector2d start(s.start.x_m, s.start.y_m);
  for (std::size_t i = 0; i < t.rocks.size(); ++i) {
    const auto& a = t.rocks[i];
    const double ra = FootprintRadius(a);
    CHECK((a.center_W.head<2>() - start).norm() >= s.clear_radius_m + ra);
    CHECK((a.center_W.head<2>() - s.goal_m).norm() >= s.clear_radius_m + ra);
    for (std::size_t j = i + 1; j < t.rocks.size(); ++j) {
      const auto& b = t.rocks[j];
      const double gap =
          (a.center_W.head<2>() - b.center_W.head<2>()).norm() - ra - FootprintRadius(b);
      if (gap < s.rocks.min_gap_m) {
        FAIL("rocks " << a.id << " and " << b.id << " overlap (gap " << gap << " m)");
      }
    }
  }
}

TEST_CASE("rock sizes follow the Golombek-Rapp law clipped to the diameter range") {
  // the model's fraction of rocks with diameter >= D is ∫_D^Dmax n / ∫_Dmin^Dmax n with
  // n ∝ exp(-qD)/D²; compare with the placed rocks at a few diameters
  SceneSpec s = SmallScene(60.0);
  s.rocks.coverage = 0.05;
  const TerrainModel t = GenerateTerrain(s);
  const RockSizeSampler law(0.05, s.rocks.min_diameter_m, s.rocks.max_diameter_m);
  const double n = static_cast<double>(t.rocks.size());
  REQUIRE(n > 1000);
  for (const double d : {0.2, 0.3, 0.5, 0.8}) {
    const double observed = std::count_if(t.rocks.begin(), t.rocks.end(),
                                          [d](const Rock& r) { return r.diameter_m >= d; }) /
                            n;
    const double expected = law.FractionAtLeast(d);
    INFO("D >= " << d << ": observed " << observed << ", law " << expected);
    // binomial standard error plus a small allowance for rocks the placement had to drop
    CHECK(std::abs(observed - expected) < 4.0 * std::sqrt(expected * (1 - expected) / n) + 0.01);
  }
  // the law itself: F(0) = k, and the cumulative area halves every ln 2 / q metres
  CHECK(GolombekRappCumulativeArea(0.05, 0.0) == doctest::Approx(0.05));
  const double q = GolombekRappQ(0.05);
  CHECK(q == doctest::Approx(1.79 + 0.152 / 0.05));
  CHECK(GolombekRappCumulativeArea(0.05, std::log(2.0) / q) == doctest::Approx(0.025));
}

TEST_CASE("rock hulls sit on the ground with their visible height above it") {
  SceneSpec s = SmallScene();
  s.terrain.height_variation_m = 1.0;
  s.rocks.coverage = 0.03;
  const TerrainModel t = GenerateTerrain(s);
  REQUIRE_FALSE(t.rocks.empty());
  for (const auto& r : t.rocks) {
    double top = -1e9, bottom = 1e9;
    for (const auto& v : r.hull_R) {
      top = std::max(top, v.z());
      bottom = std::min(bottom, v.z());
    }
    CHECK(top == doctest::Approx(r.height_m).epsilon(1e-6));
    CHECK(bottom == doctest::Approx(-r.buried_m).epsilon(1e-6));
    CHECK(r.height_m >= s.rocks.min_height_ratio * r.diameter_m - 1e-3);
    CHECK(r.height_m <= s.rocks.max_height_ratio * r.diameter_m + 1e-3);
    CHECK(r.center_W.z() == doctest::Approx(t.HeightAt(r.center_W.head<2>())).epsilon(1e-3));
    CHECK(r.footprint_area_m2 > 0.0);
  }
}

TEST_CASE("a crater on level ground has its floor at the set depth and its rim raised") {
  SceneSpec s = SmallScene();
  s.terrain.height_variation_m = 0.0;
  s.craters.count = 1;
  s.craters.min_diameter_m = s.craters.max_diameter_m = 10.0;
  s.craters.depth_to_diameter = 0.1;
  s.craters.rim_height_to_diameter = 0.02;
  const TerrainModel t = GenerateTerrain(s);
  REQUIRE(t.craters.size() == 1u);
  const auto& c = t.craters[0];
  CHECK(c.diameter_m == doctest::Approx(10.0));
  CHECK(t.HeightAt(c.center_m) == doctest::Approx(-1.0).epsilon(0.01));
  CHECK(t.HeightAt(c.center_m + Eigen::Vector2d(5.0, 0.0)) == doctest::Approx(0.2).epsilon(0.02));
}

TEST_CASE("pits and cracks cut to their depth") {
  SceneSpec s = SmallScene();
  s.terrain.height_variation_m = 0.0;
  s.hazards.pit_count = 2;
  s.hazards.pit_min_depth_m = s.hazards.pit_max_depth_m = 0.6;
  s.hazards.crack_count = 1;
  s.hazards.crack_width_m = 0.6;
  s.hazards.crack_depth_m = 0.5;
  const TerrainModel t = GenerateTerrain(s);
  REQUIRE(t.pits.size() == 2u);
  REQUIRE(t.cracks.size() == 1u);
  for (const auto& p : t.pits) CHECK(t.HeightAt(p.center_m) == doctest::Approx(-0.6).epsilon(0.01));
  const Eigen::Vector2d mid = 0.5 * (t.cracks[0].polyline_m[1] + t.cracks[0].polyline_m[2]);
  CHECK(t.HeightAt(mid) < -0.4);
}

TEST_CASE("zones set the class raster and blend their relief without a step") {
  SceneSpec s = SmallScene();
  s.size_x_m = 80.0;
  s.goal_m = {78.0, 20.0};
  s.start = {2.0, 20.0, 0.0};
  s.terrain.height_variation_m = 0.2;
  ZoneSpec z;
  z.name = "hills";
  z.ground_class = GroundClass::kChallenging;
  z.min_m = {40.0, 0.0};
  z.max_m = {80.0, 40.0};
  z.terrain.height_variation_m = 4.0;
  s.zones.push_back(z);
  const TerrainModel t = GenerateTerrain(s);
  CHECK(t.ClassAt({20.0, 20.0}) == GroundClass::kFlat);
  CHECK(t.ClassAt({60.0, 20.0}) == GroundClass::kChallenging);
  CHECK_FALSE(t.ClassAt({-1.0, 20.0}).has_value());
  // core of the zone spans its own variation
  float lo = 1e9f, hi = -1e9f;
  for (int iy = 0; iy < t.grid.size_y; ++iy)
    for (int ix = 0; ix < t.grid.size_x; ++ix) {
      const auto p = t.grid.CenterOf(ix, iy);
      if (p.x() < 40.0 + s.zone_blend_m / 2) continue;
      lo = std::min(lo, t.height_m[t.grid.Index(ix, iy)]);
      hi = std::max(hi, t.height_m[t.grid.Index(ix, iy)]);
    }
  CHECK(hi - lo == doctest::Approx(4.0).epsilon(0.01));
  // no cliff across the border: neighbouring cells differ by far less than the zone's relief
  double worst = 0.0;
  for (int iy = 0; iy < t.grid.size_y; ++iy)
    for (int ix = 350; ix < 450; ++ix)
      worst = std::max(worst, std::abs(double(t.height_m[t.grid.Index(ix + 1, iy)]) -
                                       t.height_m[t.grid.Index(ix, iy)]));
  CHECK(worst < 0.15);
}

TEST_CASE("heights are quantised to the 16-bit encoding") {
  SceneSpec s = SmallScene();
  s.terrain.height_variation_m = 3.0;
  const TerrainModel t = GenerateTerrain(s);
  CHECK(t.height_scale_m_per_count == doctest::Approx(3.0 / 65535.0).epsilon(1e-3));
  for (int i = 0; i < t.grid.num_cells(); i += 997) {
    const double count = (t.height_m[i] - t.height_offset_m) / t.height_scale_m_per_count;
    CHECK(std::abs(count - std::round(count)) < 1e-2);
  }
}

TEST_CASE("scene validation names the field and the allowed range") {
  SceneSpec s = SmallScene();
  s.rocks.coverage = 0.5;
  CHECK_THROWS_WITH_AS(s.Validate(), "rocks.coverage: must be in [0, 0.3], got 0.5",
                       std::invalid_argument);
  s = SmallScene();
  s.goal_m = {100.0, 5.0};
  CHECK_THROWS_WITH_AS(s.Validate(), doctest::Contains("goal_m.x"), std::invalid_argument);
  s = SmallScene();
  ZoneSpec z;
  z.name = "bad";
  z.min_m = {10, 10};
  z.max_m = {5, 20};
  s.zones.push_back(z);
  CHECK_THROWS_WITH_AS(s.Validate(), doctest::Contains("zones[0].max_m"), std::invalid_argument);
  s = SmallScene();
  s.terrain.octaves = 0;
  CHECK_THROWS_WITH_AS(s.Validate(), doctest::Contains("terrain.octaves: must be in [1, 16]"),
                       std::invalid_argument);
}
