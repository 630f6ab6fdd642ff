#pragma once
/// Depth camera by ray casting in a sim::World: a pinhole camera, one ray through each pixel
/// centre. Camera frame C is the optical frame (x right, y down, z along the optical axis), at
/// X_WR · spec.mount.Transform() · R_SC with R_SC turning optical axes into the mount's FLU axes.
/// Intrinsics: fx = fy = (width/2)/tan(hfov/2), cx = width/2, cy = height/2; pixel (u, v) has
/// its centre at (u + 0.5, v + 0.5). Noise on depth z: σ = noise_const_m + noise_quad_per_m·z²,
/// drawn in pixel order from the caller's generator after the cast.
#include <Eigen/Geometry>
#include <random>
#include <vector>

#include "sim/point_cloud.h"
#include "sim/rover_model.h"
#include "sim/world.h"

namespace rover::sim {

struct DepthImage {
  int width_px{0};
  int height_px{0};
  double fx_px{0}, fy_px{0}, cx_px{0}, cy_px{0};
  /// Depth z along the optical axis per pixel, row-major (v·width + u), metres; 0 = no return.
  std::vector<float> depth_m;
  /// The same measurements as a cloud in C (cloud.X_WL is X_WC), one entry per pixel.
  PointCloud cloud;
};

/// The optical frame in the mount (FLU) frame: columns are C's axes in FLU.
Eigen::Matrix3d OpticalToMount();

/// Unit ray directions in C, row-major.
std::vector<Eigen::Vector3f> DepthDirections(const DepthCameraSpec& spec);

/// @pre spec.Validate() passed.
DepthImage RenderDepth(const World& world, const DepthCameraSpec& spec,
                       const Eigen::Isometry3d& X_WR, double t_s, std::mt19937_64& rng,
                       int threads = 2);

}  // namespace rover::sim
