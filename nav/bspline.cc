#include "nav/bspline.h"

#include <algorithm>
#include <cmath>

#include "nav/demand.h"
#include "nav/pose2.h"
#include "nav/straddle.h"
#include "nav/validate.h"

namespace rover::nav {
namespace {

// positive angle in [0, 2π); a hair below 2π is rounding of 0 (a goal dead ahead), so 0
double PositiveAngle(double a) {
  a = std::fmod(a, 2.0 * M_PI);
  if (a < 0.0) a += 2.0 * M_PI;
  return a > 2.0 * M_PI - 1e-9 ? 0.0 : a;
}

struct CsGuide {
  bool feasible{false};
  double length_m{0.0};
  Path2 control;
};

// the turn-then-straight guide on side `side` (+1 left, −1 right), sampled every `spacing`
CsGuide MakeCsGuide(const Eigen::Vector2d& p, double yaw, const Eigen::Vector2d& g, double radius,
                    int side, double spacing) {
  CsGuide guide;
  const Eigen::Vector2d heading(std::cos(yaw), std::sin(yaw));
  const Eigen::Vector2d normal(-heading.y(), heading.x());
  const Eigen::Vector2d c = p + side * radius * normal;
  const Eigen::Vector2d v = g - c;
  const double d = v.norm();
  if (d < radius * (1.0 + 1e-9)) return guide;
  // tangent point of the line from the circle to the goal, for motion around c in `side` sense
  const double alpha = std::acos(radius / d);
  const double phi_t = std::atan2(v.y(), v.x()) - side * alpha;
  const double phi_0 = std::atan2(p.y() - c.y(), p.x() - c.x());
  const double sweep = side > 0 ? PositiveAngle(phi_t - phi_0) : PositiveAngle(phi_0 - phi_t);
  const Eigen::Vector2d tangent_point =
      c + radius * Eigen::Vector2d(std::cos(phi_t), std::sin(phi_t));
  const double arc = radius * sweep;
  const double straight = (g - tangent_point).norm();
  guide.feasible = true;
  guide.length_m = arc + straight;
  // control points: evenly along arc and straight, ends exact
  const int n = std::max(2, static_cast<int>(std::ceil(guide.length_m / spacing)));
  guide.control.reserve(n + 1);
  for (int k = 0; k <= n; ++k) {
    const double s = guide.length_m * k / n;
    if (s <= arc) {
      const double phi = phi_0 + side * (s / radius);
      guide.control.push_back(c + radius * Eigen::Vector2d(std::cos(phi), std::sin(phi)));
    } else {
      const double u = straight > 0.0 ? (s - arc) / straight : 1.0;
      guide.control.push_back(tangent_point + u * (g - tangent_point));
    }
  }
  guide.control.front() = p;
  guide.control.back() = g;
  return guide;
}

// the step factor under p; −1 (blocked) off the map
float FactorAt(const GridMap& map, const std::vector<float>& factors, const Eigen::Vector2d& p) {
  const auto c = map.CellOf(p);
  return c ? factors[map.Index(*c)] : -1.0f;
}

}  // namespace

CubicBSpline::CubicBSpline(const std::vector<Eigen::Vector2d>& control_points)
    : control_(control_points) {
  ROVER_DEMAND(control_points.size() >= 2);
  const auto& p = control_points;
  const std::size_t n = p.size();
  padded_.reserve(n + 2);
  padded_.push_back(2.0 * p[0] - p[1]);
  padded_.insert(padded_.end(), p.begin(), p.end());
  padded_.push_back(2.0 * p[n - 1] - p[n - 2]);
}

Eigen::Vector2d CubicBSpline::Evaluate(int segment, double t, int derivative) const {
  ROVER_DEMAND(segment >= 0 && segment < num_segments() && derivative >= 0 && derivative <= 3);
  const Eigen::Vector2d& p0 = padded_[segment];
  const Eigen::Vector2d& p1 = padded_[segment + 1];
  const Eigen::Vector2d& p2 = padded_[segment + 2];
  const Eigen::Vector2d& p3 = padded_[segment + 3];
  // uniform cubic basis and its derivatives
  switch (derivative) {
    case 0: {
      const double t2 = t * t, t3 = t2 * t, s = 1.0 - t;
      return (s * s * s * p0 + (3 * t3 - 6 * t2 + 4) * p1 + (-3 * t3 + 3 * t2 + 3 * t + 1) * p2 +
              t3 * p3) /
             6.0;
    }
    case 1: {
      const double t2 = t * t, s = 1.0 - t;
      return (-s * s * p0 + (3 * t2 - 4 * t) * p1 + (-3 * t2 + 2 * t + 1) * p2 + t2 * p3) / 2.0;
    }
    case 2:
      return (1 - t) * p0 + (3 * t - 2) * p1 + (1 - 3 * t) * p2 + t * p3;
    default:
      return -p0 + 3 * p1 - 3 * p2 + p3;
  }
}

Eigen::Vector2d CubicBSpline::At(double u) const {
  u = std::clamp(u, 0.0, static_cast<double>(num_segments()));
  const int seg = std::min(static_cast<int>(u), num_segments() - 1);
  return Evaluate(seg, u - seg);
}

double CubicBSpline::Curvature(int segment, double t) const {
  const Eigen::Vector2d d1 = Evaluate(segment, t, 1), d2 = Evaluate(segment, t, 2);
  const double speed = d1.norm();
  if (speed < 1e-12) return 0.0;
  return (d1.x() * d2.y() - d1.y() * d2.x()) / (speed * speed * speed);
}

double CubicBSpline::MaxCurvature(int samples_per_segment) const {
  double k = 0.0;
  for (int s = 0; s < num_segments(); ++s)
    for (int i = 0; i <= samples_per_segment; ++i)
      k = std::max(k, std::abs(Curvature(s, static_cast<double>(i) / samples_per_segment)));
  return k;
}

Path2 CubicBSpline::Sample(double max_step_m) const {
  ROVER_DEMAND(max_step_m > 0.0);
  Path2 out;
  out.push_back(control_.front());
  for (int s = 0; s < num_segments(); ++s) {
    // a segment is no longer than its control polygon: split by that length
    const double hull = (padded_[s + 1] - padded_[s]).norm() +
                        (padded_[s + 2] - padded_[s + 1]).norm() +
                        (padded_[s + 3] - padded_[s + 2]).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(hull / 3.0 / max_step_m)));
    for (int i = 1; i <= n; ++i) out.push_back(Evaluate(s, static_cast<double>(i) / n));
  }
  out.back() = control_.back();
  return out;
}

