#pragma once
/// The wheel odometry's scale, learned from the scan-to-map fixes. Wheel odometry reads spin ×
/// an assumed radius, so it is off by the radius error (a calibration: σ 0.5 % on the default
/// rover) and by the slip, both nearly proportional to the distance: mixed multi seed 6 read
/// 1.1 % too much on each of its 100 m efficient stretches, 1.3 m apiece. The fixes keep the
/// estimate on the map the rover built, so what they correct along the way driven adds up to
/// what the odometry got wrong along it: the learned factor is 1 + Σ (leg + its correction −
/// raw leg) / (Σ raw leg + prior_m), the raw legs being what the wheels read, as MER/MSL
/// estimate slip from visual odometry against the wheels. The estimator's velocity is multiplied
/// by it; it matters most where no fixes come, in the efficient mode, which runs no perception.
///
/// A ratio of totals, not a per-leg fit: a fix weighs the scan against the odometry prior and,
/// on a slope, trades along-track shift for height, so one leg's correction is often only part
/// of its error, caught up by the next fixes. Per-leg least squares (each correction divided by
/// the fix's gain along the leg) learned +0.5 % on challenging ground whose wheels read 2.2 %
/// too much; the totals learn −0.7 % there, −0.34 % on rocky (the wheels: −0.32 %) and −1.6 % on
/// Gale (−2.0 %) (`rover bench pose --scenes rocky,challenging,gale`, 2 seeds).
#include <Eigen/Core>
#include <optional>

#include "perception/scan_registration.h"

namespace rover::perception {

struct OdometryScaleParams {
  /// Off by default: it halves the multi-mode's final pose error (see README), but Table II's
  /// challenging scene then met rock 407, under a waypoint, in 3 of 10 map-based runs (none
  /// without it); until that is understood the estimator keeps the wheels' own scale.
  bool enabled{false};
  /// The prior: this many metres' worth of legs at scale 1, (0, 1e4] m.
  double prior_m{20.0};
  double max_abs{0.05};   ///< the learned factor stays within 1 ± this, (0, 0.5]
  double min_leg_m{0.1};  ///< legs shorter than this say nothing about a scale, (0, 10] m
  double max_leg_m{5.0};  ///< a leg longer than this (fixes refused between) is not used, (0, 100] m

  template <class A>
  void Serialize(A* a) {
    a->Visit("enabled", &enabled);
    a->Visit("prior_m", &prior_m);
    a->Visit("max_abs", &max_abs);
    a->Visit("min_leg_m", &min_leg_m);
    a->Visit("max_leg_m", &max_leg_m);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

class OdometryScale {
 public:
  /// @throws std::invalid_argument for bad params.
  explicit OdometryScale(const OdometryScaleParams& params = {});

  /// An accepted fix taken at p_W (the estimate before the fix), with the odometry scale
  /// `applied` during the leg since the previous fix. Returns true when the leg counted.
  bool Observe(const Eigen::Vector3d& p_W, const ScanRegistration& fix, double applied);

  /// The factor to multiply the odometry's velocity by (1 before any leg counted).
  double scale() const;
  int legs_used() const { return legs_; }

 private:
  OdometryScaleParams params_;
  std::optional<Eigen::Vector3d> leg_start_W_;  // the corrected estimate at the last fix
  double raw_m_{0.0};    // Σ raw leg
  double excess_m_{0.0};  // Σ (leg + correction along it − raw leg)
  int legs_{0};
};

}  // namespace rover::perception
