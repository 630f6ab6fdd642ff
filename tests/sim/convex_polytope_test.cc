#include "sim/convex_polytope.h"

#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

namespace rover::sim {
namespace {

// a box of half sizes h, rotated by yaw and pitch about its centre c
struct Box {
  Eigen::Vector3d c, h;
  Eigen::Matrix3d R;
  std::vector<Eigen::Vector3d> Corners() const {
    std::vector<Eigen::Vector3d> out;
    for (int k = 0; k < 8; ++k)
      out.push_back(c + R * Eigen::Vector3d(k & 1 ? h.x() : -h.x(), k & 2 ? h.y() : -h.y(),
                                            k & 4 ? h.z() : -h.z()));
    return out;
  }
  double Distance(const Eigen::Vector3d& p) const {
    const Eigen::Vector3d q = R.transpose() * (p - c);
    return (q.cwiseAbs() - h).cwiseMax(0.0).norm();
  }
};

// the first s in [0, 1] with distance(from + s (to − from)) ≤ r, by dense sampling and bisection
// (the distance to a convex solid is convex along a line), or −1
template <class Dist>
double FirstTouch(const Dist& dist, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                  double r) {
  const int n = 4000;
  auto f = [&](double s) { return dist(from + s * (to - from)) - r; };
  if (f(0.0) <= 0.0) return 0.0;
  for (int k = 1; k <= n; ++k) {
    double hi = static_cast<double>(k) / n;
    if (f(hi) > 0.0) continue;
    double lo = static_cast<double>(k - 1) / n;
    for (int it = 0; it < 60; ++it) {
      const double mid = 0.5 * (lo + hi);
      (f(mid) <= 0.0 ? hi : lo) = mid;
    }
    return hi;
  }
  return -1.0;
}

TEST_CASE(
    "A sphere swept past a rotated box touches it where the box's distance equals the radius") {
  std::mt19937_64 gen(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hits = 0, misses = 0, disagree = 0;
  double worst = 0.0;
  for (int k = 0; k < 400; ++k) {
    Box box;
    box.c = Eigen::Vector3d(u(gen), u(gen), u(gen));
    box.h = Eigen::Vector3d(0.3 + 0.2 * u(gen), 0.25 + 0.15 * u(gen), 0.2 + 0.1 * u(gen));
    box.R = (Eigen::AngleAxisd(3.0 * u(gen), Eigen::Vector3d::UnitZ()) *
             Eigen::AngleAxisd(0.5 * u(gen), Eigen::Vector3d::UnitY()))
                .toRotationMatrix();
    const ConvexPolytope poly = ConvexPolytope::FromPoints(box.Corners());
    REQUIRE(poly.vertices.size() == 8);
    // the hull may split a face that rounding left not quite planar: 12 edges or more
    REQUIRE(poly.edges.size() >= 12);
    const double r = 0.3;
    const Eigen::Vector3d from = box.c + 1.5 * Eigen::Vector3d(u(gen), u(gen), u(gen)).normalized();
    const Eigen::Vector3d to = box.c + 1.5 * Eigen::Vector3d(u(gen), u(gen), u(gen));
    if (box.Distance(from) <= r) continue;
    SphereSweep sweep(from, to, r);
    poly.Sweep(&sweep, from, to, r);
    const double want =
        FirstTouch([&](const Eigen::Vector3d& p) { return box.Distance(p); }, from, to, r);
    (want >= 0 ? hits : misses)++;
    if ((want >= 0) != sweep.hit()) {
      ++disagree;
      continue;
    }
    if (want < 0) continue;
    worst = std::max(worst, std::abs(sweep.fraction() - want) * (to - from).norm());
    // the contact lies on the box's surface, the normal points from it to the sphere's centre
    CHECK(box.Distance(sweep.point()) < 1e-9);
    const Eigen::Vector3d centre = from + sweep.fraction() * (to - from);
    CHECK((centre - sweep.point()).norm() == doctest::Approx(r).epsilon(1e-6));
    CHECK(sweep.normal().dot((centre - sweep.point()).normalized()) > 1.0 - 1e-9);
  }
  MESSAGE(hits << " touching sweeps, " << misses << " missing; worst " << worst * 1e3 << " mm");
  CHECK(hits > 60);
  CHECK(misses > 60);
  CHECK(disagree == 0);
  CHECK(worst < 1e-6);
}

TEST_CASE("The plane rejection of a polytope sweep never changes its result") {
  std::mt19937_64 gen(9);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int hits = 0;
  for (int k = 0; k < 300; ++k) {
    std::vector<Eigen::Vector3d> pts;
    for (int i = 0; i < 14; ++i)
      pts.push_back(Eigen::Vector3d(0.4 * n(gen), 0.3 * n(gen), 0.2 * n(gen)));
    const ConvexPolytope poly = ConvexPolytope::FromPoints(pts);
    REQUIRE_FALSE(poly.empty());
    // Euler: V − E + F = 2 with F the faces, and the fan gives F + Σ(face sides − 3) triangles,
    // so every edge is once in the list: 2 E = 3 T (each fan triangle has 3 sides, internal
    // diagonals counted twice, hull edges once per face pair)
    CHECK(static_cast<int>(poly.vertices.size()) - static_cast<int>(poly.edges.size()) +
              static_cast<int>(poly.triangles.size()) -
              (static_cast<int>(poly.triangles.size()) - static_cast<int>(poly.planes.size())) ==
          2);
    const Eigen::Vector3d from(2.0 * u(gen), 2.0 * u(gen), 1.5),
        to(2.0 * u(gen), 2.0 * u(gen), -1.0);
    SphereSweep fast(from, to, 0.3), all(from, to, 0.3);
    poly.Sweep(&fast, from, to, 0.3);
    for (const auto& t : poly.triangles)
      all.Face(poly.vertices[t[0]], poly.vertices[t[1]], poly.vertices[t[2]]);
    for (const auto& e : poly.edges) all.Edge(poly.vertices[e[0]], poly.vertices[e[1]]);
    for (const auto& v : poly.vertices) all.Vertex(v);
    CHECK(fast.hit() == all.hit());
    if (!all.hit()) continue;
    ++hits;
    CHECK(fast.fraction() == all.fraction());
  }
  CHECK(hits > 50);
}

TEST_CASE("Points that span no volume give an empty polytope") {
  CHECK(ConvexPolytope::FromPoints({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}).empty());
  CHECK(ConvexPolytope::FromPoints({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}).empty());
}

}  // namespace
}  // namespace rover::sim
