#pragma once
/// Planar paths: an ordered polyline of world points (path_W), and the geometry every planner
/// and controller needs on it (length, nearest point, point at arc length).
#include <Eigen/Core>
#include <vector>

namespace rover::nav {

/// An ordered polyline in the world frame. Consecutive points may coincide.
using Path2 = std::vector<Eigen::Vector2d>;

/// Total length of the polyline, m (0 for fewer than two points).
double PathLength(const Path2& path_W);

/// The closest point of a path to a query point.
struct PathProjection {
  int segment{0};             ///< index i of the segment [i, i+1] (0 for a one-point path)
  double t{0.0};              ///< position on that segment, 0..1
  double arc_length_m{0.0};   ///< arc length from the path start to the projection
  double distance_m{0.0};     ///< distance from the query point to the projection (unsigned)
  Eigen::Vector2d p_W{0, 0};  ///< the projected point
};

/// Projects p_W onto segments [first_segment, last_segment] of `path_W` (clamped to the path);
/// searching a window keeps a tracker from jumping to a far part of a self-approaching path.
/// @pre !path_W.empty() (demanded).
PathProjection ProjectOntoPath(const Path2& path_W, const Eigen::Vector2d& p_W,
                               int first_segment = 0, int last_segment = -1);

/// The point at arc length s from the start, clamped to [0, PathLength]. @pre !path_W.empty().
Eigen::Vector2d PointAtArcLength(const Path2& path_W, double s_m);

/// Points every `spacing_m` along the path (first and last point included). @pre spacing_m > 0.
Path2 ResamplePath(const Path2& path_W, double spacing_m);

}  // namespace rover::nav

namespace rover::nav {

/// The part of `path_W` ahead of p_W that lies more than skip_m (arc length) past p_W's
/// projection: what a collision check should look at, since the driven part is behind the rover
/// and the rover's own neighbourhood is what the planner lets it back out of. Empty when less
/// than skip_m remains (or the path is empty).
Path2 RemainingPath(const Path2& path_W, const Eigen::Vector2d& p_W, double skip_m = 0.0);

}  // namespace rover::nav
