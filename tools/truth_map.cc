#include "tools/truth_map.h"

#include <algorithm>
#include <cmath>

#include "nav/demand.h"

namespace rover::tools {
namespace {

// cells of `map` whose centres lie within radius_m of c_W, as a visitor
template <class F>
void ForCellsInDisc(const nav::GridMap& map, const Eigen::Vector2d& c_W, double radius_m, F f) {
  const Eigen::Vector2i lo =
      map.UnboundedCellOf(c_W - Eigen::Vector2d::Constant(radius_m)).cwiseMax(0);
  const Eigen::Vector2i hi = map.UnboundedCellOf(c_W + Eigen::Vector2d::Constant(radius_m))
                                 .cwiseMin(Eigen::Vector2i(map.size_x() - 1, map.size_y() - 1));
  for (int iy = lo.y(); iy <= hi.y(); ++iy)
    for (int ix = lo.x(); ix <= hi.x(); ++ix) {
      const Eigen::Vector2d p = map.CenterOf({ix, iy});
      const double r = (p - c_W).norm();
      if (r <= radius_m) f(Eigen::Vector2i(ix, iy), p, r);
    }
}

// point-in-convex-polygon (CCW ring) test
bool InConvexPolygon(const std::vector<Eigen::Vector2d>& ring, const Eigen::Vector2d& q) {
  if (ring.size() < 3) return false;
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Eigen::Vector2d a = ring[i], b = ring[(i + 1) % ring.size()];
    const Eigen::Vector2d e = b - a, d = q - a;
    if (e.x() * d.y() - e.y() * d.x() < 0.0) return false;
  }
  return true;
}

}  // namespace

nav::GridMap ElevationWithRocks(const sim::TerrainModel& terrain, double resolution_m) {
  ROVER_DEMAND(resolution_m > 0.0);
  const double sx_m = terrain.grid.size_x * terrain.grid.resolution_m;
  const double sy_m = terrain.grid.size_y * terrain.grid.resolution_m;
  const int sx = std::max(1, static_cast<int>(std::lround(sx_m / resolution_m)));
  const int sy = std::max(1, static_cast<int>(std::lround(sy_m / resolution_m)));
  nav::GridMap map(Eigen::Vector2d::Zero(), resolution_m, sx, sy);
  map.AddLayer("elevation_m", 0.0f);
  auto& h = map.layer("elevation_m");
  // ground
  for (int iy = 0; iy < sy; ++iy)
    for (int ix = 0; ix < sx; ++ix)
      h[map.Index(ix, iy)] = static_cast<float>(terrain.HeightAt(map.CenterOf({ix, iy})));
  // rocks as ellipsoidal caps on top of the ground
  for (const auto& rock : terrain.rocks) {
    const double radius = 0.5 * rock.diameter_m;
    ForCellsInDisc(map, rock.center_W.head<2>(), radius,
                   [&](const Eigen::Vector2i& c, const Eigen::Vector2d&, double r) {
                     const double cap = rock.height_m *
                                        std::sqrt(std::max(0.0, 1.0 - (r * r) / (radius * radius)));
                     const float ground = static_cast<float>(terrain.HeightAt(map.CenterOf(c)));
                     float& v = h[map.Index(c)];
                     v = std::max(v, static_cast<float>(ground + cap));
                   });
  }
  return map;
}

nav::TraversalCostParams TruthCostParams(const sim::RoverModel& rover) {
  nav::TraversalCostParams p;
  p.max_slope_deg = std::min(rover.safety.max_roll_deg, rover.safety.max_pitch_deg);
  p.max_step_m = rover.suspension.max_step_m;
  p.step_window_m = rover.wheels.radius_m;
  p.slope_baseline_m = rover.chassis.overall_length_m;
  p.Validate();
  return p;
}

nav::GridMap TruthCostmap(const sim::TerrainModel& terrain, const sim::RoverModel& rover,
                          double resolution_m) {
  nav::GridMap map = ElevationWithRocks(terrain, resolution_m);
  const nav::TraversalCostParams cp = TruthCostParams(rover);
  nav::AddTraversalCost(&map, "elevation_m", "cost", cp);
  auto& cost = map.layer("cost");
  // rock footprints above the climbable step are lethal whatever the height sampling saw
  for (const auto& rock : terrain.rocks) {
    if (rock.height_m <= cp.max_step_m) continue;
    const Eigen::Rotation2Dd R_WR(rock.yaw_rad);
    std::vector<Eigen::Vector2d> ring_W;
    for (const auto& q : rock.footprint_R) ring_W.push_back(rock.center_W.head<2>() + R_WR * q);
    double reach = 0.5 * rock.diameter_m;
    for (const auto& q : rock.footprint_R) reach = std::max(reach, q.norm());
    ForCellsInDisc(
        map, rock.center_W.head<2>(), reach,
        [&](const Eigen::Vector2i& c, const Eigen::Vector2d& p, double r) {
          if (ring_W.size() >= 3 ? InConvexPolygon(ring_W, p) : r <= 0.5 * rock.diameter_m)
            cost[map.Index(c)] = nav::kLethalCost;
        });
    // a rock smaller than a cell still blocks the cell holding its centre
    if (const auto c = map.CellOf(rock.center_W.head<2>())) cost[map.Index(*c)] = nav::kLethalCost;
  }
  return map;
}

nav::RoverLimits NavRoverLimits(const sim::RoverModel& rover) {
  nav::RoverLimits limits;
  limits.half_width_m = 0.5 * rover.chassis.overall_width_m;
  limits.min_turn_radius_m = 0.0;
  limits.max_yaw_rate_radps = rover.drive.max_yaw_rate_radps;
  limits.track_m = rover.wheels.track_m;
  limits.wheel_width_m = rover.wheels.width_m;
  limits.length_m = rover.chassis.overall_length_m;
  return limits;
}

nav::NavParams DefaultNavParams(const sim::RoverModel& rover) {
  nav::NavParams params;
  nav::ApplyRoverLimits(NavRoverLimits(rover), &params);
  params.Validate();
  return params;
}

}  // namespace rover::tools
