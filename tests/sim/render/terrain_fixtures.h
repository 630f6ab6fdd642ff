#pragma once
// Hand-built terrains for the camera tests: a flat plane and box-shaped rocks at known poses.
#include <Eigen/Core>
#include <cmath>
#include <numbers>
#include <vector>

#include "sim/terrain/terrain_model.h"

namespace rover::sim::testing {

/// A flat plane of nx × ny cells at `height_m`, uniform grey-brown albedo.
inline TerrainModel FlatPlane(int nx, int ny, double resolution_m, double height_m) {
  TerrainModel t;
  t.grid.resolution_m = resolution_m;
  t.grid.size_x = nx;
  t.grid.size_y = ny;
  t.spec.size_x_m = nx * resolution_m;
  t.spec.size_y_m = ny * resolution_m;
  t.spec.resolution_m = resolution_m;
  t.height_m.assign(static_cast<size_t>(nx) * ny, static_cast<float>(height_m));
  t.ground_class.assign(t.height_m.size(), 0);
  t.albedo_rgb.assign(t.height_m.size() * 3, 150);
  return t;
}

/// A box rock: footprint 2·half_x × 2·half_y, from `buried_m` below the ground to `height_m`.
inline Rock BoxRock(int id, const Eigen::Vector3d& center_W, double half_x, double half_y,
                    double height_m, double buried_m, double yaw_rad) {
  Rock r;
  r.id = id;
  r.center_W = center_W;
  r.yaw_rad = yaw_rad;
  r.height_m = height_m;
  r.buried_m = buried_m;
  r.diameter_m = 2.0 * std::sqrt(half_x * half_y * 4.0 / std::numbers::pi);
  for (double z : {-buried_m, height_m})
    for (double y : {-half_y, half_y})
      for (double x : {-half_x, half_x}) r.hull_R.emplace_back(x, y, z);
  r.footprint_R = {{-half_x, -half_y}, {half_x, -half_y}, {half_x, half_y}, {-half_x, half_y}};
  r.footprint_area_m2 = 4.0 * half_x * half_y;
  return r;
}

}  // namespace rover::sim::testing
