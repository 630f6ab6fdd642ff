#pragma once
/// RoverSim: one rover run's simulation bundle — the World plus what must see every physics
/// step (safety monitor, energy meter) and the IMU + pose estimate at their own rate. The
/// experiment runner (tools/) steps it, calls the ray-cast sensors when they are due and hands
/// data onward; nothing here knows perception or navigation.
///
/// Randomness: the IMU biases and noise and the odometry errors come from one generator seeded
/// with RoverSimParams::seed; sensors take the caller's generator. Same terrain, model, params,
/// start and commands → the same run, bit for bit.
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "sim/energy_meter.h"
#include "sim/imu.h"
#include "sim/pose_estimator.h"
#include "sim/rover_model.h"
#include "sim/safety_monitor.h"
#include "sim/world.h"

namespace rover::sim {

struct RoverSimParams {
  WorldParams world;
  double imu_rate_hz{100.0};              ///< IMU + pose estimate rate, 1..physics rate
  std::uint64_t seed{1};                  ///< IMU and odometry noise
  std::string initial_mode{"efficient"};  ///< energy-meter label at the start

  template <class A>
  void Serialize(A* a) {
    a->Visit("physics_rate_hz", &world.physics_rate_hz);
    a->Visit("mesh_resolution_m", &world.mesh_resolution_m);
    a->Visit("tile_cells", &world.tile_cells);
    a->Visit("blowup_speed_mps", &world.blowup_speed_mps);
    a->Visit("ray_threads", &world.ray_threads);
    a->Visit("imu_rate_hz", &imu_rate_hz);
    a->Visit("seed", &seed);
    a->Visit("initial_mode", &initial_mode);
  }
  void Validate() const;
};

class RoverSim {
 public:
  /// @throws std::invalid_argument for bad params/model or an unknown initial mode.
  RoverSim(const TerrainModel& terrain, const RoverModel& model, const RoverSimParams& params,
           const Pose2Spec& start);

  void SetCommand(const DriveCommand& command) { world_.SetCommand(command); }
  /// @throws std::invalid_argument for a label the rover model has no load for.
  void SetMode(const std::string& label) { energy_.SetMode(label); }
  /// One physics step; the monitor and meter see it; the IMU and estimator run when due.
  StepStatus Step();
  /// Steps until time_s() ≥ t_s; stops on a blow-up.
  StepStatus StepTo(double t_s);

  double time_s() const { return world_.time_s(); }
  const World& world() const { return world_; }
  const RoverState& truth() const { return world_.state(); }
  const PoseEstimate& estimate() const { return estimator_.estimate(); }
  /// A pose fix from outside the simulator (map registration): see PoseEstimator::Correct.
  void CorrectEstimate(const Eigen::Isometry3d& T_W) { estimator_.Correct(T_W); }
  /// The odometry's learned scale: see PoseEstimator::SetOdometryScale.
  void SetOdometryScale(double scale) { estimator_.SetOdometryScale(scale); }
  double odometry_scale() const { return estimator_.odometry_scale(); }
  const ImuSample& last_imu() const { return last_imu_; }
  const SafetyMonitor& safety() const { return safety_; }
  const EnergyMeter& energy() const { return energy_; }
  const PowerBreakdown& power() const { return power_; }
  /// Hazard events raised since the last call (then cleared).
  std::vector<HazardEvent> TakeNewEvents();

 private:
  RoverSimParams params_;
  World world_;
  std::mt19937_64 rng_;
  ImuModel imu_;
  PoseEstimator estimator_;
  SafetyMonitor safety_;
  EnergyMeter energy_;
  PowerBreakdown power_;
  ImuSample last_imu_;
  double next_imu_t_{0.0};
  double last_imu_t_{0.0};
  std::vector<HazardEvent> new_events_;
};

}  // namespace rover::sim
