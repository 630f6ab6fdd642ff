#pragma once
/// The local navigation of the paper (§IV-B): the three modes behind one interface, switched by
/// the mode manager, with seamless transitions — the mode switched to follows the previous
/// mode's path at its own speed until it has a plan of its own, so the rover stops only when it
/// must (nothing safe to follow). The experiment runner (tools/) owns the clock, the map server
/// and the perception; it feeds this class one tick at a time.
#include <array>
#include <memory>
#include <optional>
#include <vector>

#include "nav/efficient_mode.h"
#include "nav/grid_mode.h"
#include "nav/mode_manager.h"
#include "nav/nav_params.h"
#include "nav/navigation_mode.h"
#include "nav/trail.h"

namespace rover::nav {

struct NavigatorOutput {
  DriveCommand cmd;
  Mode mode{Mode::kConservative};  ///< the mode that produced cmd
  ModeOutput mode_output;
  std::optional<ModeEvent> event;  ///< a mode switch, stop or skip decided this tick
  bool stopped{false};             ///< the manager stopped the mission (cmd is zero)
  /// The manager gave the current (intermediate) waypoint up: serve the next one
  /// (MapServer::SkipWaypoint).
  bool skip_waypoint{false};
};

class Navigator {
 public:
  /// @throws std::invalid_argument for bad params (naming the field path).
  explicit Navigator(const NavParams& params);

  ModeManager& manager() { return manager_; }
  const ModeManager& manager() const { return manager_; }
  /// The mode currently driving (follows manager().mode() at the next Step()).
  Mode active_mode() const { return active_; }
  const NavigationMode& mode(Mode m) const { return *modes_[static_cast<int>(m)]; }
  /// The path being followed.
  const Path2& path() const { return modes_[static_cast<int>(active_)]->path(); }

  /// A classifier result (std::nullopt = failure) for the manager.
  std::optional<ModeEvent> OnClassification(double t_s, std::optional<TerrainClass> terrain,
                                            bool view_covers_route = true,
                                            bool efficient_path_clear = true) {
    return manager_.OnClassification(t_s, terrain, view_covers_route, efficient_path_clear);
  }

  /// The way the rover came (ModeInput::trail_W), across modes.
  const Trail& trail() const { return trail_; }

  /// One control tick: adds the pose to the trail, applies a pending mode switch (the new mode
  /// adopts the old path), steps the active mode and reports its planning state to the manager.
  NavigatorOutput Step(const ModeInput& in);

 private:
  ModeManager manager_;
  std::array<std::unique_ptr<NavigationMode>, 3> modes_;
  Mode active_;
  Trail trail_;
};

}  // namespace rover::nav
