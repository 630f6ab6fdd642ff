// Lidar and depth camera against known geometry: a plane and a box give analytic ranges.
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "sim/depth_camera.h"
#include "sim/lidar.h"
#include "sim/world.h"
#include "tests/sim/sim_fixtures.h"

namespace rover::sim {
namespace {

using testing::BoxRock;
using testing::PlaneTerrain;

Eigen::Isometry3d PoseAt(double x, double y, double yaw = 0.0) {
  return Eigen::Translation3d(x, y, 0.0) * Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
         Eigen::Isometry3d::Identity();
}

TEST_CASE("Lidar ranges on a flat plane match h / sin(-elevation) within 1 cm") {
  const TerrainModel t = PlaneTerrain(60, 60, 0.0, 0.0);
  const World world(t, RoverModel{}, WorldParams{}, {30, 30, 0});
  LidarSpec spec;
  spec.range_noise_m = 0.0;
  spec.mount.p_R_m = {0.0, 0.0, 1.75};
  std::mt19937_64 rng(1);
  const PointCloud scan = ScanLidar(world, spec, PoseAt(30, 30), 0.0, rng);
  REQUIRE(static_cast<int>(scan.points_L.size()) == spec.num_rays());
  const std::vector<Eigen::Vector3f> dirs = LidarDirections(spec);
  int checked = 0, misses_up = 0;
  double worst = 0.0;
  for (int i = 0; i < spec.num_rays(); ++i) {
    const double sin_el = dirs[i].z();
    const double expected = sin_el < 0 ? 1.75 / -sin_el : -1.0;
    const double horizontal = expected * std::sqrt(1.0 - sin_el * sin_el);
    if (expected > 0 && expected < spec.max_range_m - 0.1 && horizontal < 29.0) {
      REQUIRE(scan.hit[i] == 1);
      worst = std::max(worst, std::abs(scan.ranges_m[i] - expected));
      // the point in the world lies on the plane
      const Eigen::Vector3d p_W = scan.X_WL * scan.points_L[i].cast<double>();
      CHECK(std::abs(p_W.z()) < 0.01);
      ++checked;
    } else if (sin_el >= 0) {
      CHECK(scan.hit[i] == 0);
      CHECK(scan.ranges_m[i] == doctest::Approx(spec.max_range_m));
      ++misses_up;
    }
  }
  MESSAGE("plane: " << checked << " rays checked, worst range error " << worst * 1000 << " mm");
  CHECK(checked > spec.num_rays() / 2);
  CHECK(misses_up > 0);
  CHECK(worst < 0.01);
}

TEST_CASE("Lidar ranges on a box face match d / cos(azimuth) within 1 cm") {
  TerrainModel t = PlaneTerrain(40, 20);
  t.rocks.push_back(BoxRock(3, {25.0, 10.0, 0.0}, 2.0, 4.0, 1.5, 0.2));
  const World world(t, RoverModel{}, WorldParams{}, {5, 10, 0});
  LidarSpec spec;
  spec.range_noise_m = 0.0;
  spec.beams = 1;
  spec.min_elevation_deg = spec.max_elevation_deg = 0.0;
  spec.azimuth_samples = 3600;
  spec.mount.p_R_m = {0.0, 0.0, 0.8};
  std::mt19937_64 rng(1);
  const PointCloud scan = ScanLidar(world, spec, PoseAt(15, 10), 0.0, rng);
  const double d = 24.0 - 15.0;  // face at x = 24
  int checked = 0;
  double worst = 0.0;
  for (int a = 0; a < spec.azimuth_samples; ++a) {
    const double az = 2 * M_PI * a / spec.azimuth_samples;
    if (std::cos(az) <= 0) continue;
    const double y_hit = d * std::tan(az);
    if (std::abs(y_hit) > 1.9) continue;  // stay off the edges
    REQUIRE(scan.hit[a] == 1);
    worst = std::max(worst, std::abs(scan.ranges_m[a] - d / std::cos(az)));
    ++checked;
  }
  MESSAGE("box: " << checked << " rays checked, worst range error " << worst * 1000 << " mm");
  CHECK(checked > 100);
  CHECK(worst < 0.01);
}

TEST_CASE(
    "Depth camera depths on a plane and on a box face match the analytic values within 1 cm") {
  TerrainModel t = PlaneTerrain(40, 20);
  t.rocks.push_back(BoxRock(4, {14.0, 10.0, 0.0}, 1.0, 6.0, 3.0, 0.2));
  const World world(t, RoverModel{}, WorldParams{}, {5, 10, 0});
  DepthCameraSpec spec;
  spec.noise_const_m = spec.noise_quad_per_m = 0.0;
  spec.width_px = 160;
  spec.height_px = 120;
  std::mt19937_64 rng(1);

  SUBCASE("looking down at the plane") {
    spec.mount = {{0.0, 0.0, 1.85}, 180.0, 25.0};  // looking back, away from the box
    const DepthImage img = RenderDepth(world, spec, PoseAt(10, 10), 0.0, rng);
    const std::vector<Eigen::Vector3f> dirs = DepthDirections(spec);
    int checked = 0;
    double worst = 0.0;
    for (int i = 0; i < spec.num_rays(); ++i) {
      const Eigen::Vector3d d_W = img.cloud.X_WL.linear() * dirs[i].cast<double>();
      if (d_W.z() > -1e-3) continue;
      const double t_hit = 1.85 / -d_W.z();
      const double z_expected = t_hit * dirs[i].z();
      const Eigen::Vector3d p_W = img.cloud.X_WL.translation() + t_hit * d_W;
      if (z_expected > spec.max_range_m - 0.1 || p_W.x() < 0.5 || std::abs(p_W.y() - 10) > 9.5)
        continue;
      REQUIRE(img.depth_m[i] > 0.0f);
      worst = std::max(worst, std::abs(img.depth_m[i] - z_expected));
      ++checked;
    }
    MESSAGE("depth on plane: " << checked << " px, worst " << worst * 1000 << " mm");
    CHECK(checked > spec.num_rays() / 2);
    CHECK(worst < 0.01);
  }
  SUBCASE("looking straight at the box face") {
    spec.mount = {{0.0, 0.0, 1.0}, 0.0, 0.0};
    const DepthImage img = RenderDepth(world, spec, PoseAt(10, 10), 0.0, rng);
    // the face x = 13.5 is 3.5 m ahead: depth is 3.5 for every pixel that sees it
    const double face_z = 13.5 - 10.0;
    int checked = 0;
    double worst = 0.0;
    for (int v = 0; v < spec.height_px; ++v) {
      for (int u = 0; u < spec.width_px; ++u) {
        const double x = (u + 0.5 - img.cx_px) / img.fx_px * face_z;  // right
        const double y = (v + 0.5 - img.cy_px) / img.fy_px * face_z;  // down
        if (std::abs(x) > 2.8 || y > 0.9 || y < -1.9) continue;       // inside the face
        const float z = img.depth_m[v * spec.width_px + u];
        REQUIRE(z > 0.0f);
        worst = std::max(worst, std::abs(z - face_z));
        ++checked;
      }
    }
    MESSAGE("depth on box: " << checked << " px, worst " << worst * 1000 << " mm");
    CHECK(checked > 1000);
    CHECK(worst < 0.01);
  }
}

TEST_CASE("The batched ray caster agrees with Bullet's rayTest and does not depend on threads") {
  // rough terrain with rocks
  TerrainModel t = PlaneTerrain(50, 50);
  for (int iy = 0; iy < t.grid.size_y; ++iy)
    for (int ix = 0; ix < t.grid.size_x; ++ix)
      t.height_m[t.grid.Index(ix, iy)] =
          static_cast<float>(0.6 * std::sin(0.31 * ix * 0.1) * std::cos(0.23 * iy * 0.1));
  std::mt19937_64 gen(7);
  std::uniform_real_distribution<double> u(5.0, 45.0);
  for (int k = 0; k < 40; ++k) {
    const Eigen::Vector2d c(u(gen), u(gen));
    t.rocks.push_back(BoxRock(k, {c.x(), c.y(), t.HeightAt(c)}, 0.8, 0.5, 0.6, 0.2, u(gen)));
  }
  WorldParams params;
  params.tile_cells = 32;  // many tiles: the walk crosses tile borders
  const World world(t, RoverModel{}, params, {25, 25, 0});
  std::vector<Eigen::Vector3f> dirs;
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 20000; ++i) {
    Eigen::Vector3d d(n(gen), n(gen), -std::abs(n(gen)) * 0.3);
    dirs.push_back(d.normalized().cast<float>());
  }
  const Eigen::Vector3d o(25.3, 24.1, 2.0);
  std::vector<float> mine1, mine2, bullet;
  world.CastRays(o, dirs, 40.0, 1, &mine1);
  world.CastRays(o, dirs, 40.0, 2, &mine2);
  world.CastRaysBullet(o, dirs, 40.0, 2, &bullet);
  CHECK(mine1 == mine2);
  // every batched hit lies on the exact geometry: a rock's box surface or the ground
  auto off_geometry = [&](const Eigen::Vector3d& p) {
    double best = std::abs(p.z() - t.HeightAt(p.head<2>()));
    for (const Rock& rk : t.rocks) {
      const Eigen::Vector3d q =
          Eigen::AngleAxisd(-rk.yaw_rad, Eigen::Vector3d::UnitZ()) * (p - rk.center_W);
      const double d =
          std::max({std::abs(q.x()) - 0.4, std::abs(q.y()) - 0.25, q.z() - 0.6, -0.2 - q.z()});
      best = std::min(best, std::abs(d));
    }
    return best;
  };
  int hits = 0, agree = 0;
  double worst = 0.0;
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    if (mine1[i] >= 0) {
      ++hits;
      worst = std::max(worst, off_geometry(o + dirs[i].cast<double>() * mine1[i]));
    }
    agree += ((mine1[i] >= 0) == (bullet[i] >= 0)) &&
             (mine1[i] < 0 || std::abs(mine1[i] - bullet[i]) < 0.03);
  }
  // Bullet's convex-hull ray test is approximate (sub-simplex cast, 2 cm margin): it may hit a
  // few centimetres early near rock edges
  MESSAGE(hits << " hits of " << dirs.size() << ", worst distance off the geometry " << worst * 1000
               << " mm; Bullet agrees within 3 cm on " << agree);
  CHECK(hits > 10000);
  CHECK(worst < 0.002);
  CHECK(agree > 0.995 * dirs.size());
}

}  // namespace
}  // namespace rover::sim
