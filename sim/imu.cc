#include "sim/imu.h"

#include <cmath>

namespace rover::sim {

namespace {
constexpr double kDegToRad = M_PI / 180.0;
}  // namespace

ImuModel::ImuModel(const ImuParams& params, double gravity_mps2, std::mt19937_64& rng)
    : params_(params), gravity_mps2_(gravity_mps2) {
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 3; ++i) gyro_bias_[i] = params.gyro_bias_degph * kDegToRad / 3600.0 * n(rng);
  for (int i = 0; i < 3; ++i) accel_bias_[i] = params.accel_bias_mps2 * n(rng);
}

ImuSample ImuModel::Sample(const RoverState& truth, double rate_hz, std::mt19937_64& rng) const {
  std::normal_distribution<double> n(0.0, 1.0);
  const Eigen::Matrix3d R_RW = truth.X_WR.linear().transpose();
  // angle random walk in rad/√s: deg/√h → rad/√s
  const double gyro_sigma = params_.gyro_noise_degpsqrth * kDegToRad / 60.0 * std::sqrt(rate_hz);
  const double accel_sigma = params_.accel_noise_mps2_per_sqrthz * std::sqrt(rate_hz);
  ImuSample s;
  s.t_s = truth.t_s;
  s.gyro_R_radps = R_RW * truth.w_W + gyro_bias_;
  s.accel_R_mps2 = R_RW * (truth.a_W + Eigen::Vector3d(0, 0, gravity_mps2_)) + accel_bias_;
  for (int i = 0; i < 3; ++i) s.gyro_R_radps[i] += gyro_sigma * n(rng);
  for (int i = 0; i < 3; ++i) s.accel_R_mps2[i] += accel_sigma * n(rng);
  return s;
}

}  // namespace rover::sim
