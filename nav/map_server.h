#pragma once
/// The map server of the paper (§IV-A): one global costmap over the whole scene, fed by the
/// active mode's local maps with mode priority, serving local windows, the ordered waypoints and
/// a 1 Hz path collision check that raises a replan signal.
///
/// Costs follow OccupancyGrid: 0 free … 100 lethal, kUnknownCost (−1) unknown. Every cell keeps
/// its provenance (who wrote it, when). Priority: conservative > safe > efficient > prior
/// (satellite) > none: a local map never overwrites a cell written by a higher source; the same
/// source overwrites its own. Unknown local cells carry no information and overwrite nothing.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "nav/grid_map.h"
#include "nav/mode.h"
#include "nav/path.h"

namespace rover::nav {

/// Who wrote a global cell; a larger value has priority.
enum class Provenance : std::uint8_t {
  kNone = 0,   ///< never written (unknown)
  kPrior = 1,  ///< initialised from the satellite map
  kEfficient = 2,
  kSafe = 3,
  kConservative = 4,
};
inline constexpr std::array<std::pair<Provenance, const char*>, 5> kProvenanceNames{{
    {Provenance::kNone, "none"},
    {Provenance::kPrior, "prior"},
    {Provenance::kEfficient, "efficient"},
    {Provenance::kSafe, "safe"},
    {Provenance::kConservative, "conservative"},
}};
inline constexpr const auto& EnumNames(Provenance) { return kProvenanceNames; }
inline Provenance ProvenanceOf(Mode m) { return static_cast<Provenance>(static_cast<int>(m) + 2); }

/// Tuning for MapServer. Costs 0–100, lengths in metres, times in seconds.
struct MapServerParams {
  double safe_obstacle_cost{50.0};  ///< safe-mode windows: cost ≥ this → 100, else 0; 1..100
  /// Safe-mode windows keep, as this value, the cells the safe mode itself wrote with a value in
  /// [this, 100): its obstacle grid's "straddle only" level (nav/straddle.h). 0 = off (every
  /// cell binarised), else 1..99.
  double safe_straddle_cost{0.0};
  double collision_cost{100.0};     ///< the path check: a cell with cost ≥ this is a collision
  double path_check_period_s{1.0};  ///< the path check runs at most this often, 0.01..60 s
  double check_radius_m{0.0};       ///< footprint half-width checked around the path, 0..20 m
  /// An intermediate waypoint is passed within this distance, 0.1..50 m. The waypoints come
  /// from the satellite map (1 m, blurred), blind to features a few metres across: on mixed,
  /// waypoint 10 sits 0.6 m from the centre of a crater 5.2 m wide that it shows flat, and at
  /// 2 m the rover had to drive down into it, where its walls then held it (the crater trap:
  /// 2 of the 20 mixed runs of seeds 1-10). At 4 m, the crater's radius and a rover's
  /// half-length, the rover passes it from the rim.
  double waypoint_reached_m{4.0};
  /// The final waypoint (the goal) is reached within this distance, 0.1..50 m, or when the
  /// navigation stops at the end of a path that ends there (ArriveAtGoal: a goal on a rock is
  /// arrived at anywhere in the A*'s goal region). The rover drives to the goal, not to 2 m of
  /// it: what the estimate's drift may add before the truth is off the goal is not spent here.
  double goal_reached_m{0.5};
  /// Window cells whose centre lies outside the global map are lethal: the mission area (the
  /// scene) ends there, and a rover that plans across its edge drives off the terrain (a
  /// keep-out zone, as Nav2's keepout filter). false: unknown, as cells never observed.
  bool outside_lethal{true};

