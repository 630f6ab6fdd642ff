#pragma once
/// Heading-aware starts for the grid modes' A*: the places a rover hemmed in by rocks can reach
/// from where it stands by one turn on the spot and one straight drive, each checked at the
/// exact heading with the motion check's tracks (nav/motion_check.h).
///
/// Why: the A* judges wheel tracks in 22.5° heading bins and sets off in one of 8 grid
/// directions, while the rover stands at its own heading, turns to a carrot a look-ahead away on
/// a smoothed path, and is checked at that exact heading. Between rocks the two disagree: the
/// planner proposes a start the motion check refuses, and the mode stops with no path although a
/// way out exists (seen on rocky and challenging conservative runs: a path setting off 76° left,
/// its turn blocked by a rock ahead-right, a turn to 60° clear). Seeding the search with the
/// motions the rover can actually make (a state-lattice start, as in Nav2's Smac planners, cut
/// to its first primitive) gives a path whose first leg is executable by construction; the mode
/// drives that leg itself (GridMode's lead-in) before pure pursuit takes over.
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "nav/astar.h"
#include "nav/grid_map.h"
#include "nav/motion_check.h"
#include "nav/straddle.h"

namespace rover::nav {

struct StartSeedParams {
  int headings{32};                ///< candidate headings, evenly over the circle, 4..360
  double max_distance_m{3.0};      ///< longest straight leg after the turn, (0, 20] m
  double distance_step_m{0.5};     ///< a seed every this far along a clear leg, (0, max] m
  double reverse_distance_m{1.5};  ///< longest leg driven backward, 0..20 m (0 = forward only)
  /// A backward metre costs this many forward ones (the rover backs at half speed, its sensors
  /// looking away), 1..100.
  double reverse_cost_factor{2.0};
  /// Directions the path may leave a seed in: within this of the leg's heading, 0..90°.
  double leave_within_deg{45.0};

  template <class A>
  void Serialize(A* a) {
    a->Visit("headings", &headings);
    a->Visit("max_distance_m", &max_distance_m);
    a->Visit("distance_step_m", &distance_step_m);
    a->Visit("reverse_distance_m", &reverse_distance_m);
    a->Visit("reverse_cost_factor", &reverse_cost_factor);
    a->Visit("leave_within_deg", &leave_within_deg);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

/// One start motion: turn on the spot by turn_rad (signed, counter-clockwise positive; either
/// way round, whichever is clear and shorter), then drive distance_m (negative: backward) at
/// heading_rad.
struct StartMotion {
  double heading_rad{0.0};
  double turn_rad{0.0};
  double distance_m{0.0};
  Eigen::Vector2d end_W{0, 0};
};

/// The motions and, index for index, the A* seeds they give (PlanInputs::seeds). A turn is
/// checked by CommandClear at `yaw_rate_radps` with `turn_tracks` (unobserved ground blocking,
/// but under the rover's own footprint), the start pose with `tracks`; a leg by TracksClearAt
/// every motion.dt_s × 1 m/s (0.1 m) along it, with the tracks and exempt cells JudgeStart gives
/// for `tracks` at X_WR (a rover the map shows with a wheel on a cell may drive off it). A turn costs
/// |turn_rad| × turn_cost_m_per_rad (the metres the mode drives in the time the turn takes).
struct StartSeeds {
  std::vector<StartMotion> motions;
  std::vector<PlanSeed> seeds;
};
StartSeeds ComputeStartSeeds(const GridMap& map, const std::string& layer,
                             const StraddleParams& tracks, const StraddleParams& turn_tracks,
                             const Eigen::Isometry2d& X_WR, double yaw_rate_radps,
                             double turn_cost_m_per_rad, const MotionCheckParams& motion,
                             const StartSeedParams& params);

/// The compass directions (bit c: c·45° counter-clockwise from +x) within `within_rad` of
/// `heading_rad`.
std::uint8_t DirectionsNear(double heading_rad, double within_rad);

}  // namespace rover::nav
