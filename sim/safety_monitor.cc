#include "sim/safety_monitor.h"

#include <algorithm>
#include <cmath>

namespace rover::sim {

namespace {
constexpr double kRadToDeg = 180.0 / M_PI;

std::string ObjectName(int rock_id) {
  return rock_id >= 0 ? "rock " + std::to_string(rock_id) : "terrain";
}
std::string PartName(const Contact& c) {
  return c.part == Contact::Part::kBody ? "body" : "wheel " + std::to_string(c.wheel);
}
double WrapAngle(double a) { return std::atan2(std::sin(a), std::cos(a)); }
}  // namespace

SafetyMonitor::SafetyMonitor(const RoverModel& model, const TerrainModel& terrain)
    : model_(model), terrain_(terrain) {
  for (const Rock& r : terrain.rocks) rocks_[r.id] = &r;
}

int SafetyMonitor::Count(HazardKind kind) const {
  return static_cast<int>(std::count_if(events_.begin(), events_.end(),
                                        [kind](const auto& e) { return e.kind == kind; }));
}

void SafetyMonitor::Raise(std::vector<HazardEvent>* out, HazardEvent e) {
  // once per episode: an episode ends when the condition was absent for rearm_s
  const auto key = std::make_pair(static_cast<int>(e.kind), e.object + "/" + e.part);
  const auto it = last_seen_.find(key);
  const bool fresh = it == last_seen_.end() || e.t_s - it->second > model_.safety.rearm_s;
  last_seen_[key] = e.t_s;
  if (!fresh) return;
  out->push_back(e);
  events_.push_back(std::move(e));
}

std::vector<HazardEvent> SafetyMonitor::Update(const RoverState& state,
                                               const std::vector<Contact>& contacts) {
  std::vector<HazardEvent> out;
  const double t = state.t_s;
  const Eigen::Vector3d p = state.X_WR.translation();
  const Eigen::Isometry3d X_RW = state.X_WR.inverse();
  const double belly_z = model_.chassis.ground_clearance_m + 0.05;

  // contacts: strikes, steps, belly
  for (const Contact& c : contacts) {
    const std::string object = ObjectName(c.rock_id), part = PartName(c);
    const Rock* rock = nullptr;
    if (c.rock_id >= 0) {
      const auto it = rocks_.find(c.rock_id);
      if (it != rocks_.end()) rock = it->second;
    }
    switch (c.part) {
      case Contact::Part::kWheelRolling:
        if (rock && rock->height_m > model_.suspension.max_step_m)
          Raise(&out, {t, c.p_W, HazardKind::kRockStep, object, part, rock->height_m});
        break;
      case Contact::Part::kWheelBlocked:
        if (rock) {
          Raise(&out, {t, c.p_W, HazardKind::kRockStep, object, part, rock->height_m});
          if (c.impulse_ns > model_.safety.rock_strike_impulse_ns)
            Raise(&out, {t, c.p_W, HazardKind::kRockStrike, object, part, c.impulse_ns});
        } else if (c.impulse_ns > 0.0) {
          Raise(&out, {t, c.p_W, HazardKind::kTerrainStep, object, part, c.impulse_ns});
        }
        break;
      case Contact::Part::kBody: {
        const bool underside = (X_RW * c.p_W).z() < belly_z;
        if (underside)
          Raise(&out, {t, c.p_W, HazardKind::kBellyContact, object, part, c.impulse_ns});
        else if (rock)
          Raise(&out, {t, c.p_W, HazardKind::kRockStrike, object, part, c.impulse_ns});
        if (underside && rock && c.impulse_ns > model_.safety.rock_strike_impulse_ns)
          Raise(&out, {t, c.p_W, HazardKind::kRockStrike, object, part, c.impulse_ns});
        break;
      }
    }
  }

  // tilt
  const double roll = std::abs(state.roll_rad()) * kRadToDeg;
  const double pitch = std::abs(state.pitch_rad()) * kRadToDeg;
  if (roll > model_.safety.max_roll_deg || pitch > model_.safety.max_pitch_deg)
    Raise(&out, {t, p, HazardKind::kTipOver, "rover", "", std::max(roll, pitch)});

  // stuck: no progress under a non-zero command
  const bool commanded =
      std::abs(state.command.v_mps) > 1e-3 || std::abs(state.command.yaw_rate_radps) > 1e-3;
  const double yaw = state.yaw_rad();
  if (!commanded || !anchored_ ||
      (p - anchor_p_).head<2>().norm() > model_.safety.stuck_distance_m ||
      std::abs(WrapAngle(yaw - anchor_yaw_)) > 0.1) {
    anchor_p_ = p;
    anchor_yaw_ = yaw;
    anchor_t_ = t;
    anchored_ = true;
    stuck_for_s_ = 0.0;
  } else {
    stuck_for_s_ = t - anchor_t_;
    if (stuck_for_s_ > model_.safety.stuck_time_s)
      Raise(&out, {t, p, HazardKind::kStuck, "rover", "", stuck_for_s_});
  }

  // out of map
  const double sx = terrain_.grid.size_x * terrain_.grid.resolution_m;
  const double sy = terrain_.grid.size_y * terrain_.grid.resolution_m;
  const double outside = std::max({-p.x(), p.x() - sx, -p.y(), p.y() - sy});
  if (outside > 0.0) Raise(&out, {t, p, HazardKind::kOutOfMap, "rover", "", outside});
  return out;
}

}  // namespace rover::sim
