#pragma once
/// Hazard events from the simulation itself: the monitor reads each physics step's true state
/// and contacts (sim::World) and reports
///   - kRockStrike: a body or wheel-structure contact with a rock whose impulse in one step
///     exceeds SafetyParams::rock_strike_impulse_ns, or any contact of the body's sides with a
///     rock (magnitude: impulse, N·s);
///   - kRockStep: a rock higher than the climbable step against a wheel (the wheel's structure at
///     the top of its travel touched it) or under a wheel (the wheel rolls on a rock taller than
///     SuspensionParams::max_step_m) (magnitude: rock height above ground, m);
///   - kTerrainStep: the wheel structure hit the ground itself (a terrain step or a bump beyond
///     the suspension travel) (magnitude: impulse, N·s);
///   - kBellyContact: the underside of the body touched ground or a rock (magnitude: impulse, N·s);
///   - kTipOver: roll or pitch beyond SafetyParams::max_roll_deg / max_pitch_deg (magnitude:
///     the larger excess angle's value, degrees);
///   - kStuck: no progress (moved < stuck_distance_m and turned < 0.1 rad) for stuck_time_s
///     under a non-zero command (magnitude: seconds without progress);
///   - kOutOfMap: the rover left the terrain raster (magnitude: distance outside, m).
/// A condition that persists is reported once, and again only after it has been absent for
/// SafetyParams::rearm_s (per kind and object).
#include <Eigen/Core>
#include <array>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "sim/rover_model.h"
#include "sim/terrain/terrain_model.h"
#include "sim/world.h"

namespace rover::sim {

enum class HazardKind {
  kRockStrike,
  kRockStep,
  kTerrainStep,
  kBellyContact,
  kTipOver,
  kStuck,
  kOutOfMap
};
inline constexpr std::array<std::pair<HazardKind, const char*>, 7> kHazardKindNames{{
    {HazardKind::kRockStrike, "rock_strike"},
    {HazardKind::kRockStep, "rock_step"},
    {HazardKind::kTerrainStep, "terrain_step"},
    {HazardKind::kBellyContact, "belly_contact"},
    {HazardKind::kTipOver, "tip_over"},
    {HazardKind::kStuck, "stuck"},
    {HazardKind::kOutOfMap, "out_of_map"},
}};
inline constexpr const auto& EnumNames(HazardKind) { return kHazardKindNames; }
inline const char* ToString(HazardKind k) { return kHazardKindNames[static_cast<int>(k)].second; }

struct HazardEvent {
  double t_s{0.0};
  Eigen::Vector3d p_W{0, 0, 0};  ///< where: the contact point, else the rover origin
  HazardKind kind{HazardKind::kRockStrike};
  std::string object;     ///< "rock 12", "terrain", "rover"
  std::string part;       ///< "body", "wheel 3", "" for whole-rover conditions
  double magnitude{0.0};  ///< see the kind's unit above
};

class SafetyMonitor {
 public:
  /// `terrain` must outlive the monitor.
  SafetyMonitor(const RoverModel& model, const TerrainModel& terrain);
  /// Feeds one physics step; returns the events it raised (also appended to events()).
  std::vector<HazardEvent> Update(const RoverState& state, const std::vector<Contact>& contacts);
  const std::vector<HazardEvent>& events() const { return events_; }
  int Count(HazardKind kind) const;
  /// How long the rover has made no progress (as kStuck judges it) under a non-zero command, as
  /// of the last Update; 0 once it moves or the command is zero.
  double stuck_for_s() const { return stuck_for_s_; }

 private:
  void Raise(std::vector<HazardEvent>* out, HazardEvent e);

  RoverModel model_;
  const TerrainModel& terrain_;
  std::map<int, const Rock*> rocks_;
  std::map<std::pair<int, std::string>, double> last_seen_;  // (kind, object+part) → t
  std::vector<HazardEvent> events_;
  Eigen::Vector3d anchor_p_{0, 0, 0};
  double anchor_yaw_{0.0};
  double anchor_t_{0.0};
  bool anchored_{false};
  double stuck_for_s_{0.0};
};

}  // namespace rover::sim
