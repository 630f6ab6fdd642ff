#pragma once
/// Energy meter: electrical power from the wheel motors and the loads of the rover model,
/// integrated to Wh and split by the mode label the caller sets (sim knows no navigation enum).
/// Per wheel: P = max(τω, 0)/η + c_cu·τ² (no regeneration is credited: braking energy is
/// dissipated, as on flight rovers); total = Σ wheels + avionics base + the mode's sensing and
/// compute loads (PowerParams::mode_loads).
#include <map>
#include <string>

#include "sim/rover_model.h"
#include "sim/world.h"

namespace rover::sim {

struct PowerBreakdown {
  double wheels_w{0.0};  ///< mechanical / efficiency + copper loss, all six
  double base_w{0.0};
  double mode_w{0.0};  ///< sensing + compute of the active mode
  double total_w() const { return wheels_w + base_w + mode_w; }
};

class EnergyMeter {
 public:
  /// Starts in mode `initial_label`. @throws std::invalid_argument for an unknown label.
  EnergyMeter(const RoverModel& model, const std::string& initial_label);
  /// @throws std::invalid_argument "mode: unknown label "x" (known: ...)".
  void SetMode(const std::string& label);
  const std::string& mode() const { return mode_; }
  /// The power drawn in `state` (no integration).
  PowerBreakdown Power(const RoverState& state) const;
  /// Integrates the power of `state` over dt_s; returns it.
  PowerBreakdown Update(const RoverState& state, double dt_s);
  double total_wh() const { return total_wh_; }
  double wheels_wh() const { return wheels_wh_; }
  /// Wh by mode label (labels that were active at some point).
  const std::map<std::string, double>& by_mode_wh() const { return by_mode_wh_; }

 private:
  RoverModel model_;
  std::string mode_;
  double mode_w_{0.0};
  double total_wh_{0.0};
  double wheels_wh_{0.0};
  std::map<std::string, double> by_mode_wh_;
};

}  // namespace rover::sim
