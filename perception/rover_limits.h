#pragma once
/// What the rover can drive over, as perception needs it: the thresholds that make a cell
/// untraversable in the obstacle map and lethal in the costmap, and the footprint over which the
/// costmap fits its planes. tools/ fills these from the rover model (sim/rover_model.h); the
/// defaults describe a ~1 m rover with 0.25 m wheels.
#include "nav/validate.h"

namespace rover::perception {

struct RoverLimits {
  double max_slope_deg{25.0};      ///< steepest slope the rover may drive on, degrees, (0, 60]
  double max_step_m{0.25};         ///< tallest step or rock the rover may drive over, (0, 2] m
  double max_depth_m{0.25};        ///< deepest depression the rover may enter, (0, 2] m
  double footprint_length_m{1.0};  ///< rover footprint along its heading, [0.1, 10] m
  double footprint_width_m{0.8};   ///< rover footprint across its heading, [0.1, 10] m

  template <class A>
  void Serialize(A* a) {
    a->Visit("max_slope_deg", &max_slope_deg);
    a->Visit("max_step_m", &max_step_m);
    a->Visit("max_depth_m", &max_depth_m);
    a->Visit("footprint_length_m", &footprint_length_m);
    a->Visit("footprint_width_m", &footprint_width_m);
  }
  void Validate() const {
    nav::CheckRange("max_slope_deg", max_slope_deg, 1e-3, 60.0);
    nav::CheckRange("max_step_m", max_step_m, 1e-3, 2.0);
    nav::CheckRange("max_depth_m", max_depth_m, 1e-3, 2.0);
    nav::CheckRange("footprint_length_m", footprint_length_m, 0.1, 10.0);
    nav::CheckRange("footprint_width_m", footprint_width_m, 0.1, 10.0);
  }
};

}  // namespace rover::perception