  template <class A>
  void Serialize(A* a) {
    a->Visit("safe_obstacle_cost", &safe_obstacle_cost);
    a->Visit("safe_straddle_cost", &safe_straddle_cost);
    a->Visit("collision_cost", &collision_cost);
    a->Visit("path_check_period_s", &path_check_period_s);
    a->Visit("check_radius_m", &check_radius_m);
    a->Visit("waypoint_reached_m", &waypoint_reached_m);
    a->Visit("goal_reached_m", &goal_reached_m);
    a->Visit("outside_lethal", &outside_lethal);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

/// What one Merge() did.
struct MergeStats {
  int written{0};  ///< global cells that took the local value
  int refused{0};  ///< cells kept because a higher source wrote them
  int unknown{0};  ///< overlapped cells where the local map knew nothing
};

/// The result of checking a path against the global costmap.
struct PathCheck {
  bool collision{false};
  int first_blocked_point{-1};      ///< index into the path of the first colliding point
  double first_blocked_arc_m{0.0};  ///< arc length to it
  double max_cost{kUnknownCost};    ///< largest known cost met along the path (−1 if none known)
};

class MapServer {
 public:
  /// A global map over [origin, origin + size·res), every cell unknown.
  /// @throws std::invalid_argument for bad params (naming the field).
  MapServer(const Eigen::Vector2d& origin_W, double resolution_m, int size_x, int size_y,
            const MapServerParams& params = {});

  /// The global costmap (layer "cost").
  const GridMap& map() const { return map_; }
  Provenance provenance(const Eigen::Vector2i& cell) const;
  /// Time (t_s) of the last write of a cell; NaN if never written.
  double updated_s(const Eigen::Vector2i& cell) const;
  const std::vector<std::uint8_t>& provenance_layer() const { return provenance_; }

  /// Every cell takes the prior's value at its centre (cells outside the prior stay unknown),
  /// with provenance kPrior and time t_s. Cells already written by a mode are kept.
  void InitialiseFromPrior(const GridMap& prior, const std::string& layer, double t_s = 0.0);

  /// Merges a local map written by `mode` at t_s: each overlapped global cell takes the largest
  /// known local value among the local cells whose centres it holds (or, when the local map is
  /// coarser, the local cell holding its centre), subject to priority.
  MergeStats Merge(const GridMap& local, const std::string& layer, Mode mode, double t_s);

  /// A square window of side size_m centred on center_W at resolution_m (layer "cost"): for the
  /// safe mode binarised (0 / 100, unknown −1; its own straddle-level cells kept, see
  /// MapServerParams::safe_straddle_cost), for the others the costs. A coarser window cell
  /// holds the largest known global value it covers. Parts off the global map are unknown. The
  /// origin snaps to the nearest multiple of resolution_m from the global origin.
  /// @pre size_m > 0, resolution_m > 0 (demanded).
  GridMap Window(const Eigen::Vector2d& center_W, double size_m, double resolution_m,
                 Mode mode) const;

  // --- waypoints, served in order ---
  void SetWaypoints(std::vector<Eigen::Vector2d> waypoints_W);
  const std::vector<Eigen::Vector2d>& waypoints() const { return waypoints_; }
  int current_waypoint_index() const { return current_waypoint_; }
  /// The waypoint to drive to; std::nullopt once the last one is passed (or none was set).
  std::optional<Eigen::Vector2d> CurrentWaypoint() const;
  bool IsFinalWaypoint() const;
  /// Moves to the next waypoint while the rover at p_W is within waypoint_reached_m of the
  /// current one (goal_reached_m for the final one; never skips one it has not reached).
  /// Returns true when the index changed.
  bool AdvanceWaypoints(const Eigen::Vector2d& p_W);
  /// The navigation has stopped at the end of its path to the final waypoint
  /// (ModeStatus::kWaypointReached): the goal is passed. False, and nothing changes, when the
  /// current waypoint is not the final one.
  bool ArriveAtGoal();
  /// Gives the current waypoint up and serves the next (the navigation found it unreachable);
  /// false, and nothing changes, when it is the final one or none is left.
  bool SkipWaypoint();

  // --- path collision check ---
  /// Checks `path_W` (the remaining path) against the global costmap.
  PathCheck CheckPath(const Path2& path_W) const {
    return CheckPath(path_W, params_.collision_cost, params_.check_radius_m);
  }
  /// As CheckPath(), with a collision at a known cost ≥ collision_cost within radius_m of the
  /// path (the efficient mode's guard, nav/efficient_guard.h).
  PathCheck CheckPath(const Path2& path_W, double collision_cost, double radius_m) const;
  /// CheckPath() when at least path_check_period_s has passed since the last check (the first
  /// call is always due); a collision raises the replan signal. std::nullopt when not due.
  std::optional<PathCheck> CheckPathIfDue(double t_s, const Path2& path_W);
  /// Whether CheckPathIfDue() at t_s would check (a caller can skip preparing the path).
  bool PathCheckDue(double t_s) const;
  bool replan_requested() const { return replan_requested_; }
  /// The planner took the signal (after replanning).
  void ClearReplanRequest() { replan_requested_ = false; }

 private:
  void Write(int index, float value, Provenance source, double t_s, MergeStats* stats);

  MapServerParams params_;
  GridMap map_;
  std::vector<std::uint8_t> provenance_;
  std::vector<double> updated_s_;
  std::vector<Eigen::Vector2d> waypoints_;
  int current_waypoint_{0};
  std::optional<double> last_check_s_;
  bool replan_requested_{false};
};

/// Costs as ROS OccupancyGrid int8 data (−1 unknown, 0–100), rounded.
std::vector<std::int8_t> ToOccupancyData(const std::vector<float>& cost);
/// Costs in Nav2 costmap_2d's 0–255 convention (its OccupancyGrid translation table): 0 free,
/// 1–252 scaled costs (1..98 → 1..252), 99 → 253 inscribed, 100 → 254 lethal, unknown → 255.
std::vector<std::uint8_t> ToNav2Costs(const std::vector<float>& cost);
/// A grey image of a cost layer, top row (north) first as image files expect: free 254 (white),
/// lethal 0, linear between, unknown 205 (the ROS map_server PGM convention).
std::vector<std::uint8_t> CostToGreyImage(const GridMap& map, const std::string& layer);

}  // namespace rover::nav
