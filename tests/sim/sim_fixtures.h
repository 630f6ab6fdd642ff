#pragma once
// Known-geometry terrains for the simulation tests: planes and box rocks built by hand, so every
// expected value is analytic.
#include <cmath>
#include <vector>

#include "sim/terrain/terrain_model.h"

namespace rover::sim::testing {

/// A plane z = z0 + tan(slope)·x over [0, size_x] × [0, size_y] at `res`.
inline TerrainModel PlaneTerrain(double size_x_m, double size_y_m, double slope_deg = 0.0,
                                 double z0_m = 0.0, double res_m = 0.1) {
  TerrainModel t;
  t.spec.size_x_m = size_x_m;
  t.spec.size_y_m = size_y_m;
  t.spec.resolution_m = res_m;
  t.grid.resolution_m = res_m;
  t.grid.size_x = static_cast<int>(std::lround(size_x_m / res_m));
  t.grid.size_y = static_cast<int>(std::lround(size_y_m / res_m));
  t.height_m.resize(t.grid.num_cells());
  t.ground_class.assign(t.grid.num_cells(), 0);
  const double k = std::tan(slope_deg * M_PI / 180.0);
  for (int iy = 0; iy < t.grid.size_y; ++iy)
    for (int ix = 0; ix < t.grid.size_x; ++ix)
      t.height_m[t.grid.Index(ix, iy)] = static_cast<float>(z0_m + k * t.grid.CenterOf(ix, iy).x());
  return t;
}

/// A box rock lx × ly with `height_m` above the ground at its centre and `buried_m` below.
inline Rock BoxRock(int id, const Eigen::Vector3d& center_W, double lx, double ly, double height_m,
                    double buried_m = 0.1, double yaw_rad = 0.0) {
  Rock r;
  r.id = id;
  r.center_W = center_W;
  r.diameter_m = std::sqrt(lx * ly * 4.0 / M_PI);
  r.height_m = height_m;
  r.buried_m = buried_m;
  r.yaw_rad = yaw_rad;
  r.footprint_area_m2 = lx * ly;
  for (double z : {-buried_m, height_m})
    for (double y : {-ly / 2, ly / 2})
      for (double x : {-lx / 2, lx / 2}) r.hull_R.emplace_back(x, y, z);
  r.footprint_R = {{-lx / 2, -ly / 2}, {lx / 2, -ly / 2}, {lx / 2, ly / 2}, {-lx / 2, ly / 2}};
  return r;
}

}  // namespace rover::sim::testing
