#include "sim/heightfield_ray.h"

#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <random>

namespace rover::sim {
namespace {

struct Lattice {
  std::vector<double> xs, ys;
  std::vector<float> z;
  double Z(int i, int j) const { return z[j * xs.size() + i]; }
};

// regular at `res` from (x0, y0) with a shorter last step on both axes, heights from f
template <class F>
Lattice MakeLattice(int nx, int ny, double res, double last, const F& f) {
  Lattice l;
  for (int i = 0; i < nx - 1; ++i) l.xs.push_back(-3.0 + i * res);
  l.xs.push_back(l.xs.back() + last);
  for (int j = 0; j < ny - 1; ++j) l.ys.push_back(7.0 + j * res);
  l.ys.push_back(l.ys.back() + last);
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) l.z.push_back(static_cast<float>(f(l.xs[i], l.ys[j])));
  return l;
}

// independent reference: every triangle's plane, the hit point tested in the xy projection
double BruteForce(const Lattice& l, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                  double t_max) {
  double best = std::numeric_limits<double>::infinity();
  auto tri = [&](const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) {
    const Eigen::Vector3d n = (p1 - p0).cross(p2 - p0);  // up: counter-clockwise from above
    const double dn = d.dot(n);
    if (dn >= 0.0) return;  // from below or parallel
    const double t = (p0 - o).dot(n) / dn;
    if (t < 0.0 || t > t_max) return;
    const Eigen::Vector3d p = o + t * d;
    auto side = [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
      return (b.x() - a.x()) * (p.y() - a.y()) - (b.y() - a.y()) * (p.x() - a.x());
    };
    const double tol = -1e-12;
    if (side(p0, p1) >= tol && side(p1, p2) >= tol && side(p2, p0) >= tol) best = std::min(best, t);
  };
  for (std::size_t j = 0; j + 1 < l.ys.size(); ++j)
    for (std::size_t i = 0; i + 1 < l.xs.size(); ++i) {
      const Eigen::Vector3d a(l.xs[i], l.ys[j], l.Z(i, j)), b(l.xs[i + 1], l.ys[j], l.Z(i + 1, j)),
          c(l.xs[i], l.ys[j + 1], l.Z(i, j + 1)), e(l.xs[i + 1], l.ys[j + 1], l.Z(i + 1, j + 1));
      tri(a, b, e);
      tri(a, e, c);
    }
  return std::isfinite(best) ? best : -1.0;
}

TEST_CASE("A ray meets a tilted plane lattice at the analytic distance") {
  // z = 0.2 x − 0.1 y + 1: every triangle lies on it
  const Lattice l =
      MakeLattice(41, 31, 0.25, 0.1, [](double x, double y) { return 0.2 * x - 0.1 * y + 1.0; });
  const HeightfieldRay ray(l.xs, l.ys, l.z, 4);
  const Eigen::Vector3d n(-0.2, 0.1, 1.0);  // plane: n · p = 1
  std::mt19937_64 gen(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hits = 0;
  double worst = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::Vector3d o(2.0 + 2 * u(gen), 10.0 + 2 * u(gen), 4.0);
    const Eigen::Vector3d d = Eigen::Vector3d(u(gen), u(gen), -0.2 - std::abs(u(gen))).normalized();
    const double t_exact = (1.0 - n.dot(o)) / n.dot(d);
    const Eigen::Vector3d p = o + t_exact * d;
    const bool inside = p.x() >= l.xs.front() && p.x() <= l.xs.back() && p.y() >= l.ys.front() &&
                        p.y() <= l.ys.back();
    const double t = ray.Cast(o, d, 100.0);
    if (!inside) {
      CHECK(t < 0.0);
      continue;
    }
    REQUIRE(t >= 0.0);
    ++hits;
    worst = std::max(worst, std::abs(t - t_exact));
  }
  CHECK(hits > 1000);
  CHECK(worst < 1e-5);  // float heights
}

TEST_CASE("The grid walk finds the brute-force first hit on rough ground, at every block size") {
  const Lattice l = MakeLattice(61, 45, 0.2, 0.13, [](double x, double y) {
    return 0.8 * std::sin(1.3 * x) * std::cos(0.9 * y) + 0.3 * std::sin(4.1 * x + 2.3 * y);
  });
  std::mt19937_64 gen(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int block : {1, 3, 8, 64}) {
    const HeightfieldRay ray(l.xs, l.ys, l.z, block);
    int hits = 0, misses = 0, disagree = 0;
    for (int k = 0; k < 3000; ++k) {
      // origins inside and outside the lattice's box, above and among the bumps
      const Eigen::Vector3d o(-5.0 + 18.0 * u(gen), 5.0 + 13.0 * u(gen), -0.5 + 3.0 * u(gen));
      const Eigen::Vector3d d = Eigen::Vector3d(n(gen), n(gen), 0.6 * n(gen)).normalized();
      const double t_max = 2.0 + 12.0 * u(gen);
      const double want = BruteForce(l, o, d, t_max);
      const double got = ray.Cast(o, d, t_max);
      (want >= 0 ? hits : misses)++;
      if ((want >= 0) != (got >= 0) || (want >= 0 && std::abs(want - got) > 1e-9)) ++disagree;
    }
    CAPTURE(block);
    CHECK(hits > 400);
    CHECK(misses > 400);
    CHECK(disagree == 0);
  }
}

TEST_CASE("A ray from below the ground passes through it, and t_max bounds the hit") {
  const Lattice l = MakeLattice(11, 11, 1.0, 1.0, [](double, double) { return 0.0; });
  const HeightfieldRay ray(l.xs, l.ys, l.z);
  CHECK(ray.Cast({0.5, 9.5, -1.0}, {0, 0, 1}, 10.0) < 0.0);
  CHECK(ray.Cast({0.5, 9.5, 1.0}, {0, 0, -1}, 10.0) == doctest::Approx(1.0));
  CHECK(ray.Cast({0.5, 9.5, 1.0}, {0, 0, -1}, 0.99) < 0.0);
  // grazing: a horizontal ray just above flat ground never meets it
  CHECK(ray.Cast({-3.5, 8.5, 1e-3}, {1, 0, 0}, 50.0) < 0.0);
}

TEST_CASE("A lattice that is not increasing or not matching its heights is refused") {
  CHECK_THROWS_AS(HeightfieldRay({0.0, 1.0}, {0.0, 1.0}, {0.f, 0.f, 0.f}), std::invalid_argument);
  CHECK_THROWS_AS(HeightfieldRay({0.0, 0.0}, {0.0, 1.0}, {0.f, 0.f, 0.f, 0.f}),
                  std::invalid_argument);
  CHECK_THROWS_AS(HeightfieldRay({0.0, 1.0}, {0.0, 1.0}, {0.f, 0.f, 0.f, 0.f}, 0),
                  std::invalid_argument);
}

}  // namespace
}  // namespace rover::sim
