#include "perception/scan_registration.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

#include "nav/validate.h"

namespace rover::perception {

void ScanRegistrationParams::Validate() const {
  nav::CheckRange("max_points", max_points, 50, 1000000);
  nav::CheckRange("max_iterations", max_iterations, 1, 100);
  nav::CheckRange("max_variance_m2", max_variance_m2, 1e-12, 1.0);
  nav::CheckRange("inlier_m", inlier_m, 1e-4, 2.0);
  nav::CheckRange("max_step_m", max_step_m, 1e-4, 10.0);
  nav::CheckRange("max_slope_deg", max_slope_deg, 1e-3, 89.9);
  nav::CheckRange("huber_m", huber_m, 1e-5, 1.0);
  nav::CheckRange("point_sigma_m", point_sigma_m, 1e-5, 1.0);
  nav::CheckRange("min_points", min_points, 3, 1000000);
  nav::CheckRange("max_correction_m", max_correction_m, 1e-4, 100.0);
  nav::CheckRange("max_rms_m", max_rms_m, 1e-5, 1.0);
  nav::CheckRange("odometry_sigma_min_m", odometry_sigma_min_m, 1e-6, 10.0);
  nav::CheckRange("odometry_sigma_frac", odometry_sigma_frac, 0.0, 1.0);
  nav::CheckRange("odometry_sigma_per_rad_m", odometry_sigma_per_rad_m, 0.0, 10.0);
  nav::CheckRange("yaw_sigma_rad", yaw_sigma_rad, 1e-6, 1.0);
  nav::CheckRange("z_sigma_m", z_sigma_m, 1e-6, 100.0);
  nav::CheckRange("tilt_sigma_rad", tilt_sigma_rad, 1e-6, 1.0);
}

namespace {

Eigen::Matrix3d Rotation(const Eigen::Vector3d& w) {
  const double a = w.norm();
  return a > 0.0 ? Eigen::AngleAxisd(a, w / a).toRotationMatrix() : Eigen::Matrix3d::Identity();
}

}  // namespace

Eigen::Isometry3d PoseCorrection::Transform() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Rotation(rotation_rad);
  T.translation() = pivot_W - T.linear() * pivot_W + translation_m;
  return T;
}

namespace {

struct Surface {
  double h, hx, hy;  // height and its gradient
  double variance;   // the largest of the four cells'
};

// The map's surface at (x, y): bilinear between the four cell centres around it, all of which
// must be known at least max_var well and span at most max_step in height beyond the ground's
// own rise, on ground no steeper than max_gradient.
std::optional<Surface> SurfaceAt(const ElevationMap& map, double x, double y, double max_var,
                                 double max_step, double max_gradient) {
  const double res = map.params().resolution_m;
  const double u = x / res - 0.5, v = y / res - 0.5;
  const double fu = std::floor(u), fv = std::floor(v);
  const long i = static_cast<long>(fu), j = static_cast<long>(fv);
  const double a = u - fu, b = v - fv;
  double z[2][2];
  double var = 0.0;
  for (int dj = 0; dj < 2; ++dj)
    for (int di = 0; di < 2; ++di) {
      const auto c = map.CellAt(i + di, j + dj);
      if (!c || !(c->variance_m2 <= max_var)) return std::nullopt;
      z[dj][di] = c->height_m;
      var = std::max(var, static_cast<double>(c->variance_m2));
    }
  // an edge: the patch spans more height than the ground's own rise across it, the rise taken
  // from the gradient over the 4 × 4 cells around it (an edge inside the patch barely tilts
  // that); or the ground there is steeper than any the rover drives
  double gx = 0.0, gy = 0.0;
  const auto mean2 = [&](long x0, long y0, long x1, long y1) -> std::optional<double> {
    const auto c0 = map.CellAt(x0, y0), c1 = map.CellAt(x1, y1);
    if (!c0 || !c1) return std::nullopt;
    return 0.5 * (c0->height_m + c1->height_m);
  };
  const auto west = mean2(i - 1, j, i - 1, j + 1), east = mean2(i + 2, j, i + 2, j + 1);
  const auto south = mean2(i, j - 1, i + 1, j - 1), north = mean2(i, j + 2, i + 1, j + 2);
  if (west && east) gx = (*east - *west) / (3.0 * res);
  if (south && north) gy = (*north - *south) / (3.0 * res);
  if (gx * gx + gy * gy > max_gradient * max_gradient) return std::nullopt;
  const double lo = std::min({z[0][0], z[0][1], z[1][0], z[1][1]});
  const double hi = std::max({z[0][0], z[0][1], z[1][0], z[1][1]});
  if (hi - lo - res * (std::abs(gx) + std::abs(gy)) > max_step) return std::nullopt;
  Surface s;
  s.variance = var;
  s.h = (1 - b) * ((1 - a) * z[0][0] + a * z[0][1]) + b * ((1 - a) * z[1][0] + a * z[1][1]);
  s.hx = ((1 - b) * (z[0][1] - z[0][0]) + b * (z[1][1] - z[1][0])) / res;
  s.hy = ((1 - a) * (z[1][0] - z[0][0]) + a * (z[1][1] - z[0][1])) / res;
  return s;
}

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct Normal {
  Matrix6d H{Matrix6d::Zero()};
  Vector6d g{Vector6d::Zero()};
  double wr2{0.0}, w{0.0};
  int used{0};
};

// The normal equations of the points moved by θ = (t, ω) about the pivot.
Normal Accumulate(const ElevationMap& map, const std::vector<Eigen::Vector3f>& points, int stride,
                  const Eigen::Vector3d& c, const Vector6d& theta, const ScanRegistrationParams& p) {
  Normal n;
  const Eigen::Matrix3d R = Rotation(theta.tail<3>());
  const Eigen::Vector3d t = theta.head<3>();
  const double max_gradient = std::tan(p.max_slope_deg * std::numbers::pi / 180.0);
  for (std::size_t k = 0; k < points.size(); k += stride) {
    const Eigen::Vector3d pt = points[k].cast<double>();
    if (!pt.allFinite()) continue;
    const Eigen::Vector3d q = R * (pt - c);
    const Eigen::Vector3d moved = c + q + t;
    const auto s = SurfaceAt(map, moved.x(), moved.y(), p.max_variance_m2, p.max_step_m,
                             max_gradient);
    if (!s) continue;
    const double r = moved.z() - s->h;
    if (std::abs(r) > p.inlier_m) continue;
    const double huber = std::abs(r) <= p.huber_m ? 1.0 : p.huber_m / std::abs(r);
    const double w = huber / (p.point_sigma_m * p.point_sigma_m + s->variance);
    const Eigen::Vector3d normal(-s->hx, -s->hy, 1.0);
    Vector6d J;
    J << normal, q.cross(normal);
    n.H.noalias() += w * J * J.transpose();
    n.g.noalias() += w * r * J;
    n.wr2 += huber * r * r;
    n.w += huber;
    ++n.used;
  }
  return n;
}

}  // namespace

