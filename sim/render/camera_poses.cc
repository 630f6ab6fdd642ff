#include "sim/render/camera_poses.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace rover::sim {

std::vector<Pose2Spec> PosesAlongRoute(const SceneSpec& spec, int n) {
  if (n < 1) throw std::invalid_argument("route poses: n must be >= 1, got " + std::to_string(n));
  // the route polyline without zero-length segments
  std::vector<Eigen::Vector2d> pts{{spec.start.x_m, spec.start.y_m}};
  auto add = [&](const Eigen::Vector2d& p) {
    if ((p - pts.back()).norm() > 1e-9) pts.push_back(p);
  };
  for (const auto& w : spec.waypoints_m) add(w);
  add(spec.goal_m);
  std::vector<double> s{0.0};
  for (size_t i = 1; i < pts.size(); ++i) s.push_back(s.back() + (pts[i] - pts[i - 1]).norm());
  const double length = s.back();

  std::vector<Pose2Spec> out;
  for (int k = 0; k < n; ++k) {
    if (pts.size() < 2) {  // start == goal: stand there with the start heading
      out.push_back(spec.start);
      continue;
    }
    const double target = n == 1 ? 0.0 : length * k / (n - 1);
    size_t seg = 0;  // the segment ahead: s[seg] <= target < s[seg + 1], the last one at the end
    while (seg + 2 < pts.size() && target >= s[seg + 1]) ++seg;
    const Eigen::Vector2d d = pts[seg + 1] - pts[seg];
    const double f = std::clamp((target - s[seg]) / (s[seg + 1] - s[seg]), 0.0, 1.0);
    const Eigen::Vector2d p = pts[seg] + f * d;
    out.push_back({p.x(), p.y(), std::atan2(d.y(), d.x())});
  }
  return out;
}

Eigen::Isometry3d BodyPoseOnTerrain(const TerrainModel& terrain, double x_m, double y_m,
                                    double yaw_rad, const std::vector<Eigen::Vector2d>& support_R) {
  const Eigen::Vector2d heading(std::cos(yaw_rad), std::sin(yaw_rad));
  const Eigen::Vector2d left(-heading.y(), heading.x());
  Eigen::Isometry3d X_WB = Eigen::Isometry3d::Identity();
  X_WB.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_WB.translation() = Eigen::Vector3d(x_m, y_m, terrain.HeightAt({x_m, y_m}));
  if (support_R.size() < 3) return X_WB;

  // least-squares plane z = a + b·u + c·v in body-aligned ground coordinates (u fwd, v left)
  Eigen::MatrixXd A(support_R.size(), 3);
  Eigen::VectorXd z(support_R.size());
  for (size_t i = 0; i < support_R.size(); ++i) {
    const Eigen::Vector2d p_W =
        Eigen::Vector2d(x_m, y_m) + support_R[i].x() * heading + support_R[i].y() * left;
    A.row(i) << 1.0, support_R[i].x(), support_R[i].y();
    z[i] = terrain.HeightAt(p_W);
  }
  const Eigen::Vector3d abc = A.colPivHouseholderQr().solve(z);
  if (!abc.allFinite()) return X_WB;  // collinear supports: stay level
  // body axes: forward and left tangent to the plane, up its normal
  const Eigen::Vector3d fwd = Eigen::Vector3d(heading.x(), heading.y(), abc[1]).normalized();
  const Eigen::Vector3d lft0 = Eigen::Vector3d(left.x(), left.y(), abc[2]);
  const Eigen::Vector3d up = fwd.cross(lft0).normalized();
  Eigen::Matrix3d R;
  R.col(0) = fwd;
  R.col(1) = up.cross(fwd);
  R.col(2) = up;
  X_WB.linear() = R;
  X_WB.translation().z() = abc[0];
  return X_WB;
}

}  // namespace rover::sim
