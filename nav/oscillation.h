#pragma once
/// Going nowhere: a limit cycle in which a mode drives and drives but stays in one place (the
/// safe mode on mixed multi seed 14: forward 1.6 m, the path blocked, a plan behind it followed
/// tail first 1.6 m, forward again, every 9 s for 3000 s until the run timed out). Each fallback
/// in it is sound on its own, so no per-fallback budget catches it. The test is Nav2's
/// oscillation check made length-aware: over the last window_s the rover drove at least
/// min_driven_m but never got radius_m from where the window began. A rover making way, however
/// slowly, leaves the radius; a rover standing still drives nothing.
#include <deque>

#include <Eigen/Core>

#include "nav/validate.h"

namespace rover::nav {

struct OscillationParams {
  double window_s{60.0};       ///< 0 = off, else 5..3600 s
  double radius_m{2.5};        ///< 0.1..50 m
  double min_driven_m{10.0};   ///< 0.1..1000 m
  double sample_period_s{1.0}; ///< positions kept this often, 0.1..60 s

  template <class A>
  void Serialize(A* a) {
    a->Visit("window_s", &window_s);
    a->Visit("radius_m", &radius_m);
    a->Visit("min_driven_m", &min_driven_m);
    a->Visit("sample_period_s", &sample_period_s);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

/// Positions over time in, "oscillating" out. A state machine over passed-in times; no clock.
class OscillationDetector {
 public:
  explicit OscillationDetector(const OscillationParams& params = {});

  /// Adds the rover's position at t_s (ignored within sample_period_s of the last one kept,
  /// though the distance driven since counts); true when the last window_s hold the cycle.
  bool Update(double t_s, const Eigen::Vector2d& p_W);
  void Clear();

 private:
  struct Sample {
    double t_s;
    Eigen::Vector2d p_W;
    double driven_m;  ///< distance driven from the first sample kept to this one
  };
  OscillationParams params_;
  std::deque<Sample> samples_;
  Eigen::Vector2d last_p_W_{0.0, 0.0};
  double driven_m_{0.0};
  bool any_{false};
};

}  // namespace rover::nav
