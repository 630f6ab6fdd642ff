#include "sim/rover_sim.h"

#include "sim/validate.h"

namespace rover::sim {

void RoverSimParams::Validate() const {
  world.Validate();
  CheckRange("imu_rate_hz", imu_rate_hz, 1.0, world.physics_rate_hz);
  CheckThat(!initial_mode.empty(), "initial_mode", "must not be empty");
}

namespace {
// validates before any member is built from the params
const RoverSimParams& Checked(const RoverSimParams& p) {
  p.Validate();
  return p;
}
}  // namespace

RoverSim::RoverSim(const TerrainModel& terrain, const RoverModel& model,
                   const RoverSimParams& params, const Pose2Spec& start)
    : params_(Checked(params)),
      world_(terrain, model, params.world, start),
      rng_(params.seed),
      imu_(model.imu, world_.gravity_mps2(), rng_),
      estimator_(model, world_.state().X_WR, world_.gravity_mps2(), rng_),
      safety_(model, terrain),
      energy_(model, params.initial_mode) {
  power_ = energy_.Power(world_.state());
  next_imu_t_ = 1.0 / params_.imu_rate_hz;
}

StepStatus RoverSim::Step() {
  if (world_.Step() == StepStatus::kBlowUp) return StepStatus::kBlowUp;
  const RoverState& s = world_.state();
  for (auto& e : safety_.Update(s, world_.contacts())) new_events_.push_back(std::move(e));
  power_ = energy_.Update(s, world_.dt_s());
  if (s.t_s >= next_imu_t_ - 1e-9) {
    last_imu_ = imu_.Sample(s, params_.imu_rate_hz, rng_);
    estimator_.Update(last_imu_, ReadEncoders(s), s.t_s - last_imu_t_, rng_);
    last_imu_t_ = s.t_s;
    next_imu_t_ += 1.0 / params_.imu_rate_hz;
  }
  return StepStatus::kOk;
}

StepStatus RoverSim::StepTo(double t_s) {
  while (world_.time_s() < t_s - 1e-9)
    if (Step() == StepStatus::kBlowUp) return StepStatus::kBlowUp;
  return StepStatus::kOk;
}

std::vector<HazardEvent> RoverSim::TakeNewEvents() {
  std::vector<HazardEvent> out;
  out.swap(new_events_);
  return out;
}

}  // namespace rover::sim
