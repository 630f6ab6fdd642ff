#include "sim/lidar.h"

#include <cmath>

namespace rover::sim {

std::vector<Eigen::Vector3f> LidarDirections(const LidarSpec& spec) {
  std::vector<Eigen::Vector3f> dirs;
  dirs.reserve(spec.num_rays());
  const double lo = spec.min_elevation_deg * M_PI / 180.0;
  const double hi = spec.max_elevation_deg * M_PI / 180.0;
  for (int b = 0; b < spec.beams; ++b) {
    const double el = spec.beams == 1 ? 0.5 * (lo + hi) : lo + b * (hi - lo) / (spec.beams - 1);
    for (int a = 0; a < spec.azimuth_samples; ++a) {
      const double az = 2.0 * M_PI * a / spec.azimuth_samples;
      dirs.emplace_back(static_cast<float>(std::cos(el) * std::cos(az)),
                        static_cast<float>(std::cos(el) * std::sin(az)),
                        static_cast<float>(std::sin(el)));
    }
  }
  return dirs;
}

PointCloud ScanLidar(const World& world, const LidarSpec& spec, const Eigen::Isometry3d& X_WR,
                     double t_s, std::mt19937_64& rng, int threads) {
  PointCloud cloud;
  cloud.t_s = t_s;
  cloud.X_WL = X_WR * spec.mount.Transform();
  cloud.max_range_m = spec.max_range_m;
  const std::vector<Eigen::Vector3f> dirs_L = LidarDirections(spec);
  // directions in the world
  std::vector<Eigen::Vector3f> dirs_W(dirs_L.size());
  const Eigen::Matrix3f R_WL = cloud.X_WL.linear().cast<float>();
  for (std::size_t i = 0; i < dirs_L.size(); ++i) dirs_W[i] = (R_WL * dirs_L[i]).normalized();
  std::vector<float> ranges;
  world.CastRays(cloud.X_WL.translation(), dirs_W, spec.max_range_m, threads, &ranges);
  // noise in ray order, then the points
  std::normal_distribution<double> noise(0.0, 1.0);
  const int n = static_cast<int>(dirs_L.size());
  cloud.points_L.resize(n);
  cloud.ranges_m.resize(n);
  cloud.hit.resize(n);
  for (int i = 0; i < n; ++i) {
    const double z = noise(rng);
    double r = ranges[i];
    const bool hit = r >= 0.0 && r >= spec.min_range_m;
    if (hit)
      r = std::max(0.0, r + spec.range_noise_m * z);
    else
      r = spec.max_range_m;
    cloud.hit[i] = hit ? 1 : 0;
    cloud.ranges_m[i] = static_cast<float>(r);
    cloud.points_L[i] = dirs_L[i] * static_cast<float>(r);
  }
  return cloud;
}

}  // namespace rover::sim
