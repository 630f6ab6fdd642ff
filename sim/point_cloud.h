#pragma once
/// PointCloud: what a ray-cast range sensor hands to perception. Plain Eigen/std, one entry per
/// ray (hits and misses alike, in the sensor's scan order), so a consumer can also use the
/// misses as free space:
///   - points_L[i]: the measured point in the sensor frame L, metres (noise included). For a
///     ray without a return (hit[i] == 0) it is the ray direction × max_range_m.
///   - ranges_m[i]: the measured range along the ray, metres; max_range_m for a miss.
///   - hit[i]: 1 = return, 0 = no return (nothing within [min, max] range).
///   - X_WL: the sensor frame in the world at the scan time (the TRUE pose; a consumer that
///     navigates on the estimate replaces it with X_WR_est · X_RL).
/// World points: p_W = X_WL * points_L[i].cast<double>().
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <vector>

namespace rover::sim {

struct PointCloud {
  double t_s{0.0};
  Eigen::Isometry3d X_WL{Eigen::Isometry3d::Identity()};
  double max_range_m{0.0};
  std::vector<Eigen::Vector3f> points_L;
  std::vector<float> ranges_m;
  std::vector<std::uint8_t> hit;

  int num_hits() const {
    int n = 0;
    for (auto h : hit) n += h;
    return n;
  }
};

}  // namespace rover::sim
