// The GL-free parts of the camera: intrinsics, poses, validation, convex hulls, tiles and LOD.
#include "sim/render/camera.h"

#include <doctest/doctest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "sim/render/convex_hull.h"
#include "sim/render/terrain_lod.h"
#include "tests/sim/render/terrain_fixtures.h"

namespace rover::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST_CASE("IntrinsicsOf gives the pinhole focal length of the horizontal field of view") {
  CameraSpec c;
  c.width_px = 640, c.height_px = 480, c.horizontal_fov_rad = 90.0 * kDeg;
  const auto k = IntrinsicsOf(c);
  CHECK(k.fx == doctest::Approx(320.0).epsilon(1e-12));
  CHECK(k.fy == doctest::Approx(320.0).epsilon(1e-12));
  CHECK(k.cx == 320.0);
  CHECK(k.cy == 240.0);
}

TEST_CASE("CameraSpec and RenderSettings reject values out of range, naming the field") {
  CameraSpec c;
  CHECK_NOTHROW(c.Validate());
  c.width_px = 2000;
  CHECK_THROWS_WITH_AS(c.Validate(), doctest::Contains("width_px"), std::invalid_argument);
  c = {};
  c.far_m = c.near_m;
  CHECK_THROWS_WITH_AS(c.Validate(), doctest::Contains("far_m"), std::invalid_argument);
  RenderSettings s;
  CHECK_NOTHROW(s.Validate());
  s.sun_direction_W = {1, 0, -0.2};
  CHECK_THROWS_WITH_AS(s.Validate(), doctest::Contains("sun_direction_W"), std::invalid_argument);
  s = {};
  s.tile_cells = 48;
  CHECK_THROWS_WITH_AS(s.Validate(), doctest::Contains("power of two"), std::invalid_argument);
}

TEST_CASE("MastCameraPose puts the optical centre at mast height and pitches the axis down") {
  const auto t = testing::FlatPlane(50, 50, 0.2, 2.5);
  const double yaw = 30.0 * kDeg, pitch = 12.0 * kDeg;
  const Eigen::Isometry3d X_WC = MastCameraPose(t, 4.0, 5.0, yaw, 1.85, pitch);
  CHECK(X_WC.translation().x() == doctest::Approx(4.0));
  CHECK(X_WC.translation().z() == doctest::Approx(2.5 + 1.85));
  const Eigen::Vector3d z_W = X_WC.linear().col(2), x_W = X_WC.linear().col(0);
  CHECK(z_W.z() == doctest::Approx(-std::sin(pitch)).epsilon(1e-12));
  CHECK(std::atan2(z_W.y(), z_W.x()) == doctest::Approx(yaw).epsilon(1e-12));
  CHECK(x_W.z() == doctest::Approx(0.0).scale(1.0));  // image rows stay level
  CHECK(X_WC.linear().determinant() == doctest::Approx(1.0));
  // a point straight ahead on the axis projects to the principal point
  CameraSpec c;
  const auto k = IntrinsicsOf(c);
  const auto uv = ProjectToPixel(k, X_WC, X_WC * Eigen::Vector3d(0, 0, 7.0));
  REQUIRE(uv.has_value());
  CHECK(uv->x() == doctest::Approx(k.cx));
  CHECK(uv->y() == doctest::Approx(k.cy));
  // a point above the axis is higher in the image (smaller v); behind the camera: no pixel
  const auto up =
      ProjectToPixel(k, X_WC, X_WC.translation() + 5.0 * z_W + Eigen::Vector3d(0, 0, 1));
  REQUIRE(up.has_value());
  CHECK(up->y() < k.cy);
  CHECK_FALSE(ProjectToPixel(k, X_WC, X_WC.translation() - z_W).has_value());
}

