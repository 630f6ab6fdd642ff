#pragma once
/// Planar poses. X_WR is the pose of the rover (R) in the world (W): ENU, yaw about +z from +x.
#include <Eigen/Geometry>
#include <cmath>

namespace rover::nav {

inline Eigen::Isometry2d MakePose2(double x_m, double y_m, double yaw_rad) {
  Eigen::Isometry2d X = Eigen::Isometry2d::Identity();
  X.translation() = Eigen::Vector2d(x_m, y_m);
  X.linear() = Eigen::Rotation2Dd(yaw_rad).toRotationMatrix();
  return X;
}

inline double Yaw(const Eigen::Isometry2d& X) {
  return std::atan2(X.linear()(1, 0), X.linear()(0, 0));
}

/// Wraps an angle to (-pi, pi].
inline double WrapAngle(double a_rad) {
  a_rad = std::remainder(a_rad, 2.0 * M_PI);
  return a_rad <= -M_PI ? a_rad + 2.0 * M_PI : a_rad;
}

}  // namespace rover::nav
