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
  /// Pan the classification camera on its mast toward the route ahead (AimAtRoute), as a rover's
  /// pan-tilt mast points its Navcam, when the route leaves the view along the body: a rover
  /// turned off its route among rocks otherwise sees other ground and cannot step down. false:
  /// the camera always looks along the body (the paper's fixed camera).
  bool aim_camera{true};
  double max_pan_rad{1.5708};  ///< the mast's pan range either side of the body's heading, 0..π
  /// The route is brought this far inside the view's edge, [0, 0.5] rad.
  double pan_margin_rad{0.087};

  template <class A>
  void Serialize(A* a) {
    a->Visit("enabled", &enabled);
    a->Visit("ahead_m", &ahead_m);
    a->Visit("near_m", &near_m);
    a->Visit("step_m", &step_m);
    a->Visit("aim_camera", &aim_camera);
    a->Visit("max_pan_rad", &max_pan_rad);
    a->Visit("pan_margin_rad", &pan_margin_rad);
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

/// The camera's pan (about the body's vertical, positive to the left, within ±max_pan_rad) that
/// brings the route points from near_m to ahead_m, seen from p_W by a body heading body_yaw_rad,
/// inside a view horizontal_fov_rad wide, pan_margin_rad in from its edges, turning the camera
/// no further than that: 0 when the route is in view along the body already (the view nearest
/// the classifier's training views and the ground the body faces), the middle of the bearings'
/// span when it is wider than the view. 0 with aim_camera or enabled false, or when no route
/// point lies beyond near_m.
double AimAtRoute(const Eigen::Vector2d& p_W, double body_yaw_rad, double horizontal_fov_rad,
                  const Path2& route_W, const RouteViewParams& params);

}  // namespace rover::nav
