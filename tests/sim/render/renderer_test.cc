// The rendered images against the pinhole model: horizon row, rock position, depth, shadows,
// determinism and clear errors. Small images and small terrains keep the binary fast.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "sim/render/camera.h"
#include "sim/render/terrain_lod.h"
#include "tests/sim/render/terrain_fixtures.h"

namespace rover::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// the camera ray through the centre of pixel (i, j), in the world
Eigen::Vector3d RayDirection(const CameraImage& im, int i, int j) {
  const auto& k = im.intrinsics;
  return im.X_WC.linear() * Eigen::Vector3d((i + 0.5 - k.cx) / k.fx, (j + 0.5 - k.cy) / k.fy, 1.0);
}

// ray parameter t (= depth z_C, the direction has z_C = 1) where the ray meets z = h, or +inf
double PlaneHit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double h) {
  if (d.z() >= 0) return std::numeric_limits<double>::infinity();
  return (h - o.z()) / d.z();
}

// ray parameter of the first hit of an oriented box (rock frame slabs), +inf on a miss
double BoxHit(const Rock& rock, const Eigen::Vector3d& o_W, const Eigen::Vector3d& d_W) {
  const Eigen::Isometry3d X_RW = RockPose(rock).inverse();
  const Eigen::Vector3d o = X_RW * o_W, d = X_RW.linear() * d_W;
  Eigen::AlignedBox3d box;
  for (const auto& p : rock.hull_R) box.extend(p);
  double t0 = 0, t1 = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-15) {
      if (o[a] < box.min()[a] || o[a] > box.max()[a])
        return std::numeric_limits<double>::infinity();
      continue;
    }
    double ta = (box.min()[a] - o[a]) / d[a], tb = (box.max()[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
  }
  return t0 <= t1 ? t0 : std::numeric_limits<double>::infinity();
}

double Luma(const CameraImage& im, int i, int j) {
  const auto* p = &im.rgb[3 * (static_cast<size_t>(j) * im.width + i)];
  return 0.3 * p[0] + 0.59 * p[1] + 0.11 * p[2];
}

RenderSettings PlainSettings() {
  RenderSettings s;
  s.apron_m = 0.0;  // the plane ends at its last cell centre
  s.shadow_map_size_px = 512;
  return s;
}

CameraSpec SmallCamera() {
  CameraSpec c;
  c.width_px = 160, c.height_px = 120;
  c.with_depth = true;
  return c;
}

TEST_CASE("Without OSMesa MakeRenderer fails clearly; with it, the context reports GL 4.5") {
  const auto t = testing::FlatPlane(20, 20, 0.5, 0.0);
  if (!kHasOsmesa) {
    CHECK_THROWS_WITH_AS(MakeRenderer(t), doctest::Contains("ROVER_WITH_OSMESA"),
                         std::runtime_error);
    return;
  }
  auto r = MakeRenderer(t, PlainSettings());
  CHECK(r->scene_stats().context_s > 0.0);
  CHECK(r->scene_stats().tiles > 0);
}

TEST_CASE("The horizon of a flat plane is where the pinhole model puts its far edge") {
  if (!kHasOsmesa) return;
  const double h0 = 3.0, res = 0.4;
  const auto t = testing::FlatPlane(200, 200, res, h0);
  auto renderer = MakeRenderer(t, PlainSettings());
  const double x_cam = 2.0, far_edge_x = (200 - 0.5) * res;
  for (double pitch_deg : {0.0, 10.0, -5.0}) {
    CAPTURE(pitch_deg);
    const auto X_WC = MastCameraPose(t, x_cam, 40.0, 0.0, 1.85, pitch_deg * kDeg);
    const auto im = renderer->Render(X_WC, SmallCamera());
    // the edge straight ahead: depression angle atan(h / D) below the horizontal
    const double alpha = std::atan2(1.85, far_edge_x - x_cam);
    const double v_edge = im.intrinsics.cy + im.intrinsics.fy * std::tan(alpha - pitch_deg * kDeg);
    for (int i : {60, 80, 100}) {
      int first = -1;
      for (int j = 0; j < im.height && first < 0; ++j)
        if (std::isfinite(im.depth_m[static_cast<size_t>(j) * im.width + i])) first = j;
      REQUIRE(first >= 0);
      CHECK(std::abs(first + 0.5 - v_edge) <= 2.0);
      // above it the dusty sky, below it the ground: different colours
      if (first > 3) CHECK(std::abs(Luma(im, i, first - 3) - Luma(im, i, first + 3)) > 1.0);
    }
  }
}

