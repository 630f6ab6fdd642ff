#pragma once
// The default rover's wheel tracks (sim/rover_model.h: 2.8 m track, 0.4 m wheels, 3.3 m long)
// with straddling on at cost 90, for the straddle and motion-check tests.
#include "nav/straddle.h"

namespace rover::nav::testing {

inline StraddleParams RoverTracks() {
  StraddleParams p;
  p.obstacle_cost = 90.0;
  p.track_m = 2.8;
  p.wheel_width_m = 0.4;
  p.length_m = 3.3;
  p.margin_m = 0.1;
  return p;
}

}  // namespace rover::nav::testing
