#include "nav/pure_pursuit.h"

#include <algorithm>
#include <cmath>

#include "nav/demand.h"
#include "nav/validate.h"

namespace rover::nav {

namespace {

/// The arc's curvature from the rover to a point c_R in its frame, 2·y/d², clamped to ±max_k;
/// full lock toward a point behind the rover.
double CurvatureToward(const Eigen::Vector2d& c_R, double max_k) {
  const double d2 = c_R.squaredNorm();
  if (c_R.x() < 0.0) return (c_R.y() >= 0.0 ? 1.0 : -1.0) * max_k;
  return std::clamp(d2 > 1e-12 ? 2.0 * c_R.y() / d2 : 0.0, -max_k, max_k);
}

}  // namespace

void PurePursuitParams::Validate() const {
  CheckRange("lookahead_gain_s", lookahead_gain_s, 0.0, 10.0);
  CheckRange("min_lookahead_m", min_lookahead_m, 0.1, 20.0);
  CheckRange("max_lookahead_m", max_lookahead_m, min_lookahead_m, 50.0);
  CheckRange("max_curvature_per_m", max_curvature_per_m, 0.001, 100.0);
  CheckRange("regulated_min_radius_m", regulated_min_radius_m, 0.0, 100.0);
  CheckRange("approach_distance_m", approach_distance_m, 0.0, 100.0);
  CheckRange("curvature_lookahead_m", curvature_lookahead_m, 0.0, 50.0);
  CheckRange("cross_track_slow_m", cross_track_slow_m, 0.0, 10.0);
  CheckRange("min_speed_mps", min_speed_mps, 0.0, 5.0);
  CheckRange("goal_tolerance_m", goal_tolerance_m, 0.01, 10.0);
  CheckRange("search_window_m", search_window_m, 0.5, 100.0);
  CheckRange("rotate_min_angle_rad", rotate_min_angle_rad, 0.0, M_PI);
  CheckRange("rotate_yaw_rate_radps", rotate_yaw_rate_radps, 1e-3, 10.0);
}

PurePursuitOutput PurePursuitStep(const Eigen::Isometry2d& X_WR, const Path2& path_W,
                                  double target_speed_mps, double measured_speed_mps,
                                  const PurePursuitParams& params, PurePursuitState* state) {
  ROVER_DEMAND(!path_W.empty() && state != nullptr);
  PurePursuitOutput out;
  const Eigen::Vector2d p = X_WR.translation();
  const int num_segments = std::max(0, static_cast<int>(path_W.size()) - 1);

  // progress: project onto the segments from the last one to a window ahead
  int last = state->segment;
  double ahead = 0.0;
  while (last + 1 < num_segments && ahead < params.search_window_m) {
    ahead += (path_W[last + 1] - path_W[last]).norm();
    ++last;
  }
  const PathProjection proj = ProjectOntoPath(path_W, p, state->segment, last);
  state->segment = proj.segment;
  out.cross_track_m = proj.distance_m;
  const double length = PathLength(path_W);
  out.remaining_m = std::max(0.0, length - proj.arc_length_m);

  // the end of the path
  const double to_end = (path_W.back() - p).norm();
  if (to_end <= params.goal_tolerance_m) {
    out.goal_reached = true;
    out.carrot_W = path_W.back();
    return out;
  }

  // dynamic look-ahead and the carrot
  out.lookahead_m = std::clamp(params.lookahead_gain_s * std::abs(measured_speed_mps),
                               params.min_lookahead_m, params.max_lookahead_m);
  out.carrot_W = PointAtArcLength(path_W, proj.arc_length_m + out.lookahead_m);
  // a projection past the end (or an end closer than the look-ahead) aims at the end itself
  if (out.remaining_m < out.lookahead_m) out.carrot_W = path_W.back();

  // curvature toward the carrot, in the body frame
  const Eigen::Vector2d c_R = X_WR.inverse() * out.carrot_W;
  const double d2 = c_R.squaredNorm();
  out.heading_error_rad = d2 > 1e-12 ? std::atan2(c_R.y(), c_R.x()) : 0.0;

  // turn on the spot toward a carrot far off the heading (with hysteresis)
  if (params.rotate_min_angle_rad > 0.0) {
    const double err = std::abs(out.heading_error_rad);
    if (err > params.rotate_min_angle_rad) state->rotating = true;
    if (err < 0.5 * params.rotate_min_angle_rad) state->rotating = false;
    if (state->rotating) {
      const double w = std::min(params.rotate_yaw_rate_radps, 2.0 * err);
      out.rotating_in_place = true;
      out.cmd.v_mps = 0.0;
      out.cmd.omega_radps = out.heading_error_rad >= 0.0 ? w : -w;
      out.cmd.curvature_per_m =
          (out.heading_error_rad >= 0.0 ? 1.0 : -1.0) * params.max_curvature_per_m;
      return out;
    }
  }
  const double kappa = CurvatureToward(c_R, params.max_curvature_per_m);

  // regulated speed: tight turns (the steering's curvature, or the path's bend ahead), then the
  // approach to the end
  double v = target_speed_mps;
  double kappa_reg = kappa;
  if (params.curvature_lookahead_m > 0.0) {
    const Eigen::Vector2d q_W =
        out.remaining_m < params.curvature_lookahead_m
            ? path_W.back()
            : PointAtArcLength(path_W, proj.arc_length_m + params.curvature_lookahead_m);
    kappa_reg = CurvatureToward(X_WR.inverse() * q_W, params.max_curvature_per_m);
  }
  const double radius = std::abs(kappa_reg) > 1e-12 ? 1.0 / std::abs(kappa_reg) : 1e12;
  if (radius < params.regulated_min_radius_m) v *= radius / params.regulated_min_radius_m;
  if (params.cross_track_slow_m > 0.0 && proj.distance_m > params.cross_track_slow_m)
    v *= params.cross_track_slow_m / proj.distance_m;
  const double approach = std::min(to_end, out.remaining_m + proj.distance_m);
  if (params.approach_distance_m > 0.0 && approach < params.approach_distance_m)
    v *= approach / params.approach_distance_m;
  v = std::max(v, std::min(params.min_speed_mps, target_speed_mps));
  out.cmd.v_mps = v;
  out.cmd.curvature_per_m = kappa;
  out.cmd.omega_radps = v * kappa;
  return out;
}

}  // namespace rover::nav
