#pragma once
/// 3D lidar by ray casting in a sim::World. Rays: beam b (0 = lowest) at elevation
/// min + b·(max − min)/(beams − 1), azimuth column a at a·360°/azimuth_samples counter-clockwise
/// from the sensor's x axis; ray i = b·azimuth_samples + a. Range noise is Gaussian with σ =
/// range_noise_m, drawn from the caller's generator in ray order after the cast (so the result
/// does not depend on the number of threads). Returns closer than min_range_m are misses.
#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "sim/point_cloud.h"
#include "sim/rover_model.h"
#include "sim/world.h"

namespace rover::sim {

/// Unit ray directions in the sensor frame, in scan order.
std::vector<Eigen::Vector3f> LidarDirections(const LidarSpec& spec);

/// One full scan from the rover pose X_WR (the sensor sits at X_WR · spec.mount.Transform()).
/// @pre spec.Validate() passed.
PointCloud ScanLidar(const World& world, const LidarSpec& spec, const Eigen::Isometry3d& X_WR,
                     double t_s, std::mt19937_64& rng, int threads = 2);

}  // namespace rover::sim
