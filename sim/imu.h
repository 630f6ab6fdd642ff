#pragma once
/// IMU model: angular rate and specific force in the rover frame R (FLU), with constant biases
/// (drawn once from the caller's generator) and white noise whose σ per sample follows from the
/// noise densities and the sample rate (σ = density · √rate). The truth comes from the World's
/// RoverState; the rate is the caller's.
#include <Eigen/Core>
#include <random>

#include "sim/rover_model.h"
#include "sim/world.h"

namespace rover::sim {

struct ImuSample {
  double t_s{0.0};
  Eigen::Vector3d gyro_R_radps{0, 0, 0};  ///< angular rate, rover frame
  Eigen::Vector3d accel_R_mps2{0, 0, 0};  ///< specific force (a − g), rover frame
};

class ImuModel {
 public:
  /// Draws the biases. @pre params.Validate() passed.
  ImuModel(const ImuParams& params, double gravity_mps2, std::mt19937_64& rng);
  /// One sample of the true state at `rate_hz`.
  ImuSample Sample(const RoverState& truth, double rate_hz, std::mt19937_64& rng) const;
  const Eigen::Vector3d& gyro_bias_radps() const { return gyro_bias_; }
  const Eigen::Vector3d& accel_bias_mps2() const { return accel_bias_; }

 private:
  ImuParams params_;
  double gravity_mps2_;
  Eigen::Vector3d gyro_bias_{0, 0, 0};
  Eigen::Vector3d accel_bias_{0, 0, 0};
};

}  // namespace rover::sim