void CurvePathParams::Validate() const {
  CheckRange("min_turn_radius_m", min_turn_radius_m, 0.0, 100.0);
  CheckRange("control_spacing_m", control_spacing_m, 0.05, 10.0);
  CheckRange("sample_step_m", sample_step_m, 0.01, 5.0);
}

void SmoothingParams::Validate() const {
  CheckRange("control_spacing_m", control_spacing_m, 0.05, 20.0);
  CheckRange("max_deviation_m", max_deviation_m, 0.0, 5.0);
  CheckRange("sample_step_m", sample_step_m, 0.01, 5.0);
}

CurvePath CurvePathToWaypoint(const Eigen::Isometry2d& X_WR, const Eigen::Vector2d& waypoint_W,
                              const CurvePathParams& params) {
  const Eigen::Vector2d p = X_WR.translation();
  const double yaw = Yaw(X_WR);
  CurvePath out;
  if ((waypoint_W - p).norm() < 1e-9) {
    out.path_W = {p, waypoint_W};
    out.control_W = out.path_W;
    return out;
  }
  const double k_max = params.min_turn_radius_m > 0.0 ? 1.0 / params.min_turn_radius_m : 0.0;
  // no bound: a straight guide from the rover is as good as any
  double radius = std::max(params.min_turn_radius_m * 1.02, 1e-3);
  for (int attempt = 0; attempt < 24; ++attempt, radius *= 1.15) {
    const double spacing = std::min(params.control_spacing_m, 0.25 * radius);
    const CsGuide left = MakeCsGuide(p, yaw, waypoint_W, radius, +1, spacing);
    const CsGuide right = MakeCsGuide(p, yaw, waypoint_W, radius, -1, spacing);
    const CsGuide* best = nullptr;
    if (left.feasible) best = &left;
    if (right.feasible && (!best || right.length_m < best->length_m)) best = &right;
    if (!best) continue;  // both circles hold the goal: only with rounding at d ≈ radius
    const CubicBSpline spline(best->control);
    const double k = spline.MaxCurvature();
    out.path_W = spline.Sample(params.sample_step_m);
    out.control_W = best->control;
    out.max_curvature_per_m = k;
    out.turn_radius_m = radius;
    if (k_max == 0.0 || k <= k_max) return out;
  }
  // unreachable in practice: the guide radius grew 24× past the bound; the result says its k
  return out;
}

