#include "nav/oscillation.h"

#include <algorithm>

namespace rover::nav {

void OscillationParams::Validate() const {
  if (window_s != 0.0) CheckRange("window_s", window_s, 5.0, 3600.0);
  CheckRange("radius_m", radius_m, 0.1, 50.0);
  CheckRange("min_driven_m", min_driven_m, 0.1, 1000.0);
  CheckRange("sample_period_s", sample_period_s, 0.1, 60.0);
}

OscillationDetector::OscillationDetector(const OscillationParams& params) : params_(params) {
  params_.Validate();
}

void OscillationDetector::Clear() {
  samples_.clear();
  driven_m_ = 0.0;
  any_ = false;
}

bool OscillationDetector::Update(double t_s, const Eigen::Vector2d& p_W) {
  if (params_.window_s <= 0.0) return false;
  // the distance driven counts every position given (a back-and-forth of 1 m each way between
  // two kept samples still drives 2 m)
  if (any_) driven_m_ += (p_W - last_p_W_).norm();
  last_p_W_ = p_W;
  any_ = true;
  if (!samples_.empty() && t_s - samples_.back().t_s < params_.sample_period_s - 1e-9)
    return false;
  samples_.push_back({t_s, p_W, driven_m_});
  // keep the samples of the last window, and the one just before it (the window's start)
  while (samples_.size() > 2 && t_s - samples_[1].t_s >= params_.window_s - 1e-9)
    samples_.pop_front();
  const Sample& first = samples_.front();
  if (t_s - first.t_s < params_.window_s - 1e-9) return false;
  if (driven_m_ - first.driven_m < params_.min_driven_m) return false;
  return std::all_of(samples_.begin(), samples_.end(), [&](const Sample& s) {
    return (s.p_W - first.p_W).norm() < params_.radius_m;
  });
}

}  // namespace rover::nav
