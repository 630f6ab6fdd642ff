#include "nav/oscillation.h"

#include <doctest/doctest.h>

#include <cmath>
#include <stdexcept>

using rover::nav::OscillationDetector;
using rover::nav::OscillationParams;

namespace {
// feeds positions at 10 Hz from t0 for duration_s along x(t); returns the first time the
// detector fired, or -1
template <class F>
double FirstFire(OscillationDetector* d, double t0, double duration_s, F x_of_t) {
  for (int i = 0; i <= static_cast<int>(std::lround(duration_s * 10.0)); ++i) {
    const double t = t0 + 0.1 * i;
    if (d->Update(t, {x_of_t(t), 0.0})) return t;
  }
  return -1.0;
}

// the mixed multi seed 14 cycle: 1.8 m forward and back every 9 s (3.6 m driven a cycle)
double Shuttle(double t) {
  const double phase = std::fmod(t, 9.0) / 9.0;
  return phase < 0.5 ? 3.6 * phase : 3.6 * (1.0 - phase);
}
}  // namespace

TEST_CASE("A shuttle of 1.8 m every 9 s is caught once a window of it has passed") {
  OscillationDetector d;  // 60 s window, 2.5 m radius, 10 m driven
  // 24 m driven in 60 s, never more than 1.8 m from the start
  const double fired = FirstFire(&d, 0.0, 120.0, Shuttle);
  CHECK(fired == doctest::Approx(60.0).epsilon(0.02));
}

TEST_CASE("Slow progress, standing still and a short shuttle are not oscillation") {
  OscillationParams p;
  {
    // 0.05 m/s for 10 minutes: 3 m after a minute, out of the radius
    OscillationDetector d(p);
    CHECK(FirstFire(&d, 0.0, 600.0, [](double t) { return 0.05 * t; }) < 0.0);
  }
  {
    // standing still: nothing driven
    OscillationDetector d(p);
    CHECK(FirstFire(&d, 0.0, 600.0, [](double) { return 3.0; }) < 0.0);
  }
  {
    // back and forth 0.5 m each way every 20 s: 3 m driven a minute, below min_driven_m
    OscillationDetector d(p);
    CHECK(FirstFire(&d, 0.0, 600.0, [](double t) {
            const double phase = std::fmod(t, 20.0) / 20.0;
            return phase < 0.5 ? phase : 1.0 - phase;
          }) < 0.0);
  }
  {
    // off
    p.window_s = 0.0;
    OscillationDetector d(p);
    CHECK(FirstFire(&d, 0.0, 600.0, [](double t) { return std::sin(t); }) < 0.0);
  }
}

TEST_CASE("Clear starts the window again; a shuttle that then makes way is let go") {
  OscillationDetector d;
  REQUIRE(FirstFire(&d, 0.0, 120.0, Shuttle) > 0.0);
  d.Clear();
  // the same shuttle after the clear needs a whole window again
  CHECK(FirstFire(&d, 200.0, 50.0, Shuttle) < 0.0);
  CHECK(FirstFire(&d, 250.1, 20.0, Shuttle) > 0.0);
  // driving off at 0.3 m/s: out of the radius within 10 s, not caught again
  d.Clear();
  CHECK(FirstFire(&d, 400.0, 300.0, [](double t) { return 0.3 * (t - 400.0); }) < 0.0);
}

TEST_CASE("OscillationParams::Validate names the field and its range") {
  OscillationParams p;
  p.window_s = 2.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("window_s: must be in [5, 3600]"),
                       std::invalid_argument);
  p = {};
  p.radius_m = 0.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("radius_m"), std::invalid_argument);
  p = {};
  p.min_driven_m = -1.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("min_driven_m"), std::invalid_argument);
}
