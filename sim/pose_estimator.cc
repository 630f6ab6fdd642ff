#include "sim/pose_estimator.h"

#include <cmath>

namespace rover::sim {

WheelEncoders ReadEncoders(const RoverState& state) {
  WheelEncoders e;
  for (int i = 0; i < RoverModel::kNumWheels; ++i) {
    e.spin_radps[i] = state.wheels[i].spin_radps;
    e.steer_rad[i] = state.wheels[i].steer_rad;
  }
  return e;
}

double PoseEstimate::yaw_rad() const {
  const Eigen::Vector3d x = X_WR.linear().col(0);
  return std::atan2(x.y(), x.x());
}

PoseEstimator::PoseEstimator(const RoverModel& model, const Eigen::Isometry3d& X_WR0,
                             double gravity_mps2, std::mt19937_64& rng)
    : model_(model), gravity_mps2_(gravity_mps2) {
  std::normal_distribution<double> n(0.0, 1.0);
  radius_m_ = model.wheels.radius_m * (1.0 + model.odometry.radius_error_frac * n(rng));
  estimate_.X_WR = X_WR0;
}

void PoseEstimator::Update(const ImuSample& imu, const WheelEncoders& encoders, double dt_s,
                           std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix3d R = estimate_.X_WR.linear();
  // attitude: gyro integration (body rates), then a small pull of roll/pitch toward gravity
  const Eigen::Vector3d dtheta = imu.gyro_R_radps * dt_s;
  if (dtheta.norm() > 0.0)
    R = R * Eigen::AngleAxisd(dtheta.norm(), dtheta.normalized()).toRotationMatrix();
  const double f = imu.accel_R_mps2.norm();
  if (std::abs(f - gravity_mps2_) < 0.05 * gravity_mps2_ && model_.odometry.attitude_gain > 0) {
    const Eigen::Vector3d up_meas = imu.accel_R_mps2 / f;  // gravity reaction, rover frame
    const Eigen::Vector3d up_est = R.transpose().col(2);   // world z seen from the rover
    const Eigen::Vector3d axis = up_est.cross(up_meas);    // rotate the estimate toward it
    const double angle = std::asin(std::min(1.0, axis.norm())) * model_.odometry.attitude_gain;
    if (axis.norm() > 1e-12)
      R = R * Eigen::AngleAxisd(-angle, axis.normalized()).toRotationMatrix();
  }
  // orthonormalise
  const Eigen::Quaterniond q(R);
  estimate_.X_WR.linear() = q.normalized().toRotationMatrix();
  // odometry velocity in the rover frame: the mean of the wheels' rolling velocities
  Eigen::Vector3d v_R = Eigen::Vector3d::Zero();
  for (int i = 0; i < RoverModel::kNumWheels; ++i) {
    const double spin =
        encoders.spin_radps[i] * (1.0 + model_.odometry.wheel_speed_noise_frac * n(rng));
    v_R += spin * radius_m_ *
           Eigen::Vector3d(std::cos(encoders.steer_rad[i]), std::sin(encoders.steer_rad[i]), 0.0);
  }
  v_R /= RoverModel::kNumWheels;
  estimate_.v_R_mps = v_R;
  estimate_.X_WR.translation() += estimate_.X_WR.linear() * v_R * dt_s;
  estimate_.distance_m += v_R.norm() * dt_s;
  estimate_.t_s = imu.t_s;
}

}  // namespace rover::sim