TEST_CASE("Plane depth matches the analytic ray-plane distance within 1 %") {
  if (!kHasOsmesa) return;
  const double h0 = -1.5;
  const auto t = testing::FlatPlane(150, 150, 0.4, h0);
  auto renderer = MakeRenderer(t, PlainSettings());
  const auto X_WC = MastCameraPose(t, 10.0, 30.0, 0.4, 1.85, 20.0 * kDeg);
  const auto im = renderer->Render(X_WC, SmallCamera());
  int checked = 0;
  double worst = 0;
  for (int j = 0; j < im.height; ++j)
    for (int i = 0; i < im.width; ++i) {
      const Eigen::Vector3d d = RayDirection(im, i, j);
      const double z = PlaneHit(X_WC.translation(), d, h0);
      const Eigen::Vector3d p = X_WC.translation() + z * d;
      if (!std::isfinite(z) || p.x() < 1 || p.y() < 1 || p.x() > 58 || p.y() > 58) continue;
      worst = std::max(worst, std::abs(im.depth_m[static_cast<size_t>(j) * im.width + i] - z) / z);
      ++checked;
    }
  CHECK(checked > im.width * im.height / 3);
  CHECK(worst <= 0.01);
}

TEST_CASE("A rock appears where the projection says: mask centroid within 3 px") {
  if (!kHasOsmesa) return;
  const double h0 = 0.0;
  auto t = testing::FlatPlane(200, 200, 0.2, h0);
  const Rock rock = testing::BoxRock(7, {12.0, 21.0, h0}, 0.35, 0.25, 0.5, 0.1, 0.3);
  t.rocks.push_back(rock);
  auto renderer = MakeRenderer(t, PlainSettings());
  const auto X_WC = MastCameraPose(t, 4.0, 20.0, 0.0, 1.85, 8.0 * kDeg);
  const auto im = renderer->Render(X_WC, SmallCamera());
  // expected mask: pixel rays that meet the box before the ground (brute-force ray casting)
  double eu = 0, ev = 0, ru = 0, rv = 0;
  int en = 0, rn = 0, agree = 0;
  for (int j = 0; j < im.height; ++j)
    for (int i = 0; i < im.width; ++i) {
      const Eigen::Vector3d d = RayDirection(im, i, j);
      const double t_ground = PlaneHit(X_WC.translation(), d, h0);
      const bool expected = BoxHit(rock, X_WC.translation(), d) < t_ground;
      const bool rendered = im.depth_m[static_cast<size_t>(j) * im.width + i] < t_ground - 0.02;
      if (expected) eu += i + 0.5, ev += j + 0.5, ++en;
      if (rendered) ru += i + 0.5, rv += j + 0.5, ++rn;
      agree += expected == rendered;
    }
  REQUIRE(en > 50);
  REQUIRE(rn > 0);
  const auto p = ProjectToPixel(im.intrinsics, X_WC, rock.center_W + Eigen::Vector3d(0, 0, 0.25));
  REQUIRE(p.has_value());
  CAPTURE(*p);
  CHECK(std::abs(ru / rn - eu / en) <= 3.0);
  CHECK(std::abs(rv / rn - ev / en) <= 3.0);
  CHECK(std::abs(rn - en) <= 0.15 * en);
  CHECK(agree >= im.width * im.height - 0.15 * en);
  // and the box's projected centre is inside the rendered rock
  CHECK(std::abs(ru / rn - p->x()) <= 6.0);
}

