#include "nav/path.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "nav/demand.h"

namespace rover::nav {

double PathLength(const Path2& path_W) {
  double length = 0.0;
  for (std::size_t i = 1; i < path_W.size(); ++i) length += (path_W[i] - path_W[i - 1]).norm();
  return length;
}

PathProjection ProjectOntoPath(const Path2& path_W, const Eigen::Vector2d& p_W, int first_segment,
                               int last_segment) {
  ROVER_DEMAND(!path_W.empty());
  PathProjection best;
  best.p_W = path_W.front();
  best.distance_m = (p_W - path_W.front()).norm();
  const int num_segments = static_cast<int>(path_W.size()) - 1;
  if (num_segments <= 0) return best;
  first_segment = std::clamp(first_segment, 0, num_segments - 1);
  last_segment =
      last_segment < 0 ? num_segments - 1 : std::clamp(last_segment, 0, num_segments - 1);
  // arc length up to the first searched segment
  double s0 = 0.0;
  for (int i = 0; i < first_segment; ++i) s0 += (path_W[i + 1] - path_W[i]).norm();
  best.distance_m = std::numeric_limits<double>::infinity();
  for (int i = first_segment; i <= last_segment; ++i) {
    const Eigen::Vector2d a = path_W[i], d = path_W[i + 1] - path_W[i];
    const double len2 = d.squaredNorm();
    const double t = len2 > 0.0 ? std::clamp((p_W - a).dot(d) / len2, 0.0, 1.0) : 0.0;
    const Eigen::Vector2d q = a + t * d;
    const double dist = (p_W - q).norm();
    // strict < keeps the earliest of equally close segments
    if (dist < best.distance_m) {
      best.segment = i;
      best.t = t;
      best.p_W = q;
      best.distance_m = dist;
      best.arc_length_m = s0 + t * std::sqrt(len2);
    }
    s0 += std::sqrt(len2);
  }
  return best;
}

Eigen::Vector2d PointAtArcLength(const Path2& path_W, double s_m) {
  ROVER_DEMAND(!path_W.empty());
  if (s_m <= 0.0) return path_W.front();
  for (std::size_t i = 1; i < path_W.size(); ++i) {
    const double len = (path_W[i] - path_W[i - 1]).norm();
    if (s_m <= len && len > 0.0) return path_W[i - 1] + (s_m / len) * (path_W[i] - path_W[i - 1]);
    s_m -= len;
  }
  return path_W.back();
}

Path2 ResamplePath(const Path2& path_W, double spacing_m) {
  ROVER_DEMAND(spacing_m > 0.0);
  Path2 out;
  if (path_W.empty()) return out;
  const double length = PathLength(path_W);
  const int n = static_cast<int>(std::floor(length / spacing_m));
  out.reserve(n + 2);
  for (int i = 0; i <= n; ++i) out.push_back(PointAtArcLength(path_W, i * spacing_m));
  if (out.size() == 1 || (out.back() - path_W.back()).norm() > 1e-9) out.push_back(path_W.back());
  return out;
}

}  // namespace rover::nav

namespace rover::nav {

Path2 RemainingPath(const Path2& path_W, const Eigen::Vector2d& p_W, double skip_m) {
  if (path_W.empty()) return {};
  const PathProjection here = ProjectOntoPath(path_W, p_W);
  const double from = here.arc_length_m + std::max(0.0, skip_m);
  if (from > PathLength(path_W)) return {};
  Path2 out{PointAtArcLength(path_W, from)};
  double arc = 0.0;
  for (std::size_t i = 1; i < path_W.size(); ++i) {
    arc += (path_W[i] - path_W[i - 1]).norm();
    if (arc > from + 1e-12) out.push_back(path_W[i]);
  }
  return out;
}

}  // namespace rover::nav