TEST_CASE("CameraPoseOnBody pans the head about the body's vertical before pitching it down") {
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = Eigen::AngleAxisd(20.0 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WB.translation() = Eigen::Vector3d(1.0, 2.0, 3.0);
  const Eigen::Vector3d p_BC(0.9, 0.0, 1.85);
  const double pitch = 20.0 * kDeg, pan = 60.0 * kDeg;
  const Eigen::Isometry3d fixed = CameraPoseOnBody(X_WB, p_BC, pitch);
  const Eigen::Isometry3d panned = CameraPoseOnBody(X_WB, p_BC, pitch, pan);
  // the optical centre stays on the mast head; the axis turns by the pan, keeps its pitch
  CHECK((panned.translation() - fixed.translation()).norm() == doctest::Approx(0.0).scale(1.0));
  const Eigen::Vector3d z_W = panned.linear().col(2);
  CHECK(std::atan2(z_W.y(), z_W.x()) == doctest::Approx(80.0 * kDeg).epsilon(1e-12));
  CHECK(z_W.z() == doctest::Approx(-std::sin(pitch)).epsilon(1e-12));
  CHECK(panned.linear().col(0).z() == doctest::Approx(0.0).scale(1.0));  // rows stay level
  CHECK(panned.linear().determinant() == doctest::Approx(1.0));
  // a pan of 0 is the fixed camera
  const Eigen::Isometry3d zero = CameraPoseOnBody(X_WB, p_BC, pitch, 0.0);
  CHECK((zero.linear() - fixed.linear()).norm() == doctest::Approx(0.0).scale(1.0));
}

TEST_CASE("ConvexHullTriangles of a box gives 12 outward triangles") {
  const Rock box = testing::BoxRock(1, {0, 0, 0}, 0.5, 0.3, 0.4, 0.1, 0.0);
  const auto tris = ConvexHullTriangles(box.hull_R);
  REQUIRE(tris.size() == 12);
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  for (const auto& p : box.hull_R) centre += p / 8.0;
  double area = 0;
  for (const auto& t : tris) {
    const Eigen::Vector3d n =
        (box.hull_R[t[1]] - box.hull_R[t[0]]).cross(box.hull_R[t[2]] - box.hull_R[t[0]]);
    CHECK(n.dot(box.hull_R[t[0]] - centre) > 0.0);
    area += 0.5 * n.norm();
  }
  CHECK(area == doctest::Approx(2 * (1.0 * 0.6 + 1.0 * 0.5 + 0.6 * 0.5)).epsilon(1e-9));
}

TEST_CASE("ConvexHullTriangles encloses every point of a random cloud") {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<Eigen::Vector3d> pts;
  for (int i = 0; i < 60; ++i) pts.emplace_back(g(rng), 0.6 * g(rng), 0.4 * g(rng));
  const auto tris = ConvexHullTriangles(pts);
  REQUIRE(tris.size() >= 4);
  // Euler: a closed triangulated sphere has 2V − 4 faces over its V hull vertices
  std::vector<bool> used(pts.size(), false);
  for (const auto& t : tris)
    for (int k : t) used[k] = true;
  const auto v = std::count(used.begin(), used.end(), true);
  CHECK(static_cast<long>(tris.size()) == 2 * v - 4);
  for (const auto& t : tris) {
    const Eigen::Vector3d n = (pts[t[1]] - pts[t[0]]).cross(pts[t[2]] - pts[t[0]]).normalized();
    for (const auto& p : pts) CHECK(n.dot(p - pts[t[0]]) <= 1e-9);
  }
  // flat input spans no volume
  std::vector<Eigen::Vector3d> flat{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}};
  CHECK(ConvexHullTriangles(flat).empty());
}