TEST_CASE("A rock casts a shadow away from the sun, and none with shadows off") {
  if (!kHasOsmesa) return;
  auto t = testing::FlatPlane(200, 200, 0.2, 0.0);
  t.rocks.push_back(testing::BoxRock(1, {10.0, 20.0, 0.0}, 0.3, 0.3, 0.6, 0.1, 0.0));
  RenderSettings s = PlainSettings();
  s.sun_direction_W = {0.0, 1.0, 0.8};  // from the north: the shadow falls south (image right)
  s.detail_texture = false;
  const auto X_WC = MastCameraPose(t, 4.0, 20.0, 0.0, 1.85, 12.0 * kDeg);
  // ground in the shadow (0.75 m long south of the rock) and mirrored north of it, both lit
  // by the same sun angle
  const Eigen::Vector3d shade_W(10.0, 20.0 - 0.3 - 0.3, 0.0), lit_W(10.0, 20.0 + 0.3 + 0.3, 0.0);
  for (bool shadows : {true, false}) {
    CAPTURE(shadows);
    s.shadows = shadows;
    auto renderer = MakeRenderer(t, s);
    const auto im = renderer->Render(X_WC, SmallCamera());
    const auto ps = ProjectToPixel(im.intrinsics, X_WC, shade_W);
    const auto pl = ProjectToPixel(im.intrinsics, X_WC, lit_W);
    REQUIRE(ps.has_value());
    REQUIRE(pl.has_value());
    const double shade = Luma(im, static_cast<int>(ps->x()), static_cast<int>(ps->y()));
    const double lit = Luma(im, static_cast<int>(pl->x()), static_cast<int>(pl->y()));
    if (shadows)
      CHECK(shade < 0.75 * lit);
    else
      CHECK(shade == doctest::Approx(lit).epsilon(0.05));
  }
}

TEST_CASE("The same scene and pose give the same bytes, from one renderer or two") {
  if (!kHasOsmesa) return;
  auto t = testing::FlatPlane(120, 120, 0.25, 0.0);
  for (int y = 0; y < 120; ++y)
    for (int x = 0; x < 120; ++x)
      t.height_m[t.grid.Index(x, y)] =
          static_cast<float>(0.4 * std::sin(0.11 * x) * std::cos(0.07 * y));
  for (int i = 0; i < 12; ++i)
    t.rocks.push_back(testing::BoxRock(i, {8.0 + 1.5 * i, 12.0 + 0.7 * (i % 5), 0.0}, 0.2, 0.15,
                                       0.3, 0.1, 0.4 * i));
  const auto X_WC = MastCameraPose(t, 3.0, 15.0, 0.1, 1.85, 10.0 * kDeg);
  auto a = MakeRenderer(t);
  const auto first = a->Render(X_WC, SmallCamera());
  CameraSpec other = SmallCamera();
  other.width_px = 96;
  a->Render(X_WC, other);  // a different size in between
  const auto second = a->Render(X_WC, SmallCamera());
  auto b = MakeRenderer(t);
  const auto third = b->Render(X_WC, SmallCamera());
  CHECK(first.rgb == second.rgb);
  CHECK(first.rgb == third.rgb);
  CHECK(first.depth_m == third.depth_m);
  CHECK(a->last_stats().rocks > 0);
}