ScanRegistration RegisterScan(const ElevationMap& map, const std::vector<Eigen::Vector3f>& points_W,
                              const Eigen::Vector3d& pivot_W, double driven_since_fix_m,
                              const ScanRegistrationParams& p, double turned_since_fix_rad) {
  ScanRegistration out;
  out.correction.pivot_W = pivot_W;
  const int stride = std::max<int>(
      1, static_cast<int>((points_W.size() + p.max_points - 1) / std::max(1, p.max_points)));
  const double sxy = p.odometry_sigma_min_m +
                     p.odometry_sigma_frac * std::max(0.0, driven_since_fix_m) +
                     p.odometry_sigma_per_rad_m * std::max(0.0, turned_since_fix_rad);
  const auto inv2 = [](double sigma) { return 1.0 / (sigma * sigma); };
  Matrix6d prior = Matrix6d::Zero();
  prior.diagonal() << inv2(sxy), inv2(sxy), inv2(p.z_sigma_m), inv2(p.tilt_sigma_rad),
      inv2(p.tilt_sigma_rad), inv2(p.yaw_sigma_rad);
  Vector6d theta = Vector6d::Zero();
  Normal n;
  bool moved = true;  // θ changed since n was accumulated
  for (int it = 0; it < p.max_iterations; ++it) {
    n = Accumulate(map, points_W, stride, pivot_W, theta, p);
    moved = false;
    if (it == 0) out.rms_before_m = n.w > 0 ? std::sqrt(n.wr2 / n.w) : 0.0;
    if (n.used < p.min_points) break;
    const Matrix6d H = n.H + prior;
    const Vector6d g = n.g + prior * theta;
    const Vector6d step = -H.ldlt().solve(g);
    if (!step.allFinite()) break;
    theta += step;
    moved = true;
    out.iterations = it + 1;
    if (step.head<3>().norm() < 1e-4 && step.tail<3>().norm() < 1e-5) break;
  }
  if (moved) n = Accumulate(map, points_W, stride, pivot_W, theta, p);  // the final statistics
  out.points_used = n.used;
  out.rms_after_m = n.w > 0 ? std::sqrt(n.wr2 / n.w) : 0.0;
  out.information = n.H + prior;
  out.prior_information = prior;
  out.correction.translation_m = theta.head<3>();
  out.correction.rotation_rad = theta.tail<3>();
  if (n.used < p.min_points) {
    out.reason = "too few points on known map cells (" + std::to_string(n.used) + " < " +
                 std::to_string(p.min_points) + ")";
  } else if (theta.head<2>().norm() > p.max_correction_m) {
    out.reason = "horizontal correction beyond max_correction_m";
  } else if (out.rms_after_m > p.max_rms_m) {
    out.reason = "matched points too far off the map surface";
  } else {
    out.accepted = true;
  }
  if (!out.accepted) out.correction = PoseCorrection{{0, 0, 0}, {0, 0, 0}, pivot_W};
  return out;
}

ScanRegistration RegisterCloud(const ElevationMap& map, const std::vector<Eigen::Vector3f>& points_L,
                               const Eigen::Isometry3d& X_WL, const Eigen::Vector3d& pivot_W,
                               double driven_since_fix_m, const ScanRegistrationParams& params,
                               double turned_since_fix_rad) {
  const double r_min = map.params().min_range_m, r_max = map.params().max_range_m;
  std::vector<Eigen::Vector3f> points_W;
  points_W.reserve(points_L.size());
  for (const auto& q : points_L) {
    const Eigen::Vector3d p = q.cast<double>();
    const double r = p.norm();
    if (r >= r_min && r <= r_max) points_W.push_back((X_WL * p).cast<float>());
  }
  return RegisterScan(map, points_W, pivot_W, driven_since_fix_m, params, turned_since_fix_rad);
}

}  // namespace rover::perception
