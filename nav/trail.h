#pragma once
/// The way the rover came: its recent positions, loop-erased, so that a rover walled in where it
/// stands can retrace ground its wheels have just been on (GridModeParams::retreat_m). Backing
/// along the trail shortens it again, and a turn on the spot adds nothing, so the trail is a
/// simple polyline from where the rover was to where it is.
#include <Eigen/Core>

#include "nav/path.h"

namespace rover::nav {

struct TrailParams {
  double spacing_m{0.1};  ///< a point is added once the rover is this far from the last, 0.01..5
  double max_length_m{30.0};  ///< the oldest points go beyond this length, 1..1000 m
  /// A new position this close to one of the trail's points within erase_window_m of its end
  /// cuts the trail back to that point (the rover retraced its way), 0.01..5 m.
  double erase_radius_m{0.15};
  double erase_window_m{5.0};  ///< 0..100 m

  template <class A>
  void Serialize(A* a) {
    a->Visit("spacing_m", &spacing_m);
    a->Visit("max_length_m", &max_length_m);
    a->Visit("erase_radius_m", &erase_radius_m);
    a->Visit("erase_window_m", &erase_window_m);
  }
  void Validate() const;
};

/// A trail (oldest point first) walked back from its end over at most length_m: the latest point
/// first, the last one interpolated.
Path2 WalkBack(const Path2& trail_W, double length_m);

class Trail {
 public:
  /// @throws std::invalid_argument for bad params (naming the field).
  explicit Trail(const TrailParams& params = {});

  /// The rover is at p_W now.
  void Add(const Eigen::Vector2d& p_W);
  void Clear() { points_.clear(); }
  /// Oldest first; the last point is the latest position added.
  const Path2& points() const { return points_; }
  /// Length of the trail, m.
  double length_m() const { return PathLength(points_); }
  /// The trail walked back from its end over at most length_m: the latest point first.
  Path2 Back(double length_m) const { return WalkBack(points_, length_m); }

 private:
  TrailParams params_;
  Path2 points_;
};

}  // namespace rover::nav