TEST_CASE("The shadow map is reused only for the same light volume, with the same bytes") {
  if (!kHasOsmesa) return;
  auto t = testing::FlatPlane(160, 160, 0.2, 0.0);
  for (int i = 0; i < 8; ++i)
    t.rocks.push_back(
        testing::BoxRock(i, {8.0 + 2.0 * i, 14.0 + (i % 3), 0.0}, 0.3, 0.2, 0.5, 0.1, 0.3 * i));
  const auto X_A = MastCameraPose(t, 3.0, 16.0, 0.0, 1.85, 12.0 * kDeg);
  const auto X_B = MastCameraPose(t, 4.0, 16.0, 0.1, 1.85, 12.0 * kDeg);
  auto r = MakeRenderer(t, PlainSettings());
  const auto a1 = r->Render(X_A, SmallCamera());
  CHECK_FALSE(r->last_stats().shadow_map_reused);
  CHECK(r->last_stats().shadow_triangles > 0);
  // the same pose again: the fitted light volume is the same, so is the map
  const auto a2 = r->Render(X_A, SmallCamera());
  CHECK(r->last_stats().shadow_map_reused);
  CHECK(r->last_stats().shadow_triangles == 0);
  CHECK(a1.rgb == a2.rgb);
  // another pose: a new map, the same bytes as a renderer that never saw pose A
  const auto b1 = r->Render(X_B, SmallCamera());
  CHECK_FALSE(r->last_stats().shadow_map_reused);
  auto fresh = MakeRenderer(t, PlainSettings());
  CHECK(fresh->Render(X_B, SmallCamera()).rgb == b1.rgb);
}

TEST_CASE("Profiling counts the fragments of each pass without changing the image") {
  if (!kHasOsmesa) return;
  auto t = testing::FlatPlane(120, 120, 0.25, 0.0);
  t.rocks.push_back(testing::BoxRock(1, {9.0, 15.0, 0.0}, 0.4, 0.4, 0.6, 0.1, 0.2));
  const auto X_WC = MastCameraPose(t, 3.0, 15.0, 0.0, 1.85, 10.0 * kDeg);
  auto r = MakeRenderer(t, PlainSettings());
  const auto plain = r->Render(X_WC, SmallCamera());
  CHECK(r->last_stats().terrain_pass.fragments == 0);
  auto q = MakeRenderer(t, PlainSettings());
  q->set_profiling(true);
  const auto profiled = q->Render(X_WC, SmallCamera());
  const auto& s = q->last_stats();
  CHECK(profiled.rgb == plain.rgb);
  // the sky triangle covers the whole image; terrain and rock fragments at least where they show
  CHECK(s.sky_pass.fragments >= 160 * 120);
  CHECK(s.terrain_pass.fragments > 160 * 120 / 3);
  CHECK(s.rock_pass.fragments > 0);
  CHECK(s.shadow_pass.fragments > 0);
  CHECK(s.terrain_pass.s > 0.0);
}

TEST_CASE("A camera larger than 1280 × 960 is refused by Render, naming the field") {
  if (!kHasOsmesa) return;
  auto r = MakeRenderer(testing::FlatPlane(20, 20, 0.5, 0.0), PlainSettings());
  CameraSpec c = SmallCamera();
  c.width_px = 4096;
  CHECK_THROWS_WITH_AS(r->Render(Eigen::Isometry3d::Identity(), c), doctest::Contains("width_px"),
                       std::invalid_argument);
  c.width_px = 160, c.height_px = 2000;
  CHECK_THROWS_WITH_AS(r->Render(Eigen::Isometry3d::Identity(), c), doctest::Contains("height_px"),
                       std::invalid_argument);
  // and the renderer still works afterwards
  c.height_px = 120;
  CHECK(r->Render(MastCameraPose(testing::FlatPlane(20, 20, 0.5, 0.0), 2, 5, 0, 1.85, 0.2), c)
            .rgb.size() == 160u * 120u * 3u);
}

TEST_CASE("A raster beyond the texture limit or the memory budget is refused with a clear error") {
  if (!kHasOsmesa) return;
  const auto wide = testing::FlatPlane(20000, 4, 0.1, 0.0);
  CHECK_THROWS_WITH_AS(MakeRenderer(wide), doctest::Contains("texture limit"), std::runtime_error);
  RenderSettings s;
  s.max_scene_memory_mb = 16;
  const auto big = testing::FlatPlane(1500, 1500, 0.1, 0.0);
  CHECK_THROWS_WITH_AS(MakeRenderer(big, s), doctest::Contains("max_scene_memory_mb"),
                       std::runtime_error);
  CHECK_THROWS_AS(MakeRenderer(TerrainModel{}), std::invalid_argument);
}

}  // namespace
}  // namespace rover::sim
