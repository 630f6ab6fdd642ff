#include "perception/odometry_scale.h"

#include <algorithm>

#include "nav/validate.h"

namespace rover::perception {

void OdometryScaleParams::Validate() const {
  nav::CheckRange("prior_m", prior_m, 1e-3, 1e4);
  nav::CheckRange("max_abs", max_abs, 1e-6, 0.5);
  nav::CheckRange("min_leg_m", min_leg_m, 1e-3, 10.0);
  nav::CheckRange("max_leg_m", max_leg_m, 1e-3, 100.0);
}

OdometryScale::OdometryScale(const OdometryScaleParams& params) : params_(params) {
  params_.Validate();
}

bool OdometryScale::Observe(const Eigen::Vector3d& p_W, const ScanRegistration& fix,
                            double applied) {
  if (!fix.accepted) return false;
  const Eigen::Vector3d corrected = fix.correction.Transform() * p_W;
  const std::optional<Eigen::Vector3d> start = leg_start_W_;
  leg_start_W_ = corrected;
  if (!params_.enabled || !start || !(applied > 0.0)) return false;
  // the leg as the estimate ran it, horizontally (every scan fixes the height)
  const Eigen::Vector2d d = (p_W - *start).head<2>();
  const double length = d.norm();
  if (length < params_.min_leg_m || length > params_.max_leg_m) return false;
  const double along = (corrected - p_W).head<2>().dot(d / length);
  const double raw = length / applied;  // what the wheels read
  raw_m_ += raw;
  excess_m_ += length + along - raw;
  ++legs_;
  return true;
}

double OdometryScale::scale() const {
  return 1.0 + std::clamp(excess_m_ / (raw_m_ + params_.prior_m), -params_.max_abs,
                          params_.max_abs);
}

}  // namespace rover::perception
