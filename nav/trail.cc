#include "nav/trail.h"

#include <algorithm>

#include "nav/validate.h"

namespace rover::nav {

void TrailParams::Validate() const {
  CheckRange("spacing_m", spacing_m, 0.01, 5.0);
  CheckRange("max_length_m", max_length_m, 1.0, 1000.0);
  CheckRange("erase_radius_m", erase_radius_m, 0.01, 5.0);
  CheckRange("erase_window_m", erase_window_m, 0.0, 100.0);
}

Trail::Trail(const TrailParams& params) : params_(params) { params_.Validate(); }

void Trail::Add(const Eigen::Vector2d& p_W) {
  if (points_.empty()) {
    points_.push_back(p_W);
    return;
  }
  // retraced: p_W lies on the trail behind its end (the rover backed along it): cut the trail
  // back to there (a rover standing still, or turning on the spot, projects onto the end)
  if (points_.size() >= 2) {
    int first = static_cast<int>(points_.size()) - 2;
    double arc = 0.0;
    while (first > 0 && arc < params_.erase_window_m) {
      arc += (points_[first + 1] - points_[first]).norm();
      --first;
    }
    const PathProjection proj = ProjectOntoPath(points_, p_W, first);
    const double behind_m = PathLength(points_) - proj.arc_length_m;
    if (proj.distance_m <= params_.erase_radius_m && behind_m >= 0.5 * params_.spacing_m) {
      points_.resize(static_cast<std::size_t>(proj.segment) + 1);
      if ((p_W - points_.back()).norm() >= 0.5 * params_.spacing_m) points_.push_back(p_W);
      return;
    }
  }
  if ((p_W - points_.back()).norm() < params_.spacing_m) return;
  points_.push_back(p_W);
  // keep at most max_length_m (erasing in chunks keeps Add amortised O(window))
  if (points_.size() > 16 && length_m() > params_.max_length_m + 2.0) {
    double kept = 0.0;
    std::size_t first = points_.size() - 1;
    while (first > 0 && kept < params_.max_length_m) {
      kept += (points_[first] - points_[first - 1]).norm();
      --first;
    }
    points_.erase(points_.begin(), points_.begin() + static_cast<std::ptrdiff_t>(first));
  }
}

Path2 WalkBack(const Path2& trail_W, double length_m) {
  Path2 back;
  if (trail_W.empty()) return back;
  back.push_back(trail_W.back());
  double arc = 0.0;
  for (std::size_t i = trail_W.size() - 1; i-- > 0;) {
    const double step = (trail_W[i + 1] - trail_W[i]).norm();
    if (arc + step >= length_m) {
      const double t = step > 0.0 ? (length_m - arc) / step : 0.0;
      back.push_back(trail_W[i + 1] + t * (trail_W[i] - trail_W[i + 1]));
      return back;
    }
    arc += step;
    back.push_back(trail_W[i]);
  }
  return back;
}

}  // namespace rover::nav
