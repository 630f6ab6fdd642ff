#include "nav/map_server.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "nav/demand.h"
#include "nav/validate.h"

namespace rover::nav {
namespace {

bool Known(float v) { return !std::isnan(v) && v >= 0.0f; }

}  // namespace

void MapServerParams::Validate() const {
  CheckRange("safe_obstacle_cost", safe_obstacle_cost, 1.0, 100.0);
  if (safe_straddle_cost != 0.0) CheckRange("safe_straddle_cost", safe_straddle_cost, 1.0, 99.0);
  CheckRange("collision_cost", collision_cost, 1.0, 100.0);
  CheckRange("path_check_period_s", path_check_period_s, 0.01, 60.0);
  CheckRange("check_radius_m", check_radius_m, 0.0, 20.0);
  CheckRange("waypoint_reached_m", waypoint_reached_m, 0.1, 50.0);
  CheckRange("goal_reached_m", goal_reached_m, 0.1, 50.0);
}

MapServer::MapServer(const Eigen::Vector2d& origin_W, double resolution_m, int size_x, int size_y,
                     const MapServerParams& params)
    : params_(params), map_(origin_W, resolution_m, size_x, size_y) {
  params_.Validate();
  map_.AddLayer("cost", kUnknownCost);
  provenance_.assign(map_.num_cells(), static_cast<std::uint8_t>(Provenance::kNone));
  updated_s_.assign(map_.num_cells(), std::numeric_limits<double>::quiet_NaN());
}

Provenance MapServer::provenance(const Eigen::Vector2i& cell) const {
  ROVER_DEMAND(map_.InBounds(cell));
  return static_cast<Provenance>(provenance_[map_.Index(cell)]);
}

double MapServer::updated_s(const Eigen::Vector2i& cell) const {
  ROVER_DEMAND(map_.InBounds(cell));
  return updated_s_[map_.Index(cell)];
}

void MapServer::Write(int index, float value, Provenance source, double t_s, MergeStats* stats) {
  if (provenance_[index] > static_cast<std::uint8_t>(source)) {
    ++stats->refused;
    return;
  }
  map_.layer("cost")[index] = value;
  provenance_[index] = static_cast<std::uint8_t>(source);
  updated_s_[index] = t_s;
  ++stats->written;
}

void MapServer::InitialiseFromPrior(const GridMap& prior, const std::string& layer, double t_s) {
  const auto& src = prior.layer(layer);
  MergeStats stats;
  for (int iy = 0; iy < map_.size_y(); ++iy)
    for (int ix = 0; ix < map_.size_x(); ++ix) {
      const auto c = prior.CellOf(map_.CenterOf({ix, iy}));
      if (!c) continue;
      const float v = src[prior.Index(*c)];
      if (Known(v)) Write(map_.Index(ix, iy), v, Provenance::kPrior, t_s, &stats);
    }
}

MergeStats MapServer::Merge(const GridMap& local, const std::string& layer, Mode mode, double t_s) {
  MergeStats stats;
  const auto& src = local.layer(layer);
  const Provenance source = ProvenanceOf(mode);
  const double gr = map_.resolution_m(), lr = local.resolution_m();
  // global cells overlapping the local map
  const Eigen::Vector2i lo = map_.UnboundedCellOf(local.origin_W()).cwiseMax(0);
  const Eigen::Vector2i hi =
      map_.UnboundedCellOf(local.origin_W() + local.length_m() - Eigen::Vector2d::Constant(1e-9))
          .cwiseMin(Eigen::Vector2i(map_.size_x() - 1, map_.size_y() - 1));
  for (int iy = lo.y(); iy <= hi.y(); ++iy)
    for (int ix = lo.x(); ix <= hi.x(); ++ix) {
      // local cells whose centres lie in this global cell: centres at origin + (j + 0.5)·lr
      const Eigen::Vector2d g0 = map_.origin_W() + Eigen::Vector2d(ix, iy) * gr;
      const Eigen::Vector2d q0 = (g0 - local.origin_W()) / lr - Eigen::Vector2d::Constant(0.5);
      const int jx0 = std::max(0, static_cast<int>(std::ceil(q0.x())));
      const int jy0 = std::max(0, static_cast<int>(std::ceil(q0.y())));
      const int jx1 =
          std::min(local.size_x() - 1, static_cast<int>(std::ceil(q0.x() + gr / lr)) - 1);
      const int jy1 =
          std::min(local.size_y() - 1, static_cast<int>(std::ceil(q0.y() + gr / lr)) - 1);
      float best = kUnknownCost;
      bool any_centre = false;
      for (int jy = jy0; jy <= jy1; ++jy)
        for (int jx = jx0; jx <= jx1; ++jx) {
          any_centre = true;
          const float v = src[local.Index(jx, jy)];
          if (Known(v)) best = std::max(best, v);
        }
      if (!any_centre) {
        // a coarser local map: the local cell holding this cell's centre
        const auto c = local.CellOf(map_.CenterOf({ix, iy}));
        if (!c) continue;
        const float v = src[local.Index(*c)];
        if (Known(v)) best = v;
      }
      if (!Known(best)) {
        ++stats.unknown;
        continue;
      }
      Write(map_.Index(ix, iy), best, source, t_s, &stats);
    }
  return stats;
}

GridMap MapServer::Window(const Eigen::Vector2d& center_W, double size_m, double resolution_m,
                          Mode mode) const {
  ROVER_DEMAND(size_m > 0.0 && resolution_m > 0.0);
  const int n = std::max(1, static_cast<int>(std::lround(size_m / resolution_m)));
  // snap the origin to the global lattice (in window cells) so windows never resample by half a
  // cell
  const Eigen::Vector2d raw = center_W - Eigen::Vector2d::Constant(0.5 * n * resolution_m);
  const Eigen::Vector2d k = ((raw - map_.origin_W()) / resolution_m).array().round().matrix();
  const Eigen::Vector2d origin = map_.origin_W() + k * resolution_m;
  GridMap window(origin, resolution_m, n, n);
  window.AddLayer("cost", kUnknownCost);
  auto& out = window.layer("cost");
  const auto& cost = map_.layer("cost");
  const double gr = map_.resolution_m();
  for (int iy = 0; iy < n; ++iy)
    for (int ix = 0; ix < n; ++ix) {
      float v = kUnknownCost;
      int v_index = -1;  // the global cell v came from (its provenance)
      if (resolution_m > gr * (1.0 + 1e-9)) {
        // coarser: the largest known global value whose centre lies in this window cell
        const Eigen::Vector2d w0 = origin + Eigen::Vector2d(ix, iy) * resolution_m;
        const Eigen::Vector2d q0 = (w0 - map_.origin_W()) / gr - Eigen::Vector2d::Constant(0.5);
        const int gx0 = std::max(0, static_cast<int>(std::ceil(q0.x())));
        const int gy0 = std::max(0, static_cast<int>(std::ceil(q0.y())));
        const int gx1 = std::min(map_.size_x() - 1,
                                 static_cast<int>(std::ceil(q0.x() + resolution_m / gr)) - 1);
        const int gy1 = std::min(map_.size_y() - 1,
                                 static_cast<int>(std::ceil(q0.y() + resolution_m / gr)) - 1);
        for (int gy = gy0; gy <= gy1; ++gy)
          for (int gx = gx0; gx <= gx1; ++gx) {
            const int gi = map_.Index(gx, gy);
            const float c = cost[gi];
            if (Known(c) && c > v) {
              v = c;
              v_index = gi;
            }
          }
      } else {
        const auto c = map_.CellOf(window.CenterOf({ix, iy}));
        if (c) {
          v_index = map_.Index(*c);
          v = cost[v_index];
        }
      }
      const bool straddle = mode == Mode::kSafe && params_.safe_straddle_cost > 0.0 && Known(v) &&
                            v >= params_.safe_straddle_cost && v < kLethalCost && v_index >= 0 &&
                            provenance_[v_index] == static_cast<std::uint8_t>(Provenance::kSafe);
      if (straddle)
        v = static_cast<float>(params_.safe_straddle_cost);
      else if (mode == Mode::kSafe && Known(v))
        v = v >= params_.safe_obstacle_cost ? kLethalCost : kFreeCost;
      if (params_.outside_lethal && !map_.CellOf(window.CenterOf({ix, iy}))) v = kLethalCost;
      out[window.Index(ix, iy)] = Known(v) ? v : kUnknownCost;
    }
  return window;
}

void MapServer::SetWaypoints(std::vector<Eigen::Vector2d> waypoints_W) {
  waypoints_ = std::move(waypoints_W);
  current_waypoint_ = 0;
}

std::optional<Eigen::Vector2d> MapServer::CurrentWaypoint() const {
  if (current_waypoint_ >= static_cast<int>(waypoints_.size())) return std::nullopt;
  return waypoints_[current_waypoint_];
}

bool MapServer::IsFinalWaypoint() const {
  return !waypoints_.empty() && current_waypoint_ == static_cast<int>(waypoints_.size()) - 1;
}

bool MapServer::AdvanceWaypoints(const Eigen::Vector2d& p_W) {
  const int before = current_waypoint_;
  const int n = static_cast<int>(waypoints_.size());
  while (current_waypoint_ < n &&
         (waypoints_[current_waypoint_] - p_W).norm() <=
             (current_waypoint_ == n - 1 ? params_.goal_reached_m : params_.waypoint_reached_m))
    ++current_waypoint_;
  return current_waypoint_ != before;
}

bool MapServer::ArriveAtGoal() {
  if (!IsFinalWaypoint()) return false;
  ++current_waypoint_;
  return true;
}

bool MapServer::SkipWaypoint() {
  if (current_waypoint_ + 1 >= static_cast<int>(waypoints_.size())) return false;
  ++current_waypoint_;
  return true;
}

PathCheck MapServer::CheckPath(const Path2& path_W, double collision_cost,
                               double radius_m) const {
  PathCheck check;
  if (path_W.empty()) return check;
  const auto& cost = map_.layer("cost");
  const double res = map_.resolution_m();
  const int r = static_cast<int>(std::ceil(radius_m / res));
  const double r2 = std::pow(radius_m / res, 2);
  // a point's footprint: the cells whose centres lie within radius_m of the point's cell
  const auto point_cost = [&](const Eigen::Vector2d& p, bool* hit) {
    float worst = kUnknownCost;
    const Eigen::Vector2i c0 = map_.UnboundedCellOf(p);
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        if (dx * dx + dy * dy > r2 + 1e-9) continue;
        const Eigen::Vector2i c = c0 + Eigen::Vector2i(dx, dy);
        if (!map_.InBounds(c)) continue;
        const float v = cost[map_.Index(c)];
        if (!Known(v)) continue;
        worst = std::max(worst, v);
        if (v >= collision_cost) *hit = true;
      }
    return worst;
  };
  // walk the path in steps of half a cell so no cell between two points is skipped
  double arc = 0.0;
  for (std::size_t i = 0; i < path_W.size(); ++i) {
    const Eigen::Vector2d a = i == 0 ? path_W[0] : path_W[i - 1];
    const Eigen::Vector2d d = path_W[i] - a;
    const int steps = i == 0 ? 0 : static_cast<int>(std::ceil(d.norm() / (0.5 * res)));
    for (int k = i == 0 ? 0 : 1; k <= steps; ++k) {
      const double u = steps == 0 ? 1.0 : static_cast<double>(k) / steps;
      bool hit = false;
      check.max_cost = std::max<double>(check.max_cost, point_cost(a + u * d, &hit));
      if (hit && !check.collision) {
        check.collision = true;
        check.first_blocked_point = static_cast<int>(i);
        check.first_blocked_arc_m = arc + u * d.norm();
      }
    }
    arc += d.norm();
  }
  return check;
}

