#include "nav/start_seeds.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "nav/pose2.h"
#include "nav/validate.h"

namespace rover::nav {

void StartSeedParams::Validate() const {
  CheckRange("headings", headings, 4, 360);
  CheckRange("max_distance_m", max_distance_m, 1e-3, 20.0);
  CheckRange("distance_step_m", distance_step_m, 1e-3, max_distance_m);
  CheckRange("reverse_distance_m", reverse_distance_m, 0.0, 20.0);
  CheckRange("reverse_cost_factor", reverse_cost_factor, 1.0, 100.0);
  CheckRange("leave_within_deg", leave_within_deg, 0.0, 90.0);
}

std::uint8_t DirectionsNear(double heading_rad, double within_rad) {
  std::uint8_t dirs = 0;
  for (int c = 0; c < 8; ++c)
    if (std::abs(WrapAngle(c * std::numbers::pi / 4.0 - heading_rad)) <= within_rad + 1e-9)
      dirs |= static_cast<std::uint8_t>(1u << c);
  return dirs;
}

StartSeeds ComputeStartSeeds(const GridMap& map, const std::string& layer,
                             const StraddleParams& tracks, const StraddleParams& turn_tracks,
                             const Eigen::Isometry2d& X_WR, double yaw_rate_radps,
                             double turn_cost_m_per_rad, const MotionCheckParams& motion,
                             const StartSeedParams& params) {
  StartSeeds out;
  const double yaw0 = Yaw(X_WR);
  const Eigen::Vector2d p0 = X_WR.translation();
  const double rate = std::max(1e-3, yaw_rate_radps);
  const double within = params.leave_within_deg * std::numbers::pi / 180.0;
  const double check_step = std::max(1e-3, motion.dt_s);  // 0.1 m: the drives' check spacing
  // the legs are judged as the drive along them will be (JudgeStart): a rover the map shows
  // with a wheel on a cell may drive off it
  const StartJudgement judged = JudgeStart(map, layer, tracks, tracks, X_WR);
  const std::vector<int>* exempt = judged.exempt.empty() ? nullptr : &judged.exempt;
  // the legs of one heading, forward then backward; a leg ends at its first blocked pose
  const auto add_legs = [&](double heading, double turn) {
    const Eigen::Vector2d u(std::cos(heading), std::sin(heading));
    const double turn_cost = std::abs(turn) * std::max(0.0, turn_cost_m_per_rad);
    for (const double sign : {1.0, -1.0}) {
      const double reach = sign > 0.0 ? params.max_distance_m : params.reverse_distance_m;
      if (reach <= 0.0) continue;
      const int n = static_cast<int>(std::floor(reach / check_step + 1e-9));
      double next_seed = params.distance_step_m;
      for (int k = 1; k <= n; ++k) {
        const double s = k * check_step;
        const Eigen::Vector2d p = p0 + sign * s * u;
        if (!TracksClearAt(map, layer, judged.tracks, MakePose2(p.x(), p.y(), heading), nullptr,
                           nullptr, exempt))
          break;
        if (s + 1e-9 < next_seed) continue;
        next_seed += params.distance_step_m;
        out.motions.push_back({heading, turn, sign * s, p});
        PlanSeed seed;
        seed.point_W = p;
        // the A* prices the leg's line by its factors; a backward leg costs more on top
        seed.extra_cost = turn_cost + (sign > 0.0 ? 0.0 : (params.reverse_cost_factor - 1.0) * s);
        seed.directions = DirectionsNear(heading, within);
        out.seeds.push_back(seed);
      }
    }
  };
  for (int i = 0; i < params.headings; ++i) {
    const double heading = WrapAngle(yaw0 + 2.0 * std::numbers::pi * i / params.headings);
    const double short_way = WrapAngle(heading - yaw0);
    if (std::abs(short_way) < 1e-9) {
      add_legs(heading, 0.0);
      continue;
    }
    // the shorter way round first, else the longer, whichever the motion check clears
    const double long_way = short_way - std::copysign(2.0 * std::numbers::pi, short_way);
    for (const double turn : {short_way, long_way}) {
      const DriveCommand cmd{0.0, std::copysign(rate, turn), 0.0};
      if (CommandClear(map, layer, turn_tracks, X_WR, cmd, std::abs(turn) / rate, motion, nullptr,
                       /*unknown_blocks=*/true, &tracks)) {
        add_legs(heading, turn);
        break;
      }
    }
  }
  return out;
}

}  // namespace rover::nav
