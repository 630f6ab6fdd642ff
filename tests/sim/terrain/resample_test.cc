#include "sim/terrain/resample.h"

#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <random>

namespace rover::sim {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

FloatRaster FromFunction(int w, int h, double (*f)(double, double)) {
  FloatRaster r(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) r.at(x, y) = static_cast<float>(f(x, y));
  return r;
}

double Quadratic(double x, double y) {
  return 0.3 + 0.05 * x - 0.02 * y + 0.004 * x * x - 0.003 * x * y + 0.002 * y * y;
}

}  // namespace

TEST_CASE("Keys' cubic kernel interpolates and sums to one over the integer shifts") {
  CHECK(KeysCubic(0.0) == doctest::Approx(1.0));
  for (double t : {1.0, -1.0, 2.0, -2.0, 2.5, -3.0}) CHECK(KeysCubic(t) == doctest::Approx(0.0));
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int i = 0; i < 100; ++i) {
    const double t = u(rng);
    double sum = 0.0, first_moment = 0.0;
    for (int k = -2; k <= 2; ++k) {
      sum += KeysCubic(t - k);
      first_moment += KeysCubic(t - k) * k;
    }
    CHECK(sum == doctest::Approx(1.0).epsilon(1e-12));
    CHECK(first_moment == doctest::Approx(t).epsilon(1e-12));  // reproduces linear functions
  }
}

TEST_CASE("SampleBicubic returns the samples at integer coordinates") {
  std::mt19937_64 rng(3);
  std::normal_distribution<float> n(0.0f, 1.0f);
  FloatRaster r(9, 7);
  for (auto& v : r.values) v = n(rng);
  for (int y = 0; y < 7; ++y)
    for (int x = 0; x < 9; ++x) CHECK(SampleBicubic(r, x, y) == doctest::Approx(r.at(x, y)));
}

TEST_CASE("SampleBicubic reproduces a quadratic surface exactly away from the border") {
  const FloatRaster r = FromFunction(20, 16, Quadratic);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ux(1.0, 17.99), uy(1.0, 13.99);
  for (int i = 0; i < 200; ++i) {
    const double x = ux(rng), y = uy(rng);
    CHECK(SampleBicubic(r, x, y) == doctest::Approx(Quadratic(x, y)).epsilon(1e-5));
  }
}

TEST_CASE("SampleBicubic holds the edge value beyond the raster (clamped borders)") {
  FloatRaster r(4, 4, 2.5f);
  CHECK(SampleBicubic(r, -0.5, 1.5) == doctest::Approx(2.5));
  CHECK(SampleBicubic(r, 3.5, 3.4) == doctest::Approx(2.5));
}

TEST_CASE("ResampleBicubic upsampling equals pointwise SampleBicubic") {
  std::mt19937_64 rng(5);
  std::normal_distribution<float> n(0.0f, 1.0f);
  FloatRaster r(13, 11);
  for (auto& v : r.values) v = n(rng);
  const double x0 = -0.45, y0 = 10.3, dx = 0.1, dy = -0.1;  // y flipped, as for a north-up DEM
  const FloatRaster out = ResampleBicubic(r, 130, 110, x0, y0, dx, dy);
  REQUIRE(out.width == 130);
  REQUIRE(out.height == 110);
  for (int j = 0; j < 110; j += 7)
    for (int i = 0; i < 130; i += 5)
      CHECK(out.at(i, j) ==
            doctest::Approx(SampleBicubic(r, x0 + i * dx, y0 + j * dy)).epsilon(1e-5));
}

TEST_CASE("ResampleBicubic downsampling keeps a ramp and averages away a checkerboard") {
  FloatRaster ramp(64, 64), checker(64, 64);
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      ramp.at(x, y) = static_cast<float>(0.5 * x - 0.25 * y);
      checker.at(x, y) = ((x + y) % 2 == 0) ? 1.0f : -1.0f;
    }
  // 4× coarser, off the half-integers (where symmetry alone would cancel the checkerboard)
  const FloatRaster r = ResampleBicubic(ramp, 16, 16, 1.3, 1.3, 4.0, 4.0);
  const FloatRaster c = ResampleBicubic(checker, 16, 16, 1.3, 1.3, 4.0, 4.0);
  const FloatRaster point = ResampleBicubic(checker, 16, 16, 1.3, 1.3, 1.0, 1.0);
  for (int j = 2; j < 14; ++j)
    for (int i = 2; i < 14; ++i) {
      CHECK(r.at(i, j) ==
            doctest::Approx(0.5 * (1.3 + 4 * i) - 0.25 * (1.3 + 4 * j)).epsilon(1e-5));
      CHECK(std::abs(c.at(i, j)) < 0.05);
      CHECK(std::abs(point.at(i, j)) > 0.3);  // the unwidened kernel keeps the alias
    }
}

TEST_CASE("FillNoData fills a hole from its surroundings, ring by ring") {
  FloatRaster r(21, 21, 3.0f);
  for (int y = 8; y <= 12; ++y)
    for (int x = 8; x <= 12; ++x) r.at(x, y) = kNaN;
  const FillReport report = FillNoData(&r);
  CHECK(report.filled == 25);
  CHECK(report.valid == 21 * 21 - 25);
  CHECK(report.max_distance == 3);  // a 5×5 hole closes in three rings
  for (float v : r.values) CHECK(v == doctest::Approx(3.0f));
}

TEST_CASE("FillNoData stays within the range of the valid data (no overshoot)") {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<float> u(-2.0f, 5.0f);
  std::bernoulli_distribution hole(0.4);
  FloatRaster r(40, 30);
  float lo = 1e9f, hi = -1e9f;
  int holes = 0;
  for (auto& v : r.values) {
    v = u(rng);
    if (hole(rng)) {
      v = kNaN;
      ++holes;
    } else {
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  // and a large empty corner, far from any valid post
  for (int y = 0; y < 12; ++y)
    for (int x = 0; x < 12; ++x)
      if (!std::isnan(r.at(x, y))) {
        r.at(x, y) = kNaN;
        ++holes;
      }
  const FillReport report = FillNoData(&r);
  CHECK(report.filled == holes);
  CHECK(report.max_distance >= 11);
  for (float v : r.values) {
    REQUIRE_FALSE(std::isnan(v));
    CHECK(v >= lo);
    CHECK(v <= hi);
  }
}

TEST_CASE("FillNoData leaves rasters without holes or without data unchanged") {
  FloatRaster full(5, 5, 1.0f);
  const FillReport a = FillNoData(&full);
  CHECK(a.filled == 0);
  CHECK(a.valid == 25);
  FloatRaster empty(5, 5, kNaN);
  const FillReport b = FillNoData(&empty);
  CHECK(b.valid == 0);
  CHECK(b.filled == 0);
  for (float v : empty.values) CHECK(std::isnan(v));
}

}  // namespace rover::sim