bool MapServer::PathCheckDue(double t_s) const {
  return !last_check_s_ || t_s - *last_check_s_ >= params_.path_check_period_s - 1e-9;
}

std::optional<PathCheck> MapServer::CheckPathIfDue(double t_s, const Path2& path_W) {
  if (!PathCheckDue(t_s)) return std::nullopt;
  last_check_s_ = t_s;
  const PathCheck check = CheckPath(path_W);
  if (check.collision) replan_requested_ = true;
  return check;
}

std::vector<std::int8_t> ToOccupancyData(const std::vector<float>& cost) {
  std::vector<std::int8_t> out(cost.size());
  for (std::size_t i = 0; i < cost.size(); ++i)
    out[i] = Known(cost[i]) ? static_cast<std::int8_t>(std::lround(std::min(cost[i], 100.0f))) : -1;
  return out;
}

std::vector<std::uint8_t> ToNav2Costs(const std::vector<float>& cost) {
  std::vector<std::uint8_t> out(cost.size());
  for (std::size_t i = 0; i < cost.size(); ++i) {
    if (!Known(cost[i])) {
      out[i] = 255;
      continue;
    }
    const long c = std::lround(std::min(cost[i], 100.0f));
    // nav2_costmap_2d StaticLayer's translation table
    if (c == 0)
      out[i] = 0;
    else if (c == 99)
      out[i] = 253;
    else if (c >= 100)
      out[i] = 254;
    else
      out[i] = static_cast<std::uint8_t>(1 + (251 * (c - 1)) / 97);
  }
  return out;
}

std::vector<std::uint8_t> CostToGreyImage(const GridMap& map, const std::string& layer) {
  const auto& cost = map.layer(layer);
  std::vector<std::uint8_t> out(map.num_cells());
  for (int iy = 0; iy < map.size_y(); ++iy)
    for (int ix = 0; ix < map.size_x(); ++ix) {
      const float v = cost[map.Index(ix, iy)];
      const int row = map.size_y() - 1 - iy;
      out[row * map.size_x() + ix] =
          Known(v)
              ? static_cast<std::uint8_t>(std::lround(254.0 * (1.0 - std::min(v, 100.0f) / 100.0)))
              : 205;
    }
  return out;
}

}  // namespace rover::nav
