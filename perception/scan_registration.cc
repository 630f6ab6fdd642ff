#include "perception/scan_registration.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <optional>

#include "nav/validate.h"

namespace rover::perception {

void ScanRegistrationParams::Validate() const {
  nav::CheckRange("max_points", max_points, 50, 1000000);
  nav::CheckRange("max_iterations", max_iterations, 1, 100);
  nav::CheckRange("max_variance_m2", max_variance_m2, 1e-12, 1.0);
  nav::CheckRange("inlier_m", inlier_m, 1e-4, 2.0);
  nav::CheckRange("huber_m", huber_m, 1e-5, 1.0);
  nav::CheckRange("point_sigma_m", point_sigma_m, 1e-5, 1.0);
  nav::CheckRange("min_points", min_points, 3, 1000000);
  nav::CheckRange("max_correction_m", max_correction_m, 1e-4, 100.0);
  nav::CheckRange("max_rms_m", max_rms_m, 1e-5, 1.0);
  nav::CheckRange("odometry_sigma_min_m", odometry_sigma_min_m, 1e-6, 10.0);
  nav::CheckRange("odometry_sigma_frac", odometry_sigma_frac, 0.0, 1.0);
  nav::CheckRange("yaw_sigma_rad", yaw_sigma_rad, 1e-6, 1.0);
  nav::CheckRange("z_sigma_m", z_sigma_m, 1e-6, 100.0);
}

Eigen::Isometry3d PoseCorrection::Transform() const {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = pivot_W - T.linear() * pivot_W + translation_m;
  return T;
}

namespace {

struct Surface {
  double h, hx, hy;  // height and its gradient
  double variance;   // the largest of the four cells'
};

// The map's surface at (x, y): bilinear between the four cell centres around it, all of which
// must be known at least max_variance well.
std::optional<Surface> SurfaceAt(const ElevationMap& map, double x, double y, double max_var) {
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
  Surface s;
  s.variance = var;
  s.h = (1 - b) * ((1 - a) * z[0][0] + a * z[0][1]) + b * ((1 - a) * z[1][0] + a * z[1][1]);
  s.hx = ((1 - b) * (z[0][1] - z[0][0]) + b * (z[1][1] - z[1][0])) / res;
  s.hy = ((1 - a) * (z[1][0] - z[0][0]) + a * (z[1][1] - z[0][1])) / res;
  return s;
}

struct Normal {
  Eigen::Matrix4d H{Eigen::Matrix4d::Zero()};
  Eigen::Vector4d g{Eigen::Vector4d::Zero()};
  double wr2{0.0}, w{0.0};
  int used{0};
};

// The normal equations of the points moved by θ about the pivot.
Normal Accumulate(const ElevationMap& map, const std::vector<Eigen::Vector3f>& points, int stride,
                  const Eigen::Vector3d& c, const Eigen::Vector4d& theta,
                  const ScanRegistrationParams& p) {
  Normal n;
  const double cy = std::cos(theta[3]), sy = std::sin(theta[3]);
  for (std::size_t k = 0; k < points.size(); k += stride) {
    const Eigen::Vector3d pt = points[k].cast<double>();
    if (!pt.allFinite()) continue;
    const double qx = cy * (pt.x() - c.x()) - sy * (pt.y() - c.y());
    const double qy = sy * (pt.x() - c.x()) + cy * (pt.y() - c.y());
    const double x = c.x() + qx + theta[0], y = c.y() + qy + theta[1];
    const double z = pt.z() + theta[2];
    const auto s = SurfaceAt(map, x, y, p.max_variance_m2);
    if (!s) continue;
    const double r = z - s->h;
    if (std::abs(r) > p.inlier_m) continue;
    const double huber = std::abs(r) <= p.huber_m ? 1.0 : p.huber_m / std::abs(r);
    const double w = huber / (p.point_sigma_m * p.point_sigma_m + s->variance);
    const Eigen::Vector4d J(-s->hx, -s->hy, 1.0, -(s->hx * -qy + s->hy * qx));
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
                              const ScanRegistrationParams& p) {
  ScanRegistration out;
  out.correction.pivot_W = pivot_W;
  const int stride = std::max<int>(
      1, static_cast<int>((points_W.size() + p.max_points - 1) / std::max(1, p.max_points)));
  const double sxy = p.odometry_sigma_min_m + p.odometry_sigma_frac * std::max(0.0, driven_since_fix_m);
  Eigen::Matrix4d prior = Eigen::Matrix4d::Zero();
  prior.diagonal() << 1.0 / (sxy * sxy), 1.0 / (sxy * sxy), 1.0 / (p.z_sigma_m * p.z_sigma_m),
      1.0 / (p.yaw_sigma_rad * p.yaw_sigma_rad);
  Eigen::Vector4d theta = Eigen::Vector4d::Zero();
  Normal n;
  for (int it = 0; it < p.max_iterations; ++it) {
    n = Accumulate(map, points_W, stride, pivot_W, theta, p);
    if (it == 0) out.rms_before_m = n.w > 0 ? std::sqrt(n.wr2 / n.w) : 0.0;
    if (n.used < p.min_points) break;
    const Eigen::Matrix4d H = n.H + prior;
    const Eigen::Vector4d g = n.g + prior * theta;
    const Eigen::Vector4d step = -H.ldlt().solve(g);
    if (!step.allFinite()) break;
    theta += step;
    out.iterations = it + 1;
    if (step.head<2>().norm() < 1e-4 && std::abs(step[2]) < 1e-4 && std::abs(step[3]) < 1e-5)
      break;
  }
  n = Accumulate(map, points_W, stride, pivot_W, theta, p);
  out.points_used = n.used;
  out.rms_after_m = n.w > 0 ? std::sqrt(n.wr2 / n.w) : 0.0;
  out.information = n.H + prior;
  out.correction.translation_m = theta.head<3>();
  out.correction.yaw_rad = theta[3];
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
  if (!out.accepted) out.correction = PoseCorrection{{0, 0, 0}, 0.0, pivot_W};
  return out;
}

}  // namespace rover::perception
