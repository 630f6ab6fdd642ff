#include "perception/scan_registration.h"

#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "tests/perception/synthetic_scene.h"

namespace rover::perception {
namespace {

using testing::RoundRock;
using testing::SampleGrid;
using testing::SyntheticTerrain;

// gently tilted ground with a scatter of domes from 0.1 to 0.4 m, as on the rocky scenes
SyntheticTerrain RockyGround(std::uint64_t seed = 3) {
  SyntheticTerrain t;
  t.gx = 0.02;
  t.gy = -0.01;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> pos(-7.0, 7.0), radius(0.15, 0.5), height(0.1, 0.4);
  for (int k = 0; k < 40; ++k) t.rocks.push_back({{pos(rng), pos(rng)}, radius(rng), height(rng)});
  t.BuildIndex();
  return t;
}

ElevationMap MapOf(const SyntheticTerrain& t) {
  ElevationMapParams p;
  p.size_m = 16.0;
  p.inpaint_passes = 0;
  ElevationMap map(p);
  // four samples per cell, centred on it (the map reads a cell as its centre's height)
  map.UpdateWorld(SampleGrid(t, {-7.475, -7.475}, {7.5, 7.5}, 0.05), {0.0, 0.0, 1.0});
  return map;
}

// what the odometry believes: the true points moved by its error E
std::vector<Eigen::Vector3f> Believed(const std::vector<Eigen::Vector3f>& truth,
                                      const Eigen::Isometry3d& E) {
  std::vector<Eigen::Vector3f> out;
  for (const auto& p : truth) out.push_back((E * p.cast<double>()).cast<float>());
  return out;
}

Eigen::Isometry3d OdometryError(double dx, double dy, double dz, double dyaw) {
  Eigen::Isometry3d E = Eigen::Isometry3d::Identity();
  E.linear() = Eigen::AngleAxisd(dyaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  E.translation() = Eigen::Vector3d(dx, dy, dz);
  return E;
}

// how far the corrected believed frame is from the truth at a point 5 m out
double ResidualError(const ScanRegistration& r, const Eigen::Isometry3d& E) {
  const Eigen::Isometry3d left = r.correction.Transform() * E;
  double worst = 0.0;
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(5, 0, 0), Eigen::Vector3d(0, 5, 0),
                                  Eigen::Vector3d(-5, -5, 0), Eigen::Vector3d(0, 0, 0)})
    worst = std::max(worst, (left * p - p).norm());
  return worst;
}

TEST_CASE("A scan over rocks placed with a 14 cm, 0.6 degree odometry error is laid back within 1 cm") {
  const SyntheticTerrain t = RockyGround();
  const ElevationMap map = MapOf(t);
  // the scan samples the ground on another lattice than the map (no point sits on a sample)
  const auto truth = SampleGrid(t, {-5.013, -5.027}, {5.0, 5.0}, 0.07);
  const Eigen::Isometry3d E = OdometryError(0.12, -0.07, 0.03, 0.01);
  ScanRegistrationParams p;
  p.odometry_sigma_min_m = 0.2;  // a prior loose enough not to hold the solution back
  p.yaw_sigma_rad = 0.05;
  p.max_step_m = 1.0;  // exact data: the rocks' edges are where the map has them
  p.max_slope_deg = 89.0;  // and their flanks
  const ScanRegistration r = RegisterScan(map, Believed(truth, E), {0.0, 0.0, 0.5}, 0.0, p);
  REQUIRE(r.accepted);
  CHECK(r.reason.empty());
  CHECK(ResidualError(r, E) < 0.01);
  CHECK(r.correction.rotation_rad.z() == doctest::Approx(-0.01).epsilon(0.05));
  CHECK(r.rms_after_m < 0.2 * r.rms_before_m);
  CHECK(r.points_used >= p.min_points);
  CHECK(r.iterations >= 2);
}

TEST_CASE("On a 23 degree slope falling diagonally the ground still matches and lays the scan back") {
  // the slope's own rise over a 0.1 m patch is 0.06 m: a height-span edge test of 0.05 m
  // refused every ground point there
  SyntheticTerrain t = RockyGround();
  t.gx = 0.3;
  t.gy = 0.3;  // |gradient| 0.42: 23 degrees, steepest along the diagonal
  const ElevationMap map = MapOf(t);
  const auto truth = SampleGrid(t, {-5.013, -5.027}, {5.0, 5.0}, 0.07);
  const Eigen::Isometry3d E = OdometryError(0.10, -0.06, 0.02, 0.005);
  ScanRegistrationParams p;
  p.odometry_sigma_min_m = 0.2;
  p.yaw_sigma_rad = 0.05;
  const ScanRegistration r = RegisterScan(map, Believed(truth, E), {0.0, 0.0, 0.5}, 0.0, p);
  REQUIRE(r.accepted);
  CHECK(ResidualError(r, E) < 0.02);
  // most of the scan is ground, and it counts (the rocks' sides do not)
  CHECK(r.points_used > static_cast<int>(0.5 * std::min<std::size_t>(truth.size(), p.max_points)));

  // ground steeper than max_slope_deg is a rock's side: nothing matches, the fix is refused
  SyntheticTerrain steep;
  steep.gx = steep.gy = 0.62;  // 41 degrees
  const ElevationMap steep_map = MapOf(steep);
  const auto steep_scan = SampleGrid(steep, {-5.013, -5.027}, {5.0, 5.0}, 0.07);
  const ScanRegistration refused = RegisterScan(steep_map, steep_scan, {0.0, 0.0, 0.5}, 0.0, p);
  CHECK_FALSE(refused.accepted);
  CHECK(refused.points_used < p.min_points);
}

TEST_CASE("On a level plane the fix corrects the height and keeps the odometry's horizontal position") {
  SyntheticTerrain t;  // flat: nothing tells x or y apart
  const ElevationMap map = MapOf(t);
  const auto truth = SampleGrid(t, {-5.013, -5.027}, {5.0, 5.0}, 0.07);
  const ScanRegistration r =
      RegisterScan(map, Believed(truth, OdometryError(0.1, 0.1, 0.02, 0.0)), {0, 0, 0.5}, 10.0, {});
  REQUIRE(r.accepted);
  CHECK(r.correction.translation_m.z() == doctest::Approx(-0.02).epsilon(0.01));
  CHECK(r.correction.translation_m.head<2>().norm() < 1e-3);
  CHECK(std::abs(r.correction.rotation_rad.z()) < 1e-4);
  // the information says so: the height is known to the millimetre, x not beyond the prior
  CHECK(r.information(2, 2) > 1e6);  // thousands of points at σ 2 cm
  const double prior_xy = 1.0 / std::pow(0.005 + 0.03 * 10.0, 2);
  CHECK(r.information(0, 0) == doctest::Approx(prior_xy).epsilon(1e-6));
}

TEST_CASE("A rock the map has not seen yet does not pull the fix") {
  const SyntheticTerrain mapped = RockyGround();
  const ElevationMap map = MapOf(mapped);
  SyntheticTerrain now = mapped;  // a large boulder the earlier scans did not see
  now.rocks.push_back({{2.5, 1.5}, 1.2, 0.8});
  now.BuildIndex();
  const auto truth = SampleGrid(now, {-5.013, -5.027}, {5.0, 5.0}, 0.07);
  const Eigen::Isometry3d E = OdometryError(-0.06, 0.09, -0.02, -0.004);
  ScanRegistrationParams p;
  p.odometry_sigma_min_m = 0.2;
  p.yaw_sigma_rad = 0.05;
  p.max_step_m = 1.0;  // exact data: the rocks' edges are where the map has them
  p.max_slope_deg = 89.0;  // and their flanks
  const ScanRegistration r = RegisterScan(map, Believed(truth, E), {0.0, 0.0, 0.5}, 0.0, p);
  REQUIRE(r.accepted);
  CHECK(ResidualError(r, E) < 0.01);
}

TEST_CASE("The prior limits what a short drive may correct: a tight prior moves the pose less") {
  const SyntheticTerrain t = RockyGround();
  const ElevationMap map = MapOf(t);
  const auto truth = SampleGrid(t, {-5.013, -5.027}, {5.0, 5.0}, 0.07);
  const auto believed = Believed(truth, OdometryError(0.1, 0.0, 0.0, 0.0));
  ScanRegistrationParams p;
  p.odometry_sigma_min_m = 0.2;
  const double loose = RegisterScan(map, believed, {0, 0, 0.5}, 0.0, p).correction.translation_m.x();
  p.odometry_sigma_min_m = 1e-4;
  const double tight = RegisterScan(map, believed, {0, 0, 0.5}, 0.0, p).correction.translation_m.x();
  CHECK(loose == doctest::Approx(-0.1).epsilon(0.05));
  CHECK(std::abs(tight) < 0.5 * std::abs(loose));
}

TEST_CASE("A turn since the last fix widens the prior: the same scan is corrected further") {
  // a rover that turned on the spot slid sideways unseen by its encoders: no distance driven,
  // so only the turn term lets the fix follow the 10 cm the scan shows
  const SyntheticTerrain t = RockyGround();
  const ElevationMap map = MapOf(t);
  const auto truth = SampleGrid(t, {-5.013, -5.027}, {5.0, 5.0}, 0.07);
  const auto believed = Believed(truth, OdometryError(0.0, 0.1, 0.0, 0.0));
  ScanRegistrationParams p;
  p.odometry_sigma_min_m = 0.002;
  p.odometry_sigma_per_rad_m = 0.1;
  const double still = RegisterScan(map, believed, {0, 0, 0.5}, 0.0, p, 0.0).correction.translation_m.y();
  const double turned = RegisterScan(map, believed, {0, 0, 0.5}, 0.0, p, 1.5).correction.translation_m.y();
  CHECK(std::abs(turned + 0.1) < 0.01);  // σ = 0.152 m: the scan decides
  CHECK(std::abs(still) < 0.6 * std::abs(turned));
  // off: the turn changes nothing
  p.odometry_sigma_per_rad_m = 0.0;
  CHECK(RegisterScan(map, believed, {0, 0, 0.5}, 0.0, p, 1.5).correction.translation_m.y() ==
        doctest::Approx(still));
}

TEST_CASE("An empty map, an empty scan or a scan far off the map is refused with no correction") {
  const SyntheticTerrain t = RockyGround();
  const auto truth = SampleGrid(t, {-5.013, -5.027}, {5.0, 5.0}, 0.07);
  ElevationMapParams mp;
  mp.size_m = 16.0;
  const ElevationMap empty(mp);
  const ScanRegistration a = RegisterScan(empty, truth, {0, 0, 0.5}, 1.0, {});
  CHECK_FALSE(a.accepted);
  CHECK(a.reason.find("too few points") != std::string::npos);
  CHECK(a.correction.translation_m.norm() == 0.0);
  const ElevationMap map = MapOf(t);
  CHECK_FALSE(RegisterScan(map, {}, {0, 0, 0.5}, 1.0, {}).accepted);
  // 1 m above the map: every point is beyond inlier_m
  const ScanRegistration c =
      RegisterScan(map, Believed(truth, OdometryError(0, 0, 1.0, 0)), {0, 0, 0.5}, 1.0, {});
  CHECK_FALSE(c.accepted);
  CHECK(c.correction.Transform().isApprox(Eigen::Isometry3d::Identity()));
}

TEST_CASE("ScanRegistrationParams rejects bad values naming the field") {
  ScanRegistrationParams p;
  p.inlier_m = 0.0;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("inlier_m"), std::invalid_argument);
  p = {};
  p.max_points = 10;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("max_points"), std::invalid_argument);
  p = {};
  p.odometry_sigma_frac = -0.1;
  CHECK_THROWS_WITH_AS(p.Validate(), doctest::Contains("odometry_sigma_frac"),
                       std::invalid_argument);
}

}  // namespace
}  // namespace rover::perception
