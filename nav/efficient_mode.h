#pragma once
/// The efficient mode for flat terrain (the paper's §III-C): no perception, a B-spline from the
/// rover pose to the waypoint, pure pursuit with a dynamic look-ahead, 2.0 m/s.
#include "nav/bspline.h"
#include "nav/navigation_mode.h"
#include "nav/pure_pursuit.h"

namespace rover::nav {

struct EfficientModeParams {
  double speed_mps{2.0};          ///< path-following speed, 0.01..10
  double max_cross_track_m{1.5};  ///< regenerate the curve from the pose beyond this, 0.1..20 m
  CurvePathParams curve;
  PurePursuitParams pursuit{
      .lookahead_gain_s = 1.5, .min_lookahead_m = 2.0, .max_lookahead_m = 6.0};

  template <class A>
  void Serialize(A* a) {
    a->Visit("speed_mps", &speed_mps);
    a->Visit("max_cross_track_m", &max_cross_track_m);
    a->Visit("curve", &curve);
    a->Visit("pursuit", &pursuit);
  }
  void Validate() const;  ///< names nested fields ("pursuit.min_lookahead_m")
};

class EfficientMode final : public NavigationMode {
 public:
  /// @throws std::invalid_argument for bad params.
  explicit EfficientMode(const EfficientModeParams& params);
  Mode mode() const override { return Mode::kEfficient; }
  ModeOutput Step(const ModeInput& in) override;
  const Path2& path() const override { return path_; }
  void AdoptPath(const Path2& path_W) override;
  void Reset() override;

 private:
  EfficientModeParams params_;
  Path2 path_;
  bool own_plan_{false};
  std::optional<Eigen::Vector2d> planned_for_;
  PurePursuitState pursuit_;
};

}  // namespace rover::nav
