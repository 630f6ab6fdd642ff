#pragma once
/// Dead reckoning from the IMU and wheel odometry, the way MER/MSL navigate between visual
/// odometry updates: attitude by integrating the gyro, with roll and pitch pulled toward the
/// measured gravity direction (complementary filter, gain OdometryParams::attitude_gain per
/// update, applied only when |specific force| is within 5 % of g); the rover-frame velocity from
/// the wheel encoders (spin × assumed radius along each wheel's steering heading, averaged),
/// rotated into the world with the estimated attitude and integrated. Heading drifts with the
/// gyro bias; position drifts with slip (the encoders count spin, not ground distance) and with
/// the radius error. The truth stays in World; this never reads it.
///
/// Slip prediction (OdometryParams::predict_slip): the spin counts ground the wheels did not
/// cover. The soil's slip law (SoilParams) needs a slip ratio of slip_at_peak · tan θ / μ to
/// hold a rover on a slope θ against gravity, so on the wheels' spin alone dead reckoning erred
/// by 5 % on a 10° slope and 10 % on a 20° descent (the efficient mode's 2 m/s down the first
/// challenging zone's exit slope on mixed lost about 1 m there). The odometry takes that slip
/// off, and the sideways slip angle that holds a rover across a slope, from the estimated
/// attitude and its own beliefs about the soil (OdometryParams::believed_*, not the simulated
/// soil's own parameters). What it cannot know stays: a wheel on a rock or against a step, slip
/// past the friction's reach, and the radius error.
///
/// Measured drift (`rover bench sim`, default rover, 2 m/s over 100 m, seeds 1–3, |estimated −
/// true| horizontal position at the end per 100 m driven; mean (worst seed)): flat ground
/// straight 0.42 m (1.13 m), flat weaving ±0.2 rad/s 0.39 m (1.04 m); rough ground (±0.1 m
/// swells 2.7 × 4.3 m plus a ±0.05 m 1.3 m ripple) straight 1.15 m (1.30 m), weaving 0.72 m
/// (1.13 m); heading error after 100 m ≤ 0.07°. So about 1 % of distance travelled: the radius
/// error (σ 0.5 %) and slip dominate, as for MER/MSL wheel odometry between visual-odometry fixes.
#include <Eigen/Geometry>
#include <array>
#include <random>

#include "sim/imu.h"
#include "sim/rover_model.h"
#include "sim/world.h"

namespace rover::sim {

/// What the wheel encoders and steering resolvers read.
struct WheelEncoders {
  std::array<double, RoverModel::kNumWheels> spin_radps{};
  std::array<double, RoverModel::kNumWheels> steer_rad{};
};
/// The encoder readings of a state (noise is the estimator's).
WheelEncoders ReadEncoders(const RoverState& state);

struct PoseEstimate {
  double t_s{0.0};
  Eigen::Isometry3d X_WR{Eigen::Isometry3d::Identity()};
  Eigen::Vector3d v_R_mps{0, 0, 0};  ///< odometry velocity, rover frame
  double distance_m{0.0};            ///< odometry path length
  double turned_rad{0.0};            ///< heading change, |gyro yaw rate| integrated
  double yaw_rad() const { return YawOf(X_WR); }
  double roll_rad() const { return RollOf(X_WR); }
  double pitch_rad() const { return PitchOf(X_WR); }
};

/// The ground velocity (rover frame) the odometry's wheel–soil model predicts for the wheels'
/// rolling velocity v_wheels_R at attitude R_WR (OdometryParams::believed_*): the slip ratio that
/// gives the traction gravity's pull along the heading and the rolling resistance demand, and
/// the slip angle that holds gravity's pull across it (the rover crabs downhill), each clamped
/// at the believed peak. A model of SoilParams' slip law with the estimator's own parameters.
Eigen::Vector3d PredictedGroundVelocity(const OdometryParams& p, const Eigen::Matrix3d& R_WR,
                                        const Eigen::Vector3d& v_wheels_R);

class PoseEstimator {
 public:
  /// Starts at the known pose X_WR0 (a rover knows where it starts); draws the fixed radius
  /// error. @pre model.Validate() passed.
  PoseEstimator(const RoverModel& model, const Eigen::Isometry3d& X_WR0, double gravity_mps2,
                std::mt19937_64& rng);
  /// Integrates one IMU sample and encoder reading over dt_s.
  void Update(const ImuSample& imu, const WheelEncoders& encoders, double dt_s,
              std::mt19937_64& rng);
  const PoseEstimate& estimate() const { return estimate_; }
  /// Takes a pose fix (a map registration, visual odometry): the estimated pose becomes
  /// T_W * X_WR, T_W a world-frame correction; velocity and distance are unchanged.
  void Correct(const Eigen::Isometry3d& T_W);
  /// The factor the wheels' velocity is multiplied by from now on (a scale learned from the
  /// fixes, perception/odometry_scale.h); 1 at the start. @pre > 0.
  void SetOdometryScale(double scale) { scale_ = scale; }
  double odometry_scale() const { return scale_; }

 private:
  RoverModel model_;
  double gravity_mps2_;
  double radius_m_;  // the radius the odometry believes
  double scale_{1.0};  // the learned factor on the wheels' velocity
  PoseEstimate estimate_;
  Eigen::Vector3d v_smooth_R_{0, 0, 0};  // odometry velocity low-passed (τ = 0.3 s)
};

}  // namespace rover::sim
