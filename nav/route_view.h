#pragma once
/// Whether a classified camera image saw the ground the rover drives next. A class is a claim
/// about the ground in the image; a step down to a less cautious mode on it is sound only when
/// the route ahead lies in that image (ModeManager::OnClassification's view_covers_route). On
/// Gale (multi seed 1) the safe mode, turned away from its waypoint, classified the flat patch
/// it faced; the efficient mode then swung 95° round onto rocky ground it had never seen and
/// struck a rock at 1.8 m/s.
#include <vector>

#include <Eigen/Core>

#include "nav/path.h"

namespace rover::nav {

struct RouteViewParams {
  bool enabled{true};    ///< false: every classification counts as a view of the route
  double ahead_m{12.0};  ///< route length that must be in view, 0.5..100 m (2 m/s × 5 s + stop)
  double near_m{2.0};    ///< route nearer the camera is not required (the ground under the mast)
  double step_m{0.5};    ///< route sample spacing, 0.05..10 m

  template <class A>
  void Serialize(A* a) {
    a->Visit("enabled", &enabled);
    a->Visit("ahead_m", &ahead_m);
    a->Visit("near_m", &near_m);
    a->Visit("step_m", &step_m);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

/// The ground a camera image covers, seen from above: a wedge about the optical axis.
struct ViewWedge {
  Eigen::Vector2d p_W{0.0, 0.0};  ///< camera position on the ground plane
  double yaw_rad{0.0};            ///< optical axis heading
  double horizontal_fov_rad{1.22};
  double max_range_m{25.0};
};

/// The route from p_W through waypoints_W[next..] cut at ahead_m (fewer when the route ends).
Path2 RouteAhead(const Eigen::Vector2d& p_W, const std::vector<Eigen::Vector2d>& waypoints_W,
                 int next, double ahead_m);

/// True when every route point from near_m to ahead_m along route_W (its arc length from its
/// start) lies inside the wedge. Always true when params.enabled is false.
bool WedgeCoversRoute(const ViewWedge& view, const Path2& route_W, const RouteViewParams& params);

}  // namespace rover::nav
