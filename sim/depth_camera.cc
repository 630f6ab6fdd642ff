#include "sim/depth_camera.h"

#include <cmath>

namespace rover::sim {

Eigen::Matrix3d OpticalToMount() {
  Eigen::Matrix3d R;
  // optical x (right) = −y, optical y (down) = −z, optical z (forward) = +x of the mount
  R.col(0) = -Eigen::Vector3d::UnitY();
  R.col(1) = -Eigen::Vector3d::UnitZ();
  R.col(2) = Eigen::Vector3d::UnitX();
  return R;
}

namespace {

struct Intrinsics {
  double fx, fy, cx, cy;
};

Intrinsics IntrinsicsOf(const DepthCameraSpec& spec) {
  const double fx = 0.5 * spec.width_px / std::tan(0.5 * spec.horizontal_fov_deg * M_PI / 180.0);
  return {fx, fx, 0.5 * spec.width_px, 0.5 * spec.height_px};
}

}  // namespace

std::vector<Eigen::Vector3f> DepthDirections(const DepthCameraSpec& spec) {
  const Intrinsics k = IntrinsicsOf(spec);
  std::vector<Eigen::Vector3f> dirs;
  dirs.reserve(spec.num_rays());
  for (int v = 0; v < spec.height_px; ++v)
    for (int u = 0; u < spec.width_px; ++u)
      dirs.push_back(Eigen::Vector3d((u + 0.5 - k.cx) / k.fx, (v + 0.5 - k.cy) / k.fy, 1.0)
                         .normalized()
                         .cast<float>());
  return dirs;
}

DepthImage RenderDepth(const World& world, const DepthCameraSpec& spec,
                       const Eigen::Isometry3d& X_WR, double t_s, std::mt19937_64& rng,
                       int threads) {
  const Intrinsics k = IntrinsicsOf(spec);
  DepthImage img;
  img.width_px = spec.width_px;
  img.height_px = spec.height_px;
  img.fx_px = k.fx;
  img.fy_px = k.fy;
  img.cx_px = k.cx;
  img.cy_px = k.cy;
  PointCloud& cloud = img.cloud;
  cloud.t_s = t_s;
  cloud.X_WL = X_WR * spec.mount.Transform();
  cloud.X_WL.linear() = cloud.X_WL.linear() * OpticalToMount();
  cloud.max_range_m = spec.max_range_m;
  const std::vector<Eigen::Vector3f> dirs_C = DepthDirections(spec);
  std::vector<Eigen::Vector3f> dirs_W(dirs_C.size());
  const Eigen::Matrix3f R_WC = cloud.X_WL.linear().cast<float>();
  for (std::size_t i = 0; i < dirs_C.size(); ++i) dirs_W[i] = (R_WC * dirs_C[i]).normalized();
  // the corner rays are the longest for a given depth: cast every ray that far
  float min_cos = 1.0f;
  for (const auto& d : dirs_C) min_cos = std::min(min_cos, d.z());
  const double max_ray = spec.max_range_m / std::max(1e-6f, min_cos);
  std::vector<float> ranges;
  world.CastRays(cloud.X_WL.translation(), dirs_W, max_ray, threads, &ranges);
  std::normal_distribution<double> noise(0.0, 1.0);
  const int n = static_cast<int>(dirs_C.size());
  img.depth_m.assign(n, 0.0f);
  cloud.points_L.resize(n);
  cloud.ranges_m.resize(n);
  cloud.hit.resize(n);
  for (int i = 0; i < n; ++i) {
    const double e = noise(rng);
    const double cz = dirs_C[i].z();
    double z = ranges[i] >= 0.0f ? ranges[i] * cz : -1.0;
    const bool hit = z >= spec.min_range_m && z <= spec.max_range_m;
    if (hit) z = std::max(0.0, z + (spec.noise_const_m + spec.noise_quad_per_m * z * z) * e);
    const double r = hit ? z / cz : spec.max_range_m / cz;
    cloud.hit[i] = hit ? 1 : 0;
    cloud.ranges_m[i] = static_cast<float>(r);
    cloud.points_L[i] = dirs_C[i] * static_cast<float>(r);
    img.depth_m[i] = hit ? static_cast<float>(z) : 0.0f;
  }
  return img;
}

}  // namespace rover::sim
