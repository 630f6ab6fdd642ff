#include "sim/hull_planes.h"

#include <doctest/doctest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>

#include "sim/terrain/rock_field.h"

namespace rover::sim {
namespace {

bool Inside(const std::vector<Eigen::Vector4d>& planes, const Eigen::Vector3d& p, double tol) {
  for (const auto& pl : planes)
    if (pl.head<3>().dot(p) + pl.w() > tol) return false;
  return true;
}

TEST_CASE("the planes of a unit cube are its six faces, exactly") {
  std::vector<Eigen::Vector3d> cube;
  for (int i = 0; i < 8; ++i) cube.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  cube.emplace_back(0.5, 0.5, 0.5);  // an interior point changes nothing
  cube.emplace_back(0.5, 0.5, 1.0);  // nor a point in a face
  const auto planes = ConvexHullPlanes(cube);
  REQUIRE(planes.size() == 6);
  for (const auto& pl : planes) {
    CHECK(std::abs(pl.head<3>().norm() - 1.0) < 1e-12);
    // one axis, offset 0 or −1
    const Eigen::Vector3d n = pl.head<3>();
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    // the hull's vertices are single precision: 1e-6 m
    CHECK(std::abs(std::abs(n[axis]) - 1.0) < 1e-6);
    CHECK(std::abs(std::abs(pl.w()) - (n[axis] > 0 ? 1.0 : 0.0)) < 1e-6);
  }
  CHECK(Inside(planes, {0.5, 0.5, 0.5}, 0.0));
  CHECK_FALSE(Inside(planes, {1.01, 0.5, 0.5}, 0.0));
}

TEST_CASE("fewer than four points or a flat set give no planes") {
  CHECK(ConvexHullPlanes({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}).empty());
  CHECK(ConvexHullPlanes({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}).empty());
}

TEST_CASE("every generated rock hull is bounded by its planes and holds all its vertices") {
  // small rocks (rings of coplanar vertices) are where single-precision plane search dropped
  // faces and left the polytope open
  RockSpec spec;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), diameter(0.1, 1.5);
  std::vector<std::vector<Eigen::Vector3d>> rocks;
  for (int i = 0; i < 300; ++i) rocks.push_back(MakeRockShape(diameter(rng), spec, rng).hull_R);
  int checked = 0;
  for (const auto& hull : rocks) {
    const auto planes = ConvexHullPlanes(hull);
    REQUIRE(planes.size() >= 4);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    double radius = 0.0;
    for (const auto& v : hull) mean += v;
    mean /= static_cast<double>(hull.size());
    for (const auto& v : hull) radius = std::max(radius, (v - mean).norm());
    for (const auto& v : hull) CHECK(Inside(planes, v, 1e-9));
    // bounded: points just outside the circumscribed sphere are outside some plane
    for (int k = 0; k < 64; ++k) {
      Eigen::Vector3d d(u(rng), u(rng), u(rng));
      if (d.norm() < 1e-3) continue;
      CHECK_FALSE(Inside(planes, mean + 1.01 * radius * d.normalized(), 0.0));
    }
    ++checked;
  }
  CHECK(checked == 300);
}

}  // namespace
}  // namespace rover::sim
