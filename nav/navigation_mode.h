#pragma once
/// One interface for the three navigation modes (the paper's §III-C/D/E). A mode turns the
/// rover pose, its current waypoint and (for the safe and conservative modes) a local map from
/// the map server into a path and a 10 Hz drive command. Time is passed in (t_s).
///
/// Seamless transitions: a mode switched to first adopts the path of the mode it replaces
/// (AdoptPath) and follows it at its own speed until it has a plan of its own.
#include <Eigen/Geometry>
#include <array>
#include <optional>
#include <string>
#include <utility>

#include "nav/astar.h"
#include "nav/grid_map.h"
#include "nav/mode.h"
#include "nav/path.h"
#include "nav/pure_pursuit.h"

namespace rover::nav {

/// What a mode sees at one control tick.
struct ModeInput {
  double t_s{0.0};
  Eigen::Isometry2d X_WR{Eigen::Isometry2d::Identity()};  ///< estimated pose
  double speed_mps{0.0};                                  ///< measured forward speed
  Eigen::Vector2d waypoint_W{0, 0};                       ///< current waypoint (map server)
  bool final_waypoint{false};                             ///< the rover must stop there
  /// The mode's local window from the map server (layer "cost"): binarised for the safe mode,
  /// costs for the conservative one; nullptr when there is none yet. Non-owning, valid for the
  /// call.
  const GridMap* local_map{nullptr};
  bool local_map_updated{false};  ///< a new map since the last tick (replan triggers look then)
  bool replan_signal{false};      ///< the map server found the path in collision
  /// The way the rover came, estimated positions loop-erased (nav/trail.h); the Navigator
  /// fills it. Non-owning, valid for the call; nullptr = none.
  const Path2* trail_W{nullptr};
};

/// Why a mode planned.
enum class ReplanReason {
  kNone,
  kNoPlan,  ///< no plan of its own yet (just switched to, or the last attempt failed)
  kNewWaypoint,
  kBlocked,    ///< the path meets an obstacle in the local map
  kCostAbove,  ///< the path meets cost above the mode's tolerance (conservative)
  kSignal,     ///< the map server's replan signal
  kOffPath,    ///< the rover is too far from its path (efficient)
  kHorizon,    ///< the path ends on the local map's border and the rover is close to it
};
inline constexpr std::array<std::pair<ReplanReason, const char*>, 8> kReplanReasonNames{{
    {ReplanReason::kNone, "none"},
    {ReplanReason::kNoPlan, "no_plan"},
    {ReplanReason::kNewWaypoint, "new_waypoint"},
    {ReplanReason::kBlocked, "blocked"},
    {ReplanReason::kCostAbove, "cost_above_tolerance"},
    {ReplanReason::kSignal, "replan_signal"},
    {ReplanReason::kOffPath, "off_path"},
    {ReplanReason::kHorizon, "horizon"},
}};
inline constexpr const auto& EnumNames(ReplanReason) { return kReplanReasonNames; }
inline const char* ToString(ReplanReason r) {
  return kReplanReasonNames[static_cast<int>(r)].second;
}

enum class ModeStatus {
  kFollowing,        ///< driving along a path
  kWaypointReached,  ///< at the end of a path that ends at the waypoint: the command is zero
  kNoPath,           ///< nothing safe to follow: the command is zero
};
inline constexpr std::array<std::pair<ModeStatus, const char*>, 3> kModeStatusNames{{
    {ModeStatus::kFollowing, "following"},
    {ModeStatus::kWaypointReached, "waypoint_reached"},
    {ModeStatus::kNoPath, "no_path"},
}};
inline constexpr const auto& EnumNames(ModeStatus) { return kModeStatusNames; }

struct ModeOutput {
  DriveCommand cmd;
  ModeStatus status{ModeStatus::kNoPath};
  ReplanReason replan_reason{ReplanReason::kNone};  ///< kNone: no plan attempted this tick
  std::optional<PlanStatus> plan_status;            ///< outcome of this tick's attempt
  bool has_own_plan{false};       ///< a valid plan of this mode's own (escalation watches this)
  bool following_adopted{false};  ///< driving the previous mode's path
  double cross_track_m{0.0};
  /// The motion check (nav/motion_check.h) refused the pursuit command: the cell under a wheel
  /// that refused it, and what the mode did instead ("settle": stopped before a turn on the
  /// spot; "replan": stopped, the turn is not clear; "arc_unobserved": arced, the turn would
  /// swing a wheel over unobserved ground).
  std::optional<Eigen::Vector2d> motion_blocked_at_W;
  std::string motion_fallback;
};

class NavigationMode {
 public:
  virtual ~NavigationMode() = default;
  virtual Mode mode() const = 0;
  /// One control tick: replans when a trigger fires, then pure pursuit along the path.
  virtual ModeOutput Step(const ModeInput& in) = 0;
  /// The path being followed (own or adopted); empty when none.
  virtual const Path2& path() const = 0;
  /// Takes another mode's path to follow until a plan of its own succeeds.
  virtual void AdoptPath(const Path2& path_W) = 0;
  /// Forgets every plan (a new mission).
  virtual void Reset() = 0;
};

}  // namespace rover::nav
