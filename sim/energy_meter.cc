#include "sim/energy_meter.h"

#include <algorithm>
#include <stdexcept>

namespace rover::sim {

EnergyMeter::EnergyMeter(const RoverModel& model, const std::string& initial_label)
    : model_(model) {
  SetMode(initial_label);
}

void EnergyMeter::SetMode(const std::string& label) {
  const ModeLoad* load = model_.power.Find(label);
  if (!load) {
    std::string known;
    for (const auto& m : model_.power.mode_loads) known += (known.empty() ? "" : ", ") + m.label;
    throw std::invalid_argument("mode: unknown label \"" + label + "\" (known: " + known + ")");
  }
  mode_ = label;
  mode_w_ = load->sensing_w + load->compute_w;
}

PowerBreakdown EnergyMeter::Power(const RoverState& state) const {
  PowerBreakdown p;
  for (const WheelState& w : state.wheels) {
    const double mech = w.torque_nm * w.spin_radps;
    p.wheels_w += std::max(0.0, mech) / model_.drive.motor_efficiency +
                  model_.drive.copper_loss_w_per_nm2 * w.torque_nm * w.torque_nm;
  }
  p.base_w = model_.power.avionics_base_w;
  p.mode_w = mode_w_;
  return p;
}

PowerBreakdown EnergyMeter::Update(const RoverState& state, double dt_s) {
  const PowerBreakdown p = Power(state);
  const double wh = p.total_w() * dt_s / 3600.0;
  total_wh_ += wh;
  wheels_wh_ += p.wheels_w * dt_s / 3600.0;
  by_mode_wh_[mode_] += wh;
  return p;
}

}  // namespace rover::sim