TEST_CASE("Terrain tiles cover the raster and their level errors grow with coarseness") {
  auto t = testing::FlatPlane(100, 70, 0.1, 0.0);
  for (int y = 0; y < 70; ++y)
    for (int x = 0; x < 100; ++x)
      t.height_m[t.grid.Index(x, y)] =
          static_cast<float>(0.3 * std::sin(0.4 * x) * std::cos(0.3 * y));
  const auto tiling = BuildTerrainTiling(t, 16, 0.0);
  CHECK(tiling.levels == 5);
  CHECK(tiling.tiles.size() == 7 * 5);  // ceil(99/16) × ceil(69/16)
  for (const auto& tile : tiling.tiles) {
    CHECK(tile.error_m[0] == 0.0f);
    CHECK(tile.error_m.back() > 0.05f);
    CHECK(tile.box_W.max().x() <= 9.95 + 1e-9);  // no apron: the ground stops at the last centre
  }
  // with an apron, coarse tiles surround the raster and extend past it
  const auto apron = BuildTerrainTiling(t, 16, 50.0);
  Eigen::AlignedBox3d all;
  for (const auto& tile : apron.tiles) all.extend(tile.box_W);
  CHECK(all.min().x() < -49.0);
  CHECK(all.max().y() > 7.0 + 49.0);
  // ...edge to edge: the tile footprints add up to the covered rectangle
  double area = 0;
  for (const auto& tile : apron.tiles) area += tile.box_W.sizes().x() * tile.box_W.sizes().y();
  CHECK(area == doctest::Approx(all.sizes().x() * all.sizes().y()).epsilon(1e-9));
}

TEST_CASE("SelectTiles culls tiles behind the camera and draws far tiles coarser") {
  auto t = testing::FlatPlane(1024, 256, 0.1, 0.0);
  for (int y = 0; y < 256; ++y)
    for (int x = 0; x < 1024; ++x)
      t.height_m[t.grid.Index(x, y)] =
          static_cast<float>(0.2 * std::sin(0.05 * x) + 0.01 * std::sin(0.9 * x + 0.5 * y));
  const auto tiling = BuildTerrainTiling(t, 32, 0.0);
  CameraSpec c;
  const auto k = IntrinsicsOf(c);
  const Eigen::Isometry3d X_WC = MastCameraPose(t, 20.0, 12.8, 0.0, 1.85, 10.0 * kDeg);
  const auto frustum =
      ViewFrustum(X_WC, k.fx, k.fy, k.cx, k.cy, c.width_px, c.height_px, c.near_m, c.far_m);
  const auto draws = SelectTiles(tiling, frustum, X_WC.translation(), k.fx, 0.6);
  REQUIRE(!draws.empty());
  int near_level = -1, far_level = -1;
  for (const auto& d : draws) {
    const auto& box = tiling.tiles[d.tile].box_W;
    CHECK(box.max().x() > 20.0);  // nothing behind the camera
    if (box.min().x() <= 25.0 && box.max().x() >= 25.0 && box.min().y() <= 12.8 &&
        box.max().y() >= 12.8)
      near_level = d.level;
    if (box.min().x() <= 95.0 && box.max().x() >= 95.0 && box.min().y() <= 12.8 &&
        box.max().y() >= 12.8)
      far_level = d.level;
  }
  CHECK(near_level == 0);
  CHECK(far_level > near_level);
  CHECK(draws.size() <= tiling.tiles.size() - 6 * 8);  // 6 × 8 tiles lie behind x = 20 m
}

TEST_CASE("BinRocks sorts each bin's rocks from the largest down") {
  auto t = testing::FlatPlane(200, 200, 0.1, 0.0);
  for (int i = 0; i < 20; ++i)
    t.rocks.push_back(testing::BoxRock(i, {1.0 + 0.9 * i, 3.0 + 0.4 * i, 0.0},
                                       0.05 + 0.01 * (i % 7), 0.1, 0.2, 0.05, 0.1 * i));
  const auto bins = BinRocks(t, 8.0);
  size_t n = 0;
  for (const auto& b : bins) {
    n += b.rocks.size();
    for (size_t k = 1; k < b.diameter_m.size(); ++k) CHECK(b.diameter_m[k - 1] >= b.diameter_m[k]);
    for (int r : b.rocks) CHECK(b.box_W.contains(RockBox(t.rocks[r])));
  }
  CHECK(n == 20);
}

}  // namespace
}  // namespace rover::sim
