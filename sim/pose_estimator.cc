#include "sim/pose_estimator.h"

#include <algorithm>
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

Eigen::Vector3d PredictedGroundVelocity(const OdometryParams& p, const Eigen::Matrix3d& R_WR,
                                        const Eigen::Vector3d& v_wheels_R) {
  const double u = v_wheels_R.x();
  if (std::abs(u) < 1e-6) return v_wheels_R;  // standing or turning on the spot
  // gravity per unit weight in the rover frame: along the heading (x) and across it (y)
  const Eigen::Vector3d down_R = R_WR.transpose() * Eigen::Vector3d(0.0, 0.0, -1.0);
  const double normal = std::max(0.2, -down_R.z());  // cos of the tilt; a rover past 78° is lost
  // the traction the wheels must give in the direction of travel, per μN: gravity's pull back
  // along it and the rolling resistance; the slip ratio that gives it, clamped at the peak
  const double dir = u > 0.0 ? 1.0 : -1.0;
  const double demand =
      (-dir * down_R.x() / normal + p.believed_rolling_resistance) / p.believed_friction;
  const double slip = std::clamp(p.believed_slip_at_peak * demand, -p.believed_slip_at_peak,
                                 p.believed_slip_at_peak);
  // slip = (ωr − v) / max(|v|, v_ref): v = ωr / (1 + slip) above the reference speed
  double v = u / (1.0 + slip);
  if (std::abs(v) < p.believed_reference_speed_mps)
    v = u - dir * slip * p.believed_reference_speed_mps;
  if (v * u < 0.0) v = 0.0;  // slip does not reverse the motion
  // sideways: gravity across the heading, held by a slip angle toward the downhill side
  const double side = std::clamp(down_R.y() / normal / p.believed_friction, -1.0, 1.0);
  const double drift = std::tan(p.believed_slip_angle_rad * side);
  return {v, v_wheels_R.y() + std::abs(v) * drift, v_wheels_R.z()};
}

PoseEstimator::PoseEstimator(const RoverModel& model, const Eigen::Isometry3d& X_WR0,
                             double gravity_mps2, std::mt19937_64& rng)
    : model_(model), gravity_mps2_(gravity_mps2) {
  std::normal_distribution<double> n(0.0, 1.0);
  radius_m_ = model.wheels.radius_m * (1.0 + model.odometry.radius_error_frac * n(rng));
  estimate_.X_WR = X_WR0;
}

void PoseEstimator::Correct(const Eigen::Isometry3d& T_W) {
  estimate_.X_WR = T_W * estimate_.X_WR;
  const Eigen::Quaterniond q(estimate_.X_WR.linear());
  estimate_.X_WR.linear() = q.normalized().toRotationMatrix();
}

void PoseEstimator::Update(const ImuSample& imu, const WheelEncoders& encoders, double dt_s,
                           std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  Eigen::Matrix3d R = estimate_.X_WR.linear();
  // odometry velocity in the rover frame: the mean of the wheels' rolling velocities
  Eigen::Vector3d v_R = Eigen::Vector3d::Zero();
  for (int i = 0; i < RoverModel::kNumWheels; ++i) {
    const double spin =
        encoders.spin_radps[i] * (1.0 + model_.odometry.wheel_speed_noise_frac * n(rng));
    v_R += spin * radius_m_ *
           Eigen::Vector3d(std::cos(encoders.steer_rad[i]), std::sin(encoders.steer_rad[i]), 0.0);
  }
  v_R /= RoverModel::kNumWheels;
  if (model_.odometry.predict_slip) v_R = PredictedGroundVelocity(model_.odometry, R, v_R);
  if (scale_ != 1.0) v_R *= scale_;
  estimate_.v_R_mps = v_R;
  // attitude: gyro integration (body rates), then a small pull of roll/pitch toward gravity. The
  // accelerometer measures gravity's reaction plus the rover's own acceleration: on Mars a
  // 0.5 m/s² speed change tilts the apparent vertical by 7.7° and a 0.24 m/s² turn by 3.7°, so
  // the motion the odometry sees (the smoothed change of its velocity and ω × v) is removed first
  constexpr double kSmoothTau = 0.3;
  const double alpha = dt_s / (kSmoothTau + dt_s);
  const Eigen::Vector3d v_prev = v_smooth_R_;
  v_smooth_R_ += alpha * (v_R - v_smooth_R_);
  const Eigen::Vector3d a_motion_R =
      (dt_s > 0.0 ? Eigen::Vector3d((v_smooth_R_ - v_prev) / dt_s) : Eigen::Vector3d::Zero()) +
      imu.gyro_R_radps.cross(v_smooth_R_);
  const Eigen::Vector3d dtheta = imu.gyro_R_radps * dt_s;
  if (dtheta.norm() > 0.0)
    R = R * Eigen::AngleAxisd(dtheta.norm(), dtheta.normalized()).toRotationMatrix();
  const Eigen::Vector3d f_R = imu.accel_R_mps2 - a_motion_R;
  const double f = f_R.norm();
  if (std::abs(f - gravity_mps2_) < 0.05 * gravity_mps2_ && model_.odometry.attitude_gain > 0) {
    const Eigen::Vector3d up_meas = f_R / f;              // gravity reaction, rover frame
    const Eigen::Vector3d up_est = R.transpose().col(2);  // world z seen from the rover
    const Eigen::Vector3d axis = up_est.cross(up_meas);   // rotate the estimate toward it
    const double angle = std::asin(std::min(1.0, axis.norm())) * model_.odometry.attitude_gain;
    if (axis.norm() > 1e-12)
      R = R * Eigen::AngleAxisd(-angle, axis.normalized()).toRotationMatrix();
  }
  // orthonormalise
  const Eigen::Quaterniond q(R);
  estimate_.X_WR.linear() = q.normalized().toRotationMatrix();
  estimate_.X_WR.translation() += estimate_.X_WR.linear() * v_R * dt_s;
  estimate_.distance_m += v_R.norm() * dt_s;
  estimate_.turned_rad += std::abs(dtheta.z());
  estimate_.t_s = imu.t_s;
}

}  // namespace rover::sim