SmoothedPath SmoothPathInFreeSpace(const Path2& path_W, const GridMap& map,
                                   const std::vector<float>& factors, const SmoothingParams& params,
                                   const std::vector<std::uint8_t>* straddle_masks,
                                   const StraddleParams* exact_tracks, const std::string& layer) {
  SmoothedPath out;
  out.path_W = path_W;
  if (path_W.size() < 3) return out;
  const double length = PathLength(path_W);
  // the costliest cell the input crosses: the smooth path may not enter a costlier one
  float max_factor = 0.0f;
  for (const auto& q : ResamplePath(path_W, 0.5 * map.resolution_m()))
    max_factor = std::max(max_factor, FactorAt(map, factors, q));
  for (double spacing = std::min(params.control_spacing_m, length / 2.0);
       spacing >= map.resolution_m() * 0.999; spacing /= 2.0) {
    const Path2 control = ResamplePath(path_W, spacing);
    if (control.size() < 2) break;
    const CubicBSpline spline(control);
    Path2 samples = spline.Sample(params.sample_step_m);
    bool ok = true;
    const bool exact = exact_tracks && exact_tracks->enabled() && samples.size() > 1;
    const std::size_t stride =
        std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(0.1 / params.sample_step_m)));
    for (std::size_t k = 0; k < samples.size(); ++k) {
      const Eigen::Vector2d& q = samples[k];
      const float f = FactorAt(map, factors, q);
      if (f < 0.0f || f > max_factor ||
          ProjectOntoPath(path_W, q).distance_m > params.max_deviation_m) {
        ok = false;
        break;
      }
      if (exact && (k % stride == 0 || k + 1 == samples.size())) {
        const Eigen::Vector2d d = k + 1 < samples.size() ? Eigen::Vector2d(samples[k + 1] - q)
                                                         : Eigen::Vector2d(q - samples[k - 1]);
        if (!TracksClearAt(map, layer, *exact_tracks,
                           MakePose2(q.x(), q.y(), std::atan2(d.y(), d.x())))) {
          ok = false;
          break;
        }
      } else if (!exact && straddle_masks && !straddle_masks->empty() && samples.size() > 1) {
        const Eigen::Vector2d d = k + 1 < samples.size() ? Eigen::Vector2d(samples[k + 1] - q)
                                                         : Eigen::Vector2d(q - samples[k - 1]);
        if (!TracksClear(map, *straddle_masks, q, d.x(), d.y())) {
          ok = false;
          break;
        }
      }
    }
    if (!ok) continue;
    out.path_W = std::move(samples);
    out.smoothed = true;
    out.max_curvature_per_m = spline.MaxCurvature();
    return out;
  }
  return out;
}

}  // namespace rover::nav
