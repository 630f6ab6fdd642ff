#include "perception/image/image_features.h"

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace rover::perception {
namespace {
// a synthetic view of level ground: a smooth sky above `horizon` (a fraction of the height),
// sandy ground with pixel noise below, optionally horizontal light-and-shade stripes of relative
// amplitude `stripes` (relief seen in perspective) and `rocks` rocks, each a lit half-disc
// and a shadowed half-disc, their radius growing toward the bottom (nearer)
struct GroundScene {
  double horizon{0.25};
  double horizon_tilt_px{0.0};  ///< the horizon rises this much from left to right
  double horizon_jag_px{0.0};   ///< square-wave jag of the horizon every 40 px
  double stripes{0.0};
  double stripe_period_px{20.0};
  int rocks{0};
  std::uint64_t seed{1};
};

RgbImage GroundImage(const GroundScene& s, int w = 640, int h = 480) {
  std::mt19937_64 rng(s.seed);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> g(static_cast<std::size_t>(w) * h);
  auto horizon_at = [&](int x) {
    return s.horizon * h - s.horizon_tilt_px * x / w + ((x / 100) % 2 ? s.horizon_jag_px : 0.0);
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double hz = horizon_at(x);
      double v;
      if (y < hz) {
        v = 0.85 - 0.1 * y / h;  // sky: bright, smooth
      } else {
        v = 0.5 * (1.0 + noise(rng)) *
            (1.0 + s.stripes * std::sin(2.0 * 3.14159265 * (y - hz) / s.stripe_period_px));
      }
      g[y * w + x] = v;
    }
  for (int k = 0; k < s.rocks; ++k) {
    const double cx = u(rng) * w;
    const double t = 0.05 + 0.95 * u(rng);  // 0 at the horizon, 1 at the bottom
    const double cy = s.horizon * h + t * (1.0 - s.horizon) * h;
    const double r = 2.0 + 14.0 * t;
    for (int y = std::max(0, int(cy - r)); y < std::min(h, int(cy + r) + 1); ++y)
      for (int x = std::max(0, int(cx - r)); x < std::min(w, int(cx + r) + 1); ++x)
        if (std::hypot(x - cx, y - cy) < r) g[y * w + x] = x < cx ? 0.85 : 0.15;
  }
  RgbImage img;
  img.width = w;
  img.height = h;
  img.data.resize(g.size() * 3);
  for (std::size_t i = 0; i < g.size(); ++i) {
    const double v = std::clamp(g[i], 0.0, 1.0) * 255.0;
    img.data[3 * i] = static_cast<std::uint8_t>(v);
    img.data[3 * i + 1] = static_cast<std::uint8_t>(v * 0.8);
    img.data[3 * i + 2] = static_cast<std::uint8_t>(v * 0.6);
  }
  return img;
}

// the mean of a per-band statistic over the ground bands, weighted by nothing
double MeanOverBands(const std::array<double, kGroundBands>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / kGroundBands;
}

TEST_CASE("Rock fraction, rock blobs and shadows rise with the number of rocks on the ground") {
  std::vector<GroundStats> s;
  for (int rocks : {0, 20, 60, 150, 400}) {
    GroundScene scene;
    scene.rocks = rocks;
    s.push_back(ComputeGroundStats(GroundImage(scene)));
  }
  // bare ground has no rock and no shadow
  CHECK(MeanOverBands(s[0].rock_fraction) < 0.005);
  CHECK(MeanOverBands(s[0].shadow_density) == 0.0);
  for (std::size_t i = 1; i < s.size(); ++i) {
    CAPTURE(i);
    CHECK(MeanOverBands(s[i].rock_fraction) > MeanOverBands(s[i - 1].rock_fraction) + 0.01);
    CHECK(MeanOverBands(s[i].shadow_density) > MeanOverBands(s[i - 1].shadow_density));
  }
  // blobs count rocks until they merge into one another (400 rocks cover most of the near band)
  for (std::size_t i = 1; i < 4; ++i)
    CHECK(MeanOverBands(s[i].blob_density) > MeanOverBands(s[i - 1].blob_density));
  // the rocks grow toward the bottom of the frame, and so do the blobs
  CHECK(s[3].blob_mean_area_px[3] > 4.0 * s[3].blob_mean_area_px[0]);
}

TEST_CASE(
    "The horizon is found at the sky-ground boundary, and none when the ground fills the frame") {
  for (double horizon : {0.0, 0.15, 0.25, 0.4}) {
    CAPTURE(horizon);
    GroundScene scene;
    scene.horizon = horizon;
    // within 5 rows of 240
    CHECK(std::abs(ComputeGroundStats(GroundImage(scene)).horizon_fraction - horizon) <= 0.021);
  }
  // rocks right below it do not move the horizon (median over the column strips)
  GroundScene rocky;
  rocky.rocks = 150;
  CHECK(std::abs(ComputeGroundStats(GroundImage(rocky)).horizon_fraction - 0.25) <= 0.021);
}

TEST_CASE("A tilted horizon is smooth, a jagged one is rough") {
  GroundScene tilted;
  tilted.horizon_tilt_px = 60;
  CHECK(ComputeGroundStats(GroundImage(tilted)).horizon_roughness < 0.005);
  // steps of 20 px in 480 rows: 10 rows of the 240-row feature image
  GroundScene jagged;
  jagged.horizon_jag_px = 20;
  CHECK(ComputeGroundStats(GroundImage(jagged)).horizon_roughness > 0.03);
}

TEST_CASE("Bare-ground shading grows with the amplitude of relief stripes and ignores rocks") {
  auto shading = [](double stripes, int rocks) {
    GroundScene scene;
    scene.stripes = stripes;
    scene.rocks = rocks;
    return ComputeGroundStats(GroundImage(scene)).shading_std[3][0];
  };
  const double flat = shading(0.0, 0), a3 = shading(0.03, 0), a6 = shading(0.06, 0);
  CHECK(flat < 0.003);
  CHECK(a3 > 3.0 * flat);
  // linear in the amplitude: twice the stripes, twice the shading
  CHECK(a6 / a3 == doctest::Approx(2.0).epsilon(0.1));
  // rocks are masked out: 150 of them leave the bare ground's shading as it was
  CHECK(std::abs(shading(0.0, 150) - flat) <= 0.001);
  CHECK(shading(0.06, 150) > 0.8 * a6);
}

TEST_CASE("The relief residual sees undulations that a smooth trend cannot follow") {
  auto residual = [](double stripes, int k) {
    GroundScene scene;
    scene.stripes = stripes;
    scene.stripe_period_px = 120;
    return ComputeGroundStats(GroundImage(scene)).relief_residual[k];
  };
  for (int k = 0; k < 3; ++k) {
    CAPTURE(k);
    const double none = residual(0.0, k), a3 = residual(0.03, k), a6 = residual(0.06, k);
    CHECK(none < 0.002);
    CHECK(a3 > 5.0 * none);
    CHECK(a6 / a3 == doctest::Approx(2.0).epsilon(0.1));
  }
}

TEST_CASE("Ground statistics are part of the feature vector and reject bad images as it does") {
  GroundScene scene;
  scene.rocks = 60;
  const RgbImage img = GroundImage(scene);
  const GroundStats gs = ComputeGroundStats(img);
  const std::vector<float> f = ExtractImageFeatures(img);
  REQUIRE(static_cast<int>(f.size()) == ImageFeatureCount());
  // the ground block ends the vector: its last three entries are the relief residuals
  for (int k = 0; k < 3; ++k)
    CHECK(f[f.size() - 3 + k] == doctest::Approx(gs.relief_residual[k]).epsilon(1e-5));
  RgbImage tiny = GroundImage(scene, 32, 32);
  CHECK_THROWS_WITH_AS(ComputeGroundStats(tiny), doctest::Contains("smaller than 64"),
                       std::invalid_argument);
}

}  // namespace
}  // namespace rover::perception
