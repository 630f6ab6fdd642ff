// RenderTerrainPreview on synthetic terrains: image size for large scenes, north up, where
// things land on the map.
#include "tools/terrain_preview.h"

#include <doctest/doctest.h>

#include <chrono>
#include <cmath>
#include <random>

namespace rover::tools {
namespace {

constexpr double kPi = 3.14159265358979323846;

sim::TerrainModel Synthetic(double sx, double sy, double res) {
  sim::TerrainModel t;
  t.spec.name = "synthetic";
  t.spec.size_x_m = sx;
  t.spec.size_y_m = sy;
  t.spec.resolution_m = res;
  t.spec.start = {5.0, sy / 2, 0.0};
  t.spec.goal_m = {sx - 5.0, sy / 2};
  t.grid = {res, static_cast<int>(std::lround(sx / res)), static_cast<int>(std::lround(sy / res))};
  t.height_m.resize(t.grid.num_cells());
  for (int iy = 0; iy < t.grid.size_y; ++iy)
    for (int ix = 0; ix < t.grid.size_x; ++ix) {
      const auto p = t.grid.CenterOf(ix, iy);
      t.height_m[t.grid.Index(ix, iy)] =
          static_cast<float>(0.5 * std::sin(p.x() / 7.0) * std::cos(p.y() / 5.0) + 0.01 * p.x());
    }
  t.ground_class.assign(t.grid.num_cells(), 0);
  return t;
}

sim::Rock Square(Eigen::Vector2d c, double side) {
  sim::Rock r;
  r.center_W = {c.x(), c.y(), 0.0};
  r.diameter_m = side;
  const double h = side / 2;
  r.footprint_R = {{-h, -h}, {h, -h}, {h, h}, {-h, h}};
  return r;
}

std::array<int, 3> Pixel(const Image8& img, int u, int v) {
  const std::size_t i = (static_cast<std::size_t>(v) * img.width + u) * 3;
  return {img.data[i], img.data[i + 1], img.data[i + 2]};
}

}  // namespace

TEST_CASE("RenderTerrainPreview downsamples a 460 x 100 m scene at 0.1 m to 2400 px, north up") {
  sim::TerrainModel t = Synthetic(460.0, 100.0, 0.1);
  // many small rocks, and one 4 m rock in the north-east corner
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> ux(10.0, 440.0), uy(10.0, 90.0), ud(0.15, 0.8);
  for (int i = 0; i < 30000; ++i) t.rocks.push_back(Square({ux(rng), uy(rng)}, ud(rng)));
  t.rocks.push_back(Square({450.0, 90.0}, 4.0));
  const auto t0 = std::chrono::steady_clock::now();
  const Image8 img = RenderTerrainPreview(t);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  MESSAGE("preview of 4600 x 1000 cells with 30001 rocks drawn in " << seconds << " s");
  // the map is 2400 x 522 px with a 12 px margin on each side; legend and title add height
  CHECK(img.width == 2424);
  CHECK(img.height > 522 + 40);
  CHECK(img.data.size() == static_cast<std::size_t>(img.width) * img.height * 3);
  // map pixel of scene point p: (12 + x·s, 40 + (100 − y)·s), s = 2400 / 460 px/m
  const double s = 2400.0 / 460.0;
  auto at = [&](double x, double y) {
    return Pixel(img, static_cast<int>(12 + x * s), static_cast<int>(40 + (100 - y) * s));
  };
  const std::array<int, 3> rock{24, 20, 18};
  CHECK(at(450.0, 90.0) == rock);  // north-east: upper right
  CHECK(at(450.0, 10.0) != rock);  // its mirror image across the x axis is bare ground
}

TEST_CASE("RenderTerrainPreview keeps small scenes at the minimum size and square pixels") {
  const sim::TerrainModel t = Synthetic(30.0, 60.0, 0.1);
  PreviewOptions options;
  options.vertical_exaggeration = 3.0;
  const Image8 img = RenderTerrainPreview(t, options);
  // 600 cells on the long (y) side → 1200 px, 600 px wide map, canvas at least 1000 px wide
  CHECK(img.width == 1000);
  CHECK(img.height > 1200 + 40);
  // the start (5, 30) is drawn in its colour: map x0 = (1000 − 600) / 2 = 200, 20 px per metre
  const auto start = Pixel(img, 200 + 5 * 20, 40 + 30 * 20);
  CHECK(start == std::array<int, 3>{40, 220, 70});
}

}  // namespace rover::tools
