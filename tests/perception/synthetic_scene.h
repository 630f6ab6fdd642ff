#pragma once
// Known geometry for the perception tests: an analytic height field (inclined plane, box rocks,
// round rocks, round pits) and a spinning lidar ray-marched against it. Header-only, used by
// rover_perception_tests and rover_perception_octomap_tests.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>
#include <vector>

namespace rover::perception::testing {

struct BoxRock {
  Eigen::Vector2d center;
  double half_x, half_y, height_m;
};
struct RoundRock {  // a spherical-cap-like dome
  Eigen::Vector2d center;
  double radius_m, height_m;
};
struct RoundPit {
  Eigen::Vector2d center;
  double radius_m, depth_m;
};

struct SyntheticTerrain {
  double gx{0.0}, gy{0.0};  // plane gradient
  double z0{0.0};
  std::vector<BoxRock> boxes;
  std::vector<RoundRock> rocks;
  std::vector<RoundPit> pits;

  // optional lookup of the round rocks by 1 m bins over [-kIndexHalf, kIndexHalf]² (BuildIndex)
  static constexpr int kIndexHalf = 32;
  std::vector<std::vector<int>> rock_bins;

  // bins the round rocks so that Height() tests only those near the point (many-rock scenes)
  void BuildIndex() {
    const int n = 2 * kIndexHalf;
    rock_bins.assign(static_cast<std::size_t>(n) * n, {});
    for (int k = 0; k < static_cast<int>(rocks.size()); ++k) {
      const auto& r = rocks[k];
      for (int by = int(std::floor(r.center.y() - r.radius_m)) + kIndexHalf;
           by <= int(std::floor(r.center.y() + r.radius_m)) + kIndexHalf; ++by)
        for (int bx = int(std::floor(r.center.x() - r.radius_m)) + kIndexHalf;
             bx <= int(std::floor(r.center.x() + r.radius_m)) + kIndexHalf; ++bx)
          if (bx >= 0 && by >= 0 && bx < n && by < n) rock_bins[by * n + bx].push_back(k);
    }
  }

  double Ground(double x, double y) const { return z0 + gx * x + gy * y; }
  double Height(double x, double y) const {
    double h = Ground(x, y);
    double add = 0.0;
    for (const auto& b : boxes)
      if (std::abs(x - b.center.x()) <= b.half_x && std::abs(y - b.center.y()) <= b.half_y)
        add = std::max(add, b.height_m);
    const auto dome = [&](const RoundRock& r) {
      const double d2 =
          (Eigen::Vector2d(x, y) - r.center).squaredNorm() / (r.radius_m * r.radius_m);
      if (d2 < 1.0) add = std::max(add, r.height_m * std::sqrt(1.0 - d2));
    };
    const int bx = int(std::floor(x)) + kIndexHalf, by = int(std::floor(y)) + kIndexHalf;
    if (!rock_bins.empty() && bx >= 0 && by >= 0 && bx < 2 * kIndexHalf && by < 2 * kIndexHalf) {
      for (int k : rock_bins[by * 2 * kIndexHalf + bx]) dome(rocks[k]);
    } else {
      for (const auto& r : rocks) dome(r);
    }
    for (const auto& p : pits)
      if ((Eigen::Vector2d(x, y) - p.center).norm() < p.radius_m) add = std::min(add, -p.depth_m);
    return h + add;
  }
};

struct LidarSpec {
  int channels{32};
  int azimuths{720};
  double min_elevation_deg{-35.0};
  double max_elevation_deg{-2.0};
  double max_range_m{20.0};
  double step_m{0.02};
  double noise_m{0.0};
};

// Ray-marches every beam from X_WL (sensor frame L: x forward, z up) against the height field;
// returns the hits in the sensor frame. Misses are dropped.
inline std::vector<Eigen::Vector3f> ScanLidar(const SyntheticTerrain& terrain,
                                              const Eigen::Isometry3d& X_WL, const LidarSpec& spec,
                                              std::uint64_t seed = 7) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::vector<Eigen::Vector3f> points;
  points.reserve(spec.channels * spec.azimuths);
  const Eigen::Vector3d o = X_WL.translation();
  for (int c = 0; c < spec.channels; ++c) {
    const double el = (spec.min_elevation_deg + (spec.max_elevation_deg - spec.min_elevation_deg) *
                                                    c / std::max(1, spec.channels - 1)) *
                      std::numbers::pi / 180.0;
    for (int a = 0; a < spec.azimuths; ++a) {
      const double az = 2.0 * std::numbers::pi * a / spec.azimuths;
      const Eigen::Vector3d d_L(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                std::sin(el));
      const Eigen::Vector3d d = X_WL.linear() * d_L;
      double t_prev = 0.0;
      for (double t = spec.step_m; t <= spec.max_range_m; t += spec.step_m) {
        const Eigen::Vector3d p = o + t * d;
        if (p.z() > terrain.Height(p.x(), p.y())) {
          t_prev = t;
          continue;
        }
        // bisect between the last point above and this one
        double lo = t_prev, hi = t;
        for (int k = 0; k < 12; ++k) {
          const double mid = 0.5 * (lo + hi);
          const Eigen::Vector3d q = o + mid * d;
          (q.z() > terrain.Height(q.x(), q.y()) ? lo : hi) = mid;
        }
        const double r = hi + spec.noise_m * noise(rng);
        points.push_back((r * d_L).cast<float>());
        break;
      }
    }
  }
  return points;
}

// A sensor pose at (x, y) standing height_m above the ground, level, heading yaw.
inline Eigen::Isometry3d SensorPose(const SyntheticTerrain& terrain, double x, double y,
                                    double height_m, double yaw_rad = 0.0) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(x, y, terrain.Ground(x, y) + height_m);
  X.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return X;
}

// World-frame points on a regular grid of the height field (a perfect depth sensor).
inline std::vector<Eigen::Vector3f> SampleGrid(const SyntheticTerrain& terrain,
                                               const Eigen::Vector2d& lo, const Eigen::Vector2d& hi,
                                               double spacing_m) {
  std::vector<Eigen::Vector3f> points;
  for (double y = lo.y(); y <= hi.y(); y += spacing_m)
    for (double x = lo.x(); x <= hi.x(); x += spacing_m)
      points.emplace_back(float(x), float(y), float(terrain.Height(x, y)));
  return points;
}

}  // namespace rover::perception::testing
