#include "sim/sphere_sweep.h"

#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <random>

namespace rover::sim {
namespace {

// closest point on triangle abc to p (Ericson, Real-Time Collision Detection, §5.1.5), the
// independent reference for the sweep
Eigen::Vector3d ClosestOnTriangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                  const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// first s in [0, 1] at which the sphere touches the triangle: dense scan, then bisection;
// `min_gap` is the smallest clearance seen (to skip grazing sweeps a scan cannot resolve)
double BruteForceFirstContact(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double r,
                              const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                              const Eigen::Vector3d& c, double* min_gap) {
  *min_gap = -1.0;
  auto gap = [&](double s) {
    const Eigen::Vector3d p = from + s * (to - from);
    return (p - ClosestOnTriangle(p, a, b, c)).norm() - r;
  };
  if (gap(0.0) <= 0.0) return 0.0;
  constexpr int kSamples = 10000;
  *min_gap = gap(0.0);
  for (int k = 1; k <= kSamples; ++k) {
    const double s = static_cast<double>(k) / kSamples;
    *min_gap = std::min(*min_gap, gap(s));
    if (gap(s) <= 0.0) {
      double lo = (k - 1.0) / kSamples, hi = s;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (gap(mid) <= 0.0 ? hi : lo) = mid;
      }
      return hi;
    }
  }
  return -1.0;  // no contact
}

TEST_CASE("A sphere dropped on a horizontal triangle touches it one radius above its plane") {
  const Eigen::Vector3d a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  SphereSweep sweep({0.5, 0.5, 3.0}, {0.5, 0.5, -1.0}, 0.4);
  sweep.Triangle(a, b, c);
  REQUIRE(sweep.hit());
  CHECK(sweep.fraction() == doctest::Approx((3.0 - 0.4) / 4.0).epsilon(1e-12));
  CHECK((sweep.point() - Eigen::Vector3d(0.5, 0.5, 0.0)).norm() < 1e-12);
  CHECK((sweep.normal() - Eigen::Vector3d::UnitZ()).norm() < 1e-12);
}

TEST_CASE("A sphere passing beside an edge touches it where its centre is one radius away") {
  // the centre passes 0.3 m outside edge a–b (y = −0.3): contact at height √(0.4² − 0.3²)
  const Eigen::Vector3d a(0, 0, 0), b(2, 0, 0), c(0, 2, 0);
  SphereSweep sweep({1.0, -0.3, 2.0}, {1.0, -0.3, -2.0}, 0.4);
  sweep.Triangle(a, b, c);
  REQUIRE(sweep.hit());
  const double z = std::sqrt(0.4 * 0.4 - 0.3 * 0.3);
  CHECK(sweep.fraction() == doctest::Approx((2.0 - z) / 4.0).epsilon(1e-12));
  CHECK((sweep.point() - Eigen::Vector3d(1.0, 0.0, 0.0)).norm() < 1e-12);
  CHECK(sweep.normal().y() == doctest::Approx(-0.3 / 0.4).epsilon(1e-12));
}

TEST_CASE("A sphere that misses the triangle by more than its radius reports no hit") {
  SphereSweep sweep({3.0, 3.0, 2.0}, {3.0, 3.0, -2.0}, 0.4);
  sweep.Triangle({0, 0, 0}, {2, 0, 0}, {0, 2, 0});
  CHECK_FALSE(sweep.hit());
  CHECK(sweep.fraction() == 1.0);
}

TEST_CASE("A sphere already overlapping the triangle touches it at the start") {
  SphereSweep sweep({0.5, 0.5, 0.2}, {0.5, 0.5, -1.0}, 0.4);
  sweep.Triangle({0, 0, 0}, {2, 0, 0}, {0, 2, 0});
  REQUIRE(sweep.hit());
  CHECK(sweep.fraction() == 0.0);
  CHECK((sweep.normal() - Eigen::Vector3d::UnitZ()).norm() < 1e-12);
}

TEST_CASE("The first contact matches a brute-force search on 2000 random sweeps and triangles") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), ur(0.05, 0.6);
  int hits = 0, checked = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    const Eigen::Vector3d a(u(rng), u(rng), 0.3 * u(rng)), b(u(rng), u(rng), 0.3 * u(rng)),
        c(u(rng), u(rng), 0.3 * u(rng));
    const Eigen::Vector3d from(u(rng), u(rng), 1.0 + u(rng));
    const Eigen::Vector3d to = from + Eigen::Vector3d(0.8 * u(rng), 0.8 * u(rng), -2.0 + u(rng));
    const double r = ur(rng);
    SphereSweep sweep(from, to, r);
    sweep.Triangle(a, b, c);
    double min_gap = 0.0;
    const double expected = BruteForceFirstContact(from, to, r, a, b, c, &min_gap);
    CAPTURE(trial);
    if (expected < 0.0 && min_gap < 1e-3) continue;  // grazing: below the scan's resolution
    ++checked;
    if (expected < 0.0) {
      CHECK_FALSE(sweep.hit());
      continue;
    }
    ++hits;
    REQUIRE(sweep.hit());
    CHECK(sweep.fraction() == doctest::Approx(expected).epsilon(0).scale(1).epsilon(1e-7));
    // the reported point is on the triangle, one radius from the centre, along the normal
    const Eigen::Vector3d centre = from + sweep.fraction() * (to - from);
    const Eigen::Vector3d q = ClosestOnTriangle(sweep.point(), a, b, c);
    CHECK((q - sweep.point()).norm() < 1e-9);
    if (sweep.fraction() > 0.0) {
      CHECK((centre - sweep.point()).norm() == doctest::Approx(r).epsilon(1e-7));
      CHECK((centre - sweep.point() - r * sweep.normal()).norm() < 1e-7);
    }
  }
  MESSAGE(hits << " of " << checked << " sweeps touched their triangle");
  CHECK(hits > checked / 4);
  CHECK(hits < checked);
}

}  // namespace
}  // namespace rover::sim
