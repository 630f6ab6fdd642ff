#include "nav/straddle.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "nav/validate.h"

namespace rover::nav {

void StraddleParams::Validate() const {
  CheckRange("obstacle_cost", obstacle_cost, 0.0, 100.0);
  CheckRange("track_m", track_m, 1e-3, 50.0);
  CheckRange("wheel_width_m", wheel_width_m, 1e-3, 10.0);
  CheckRange("length_m", length_m, 1e-3, 50.0);
  CheckRange("margin_m", margin_m, 0.0, 5.0);
  CheckThat(wheel_width_m < track_m, "wheel_width_m", "must be below track_m");
}

int StraddleHeadingBin(double dx, double dy) {
  if (dx == 0.0 && dy == 0.0) return 0;
  double a = std::atan2(dy, dx);
  if (a < 0.0) a += std::numbers::pi;
  const double bin = a / (std::numbers::pi / kStraddleHeadings);
  return static_cast<int>(std::lround(bin)) % kStraddleHeadings;
}

std::vector<std::uint8_t> StraddleMasks(const GridMap& map, const std::string& layer,
                                        double lethal_cost, const StraddleParams& params) {
  const int sx = map.size_x(), sy = map.size_y();
  std::vector<std::uint8_t> masks(static_cast<std::size_t>(sx) * sy, 0);
  if (!params.enabled()) return masks;
  const auto& cost = map.layer(layer);
  std::vector<int> obstacles;
  // straddle cells, and the edge of lethal regions (a track reaching into one crosses its edge)
  const auto lethal = [&](int x, int y) { return cost[y * sx + x] >= lethal_cost; };
  for (int y = 0; y < sy; ++y)
    for (int x = 0; x < sx; ++x) {
      const int i = y * sx + x;
      if (cost[i] < params.obstacle_cost) continue;
      const bool edge = cost[i] < lethal_cost || x == 0 || y == 0 || x == sx - 1 || y == sy - 1 ||
                        !lethal(x - 1, y) || !lethal(x + 1, y) || !lethal(x, y - 1) ||
                        !lethal(x, y + 1);
      if (edge) obstacles.push_back(i);
    }
  if (obstacles.empty()) return masks;
  const double res = map.resolution_m();
  const double inner = 0.5 * (params.track_m - params.wheel_width_m) - params.margin_m;
  const double outer = 0.5 * (params.track_m + params.wheel_width_m) + params.margin_m;
  const double half_length = 0.5 * params.length_m;
  // per heading: the stencil of offsets as runs along x, spread by a difference array per row
  // (each obstacle adds +1 where a run starts and −1 past its end, a prefix sum counts the runs
  // covering a cell); the same cells as writing every offset of every obstacle
  std::vector<int> cover(static_cast<std::size_t>(sx + 1) * sy);
  for (int k = 0; k < kStraddleHeadings; ++k) {
    const double th = k * std::numbers::pi / kStraddleHeadings;
    const double c = std::cos(th), s = std::sin(th);
    const double e = 0.5 * res * (std::abs(c) + std::abs(s));  // a cell's projected half-extent
    const int reach = static_cast<int>(std::ceil((std::hypot(half_length, outer) + e) / res));
    // offsets o (obstacle − rover centre, in cells) that put the obstacle under a track, as
    // runs [ox_first, ox_last] on row oy
    struct Run {
      int oy, ox_first, ox_last;
    };
    std::vector<Run> runs;
    for (int oy = -reach; oy <= reach; ++oy) {
      bool open = false;
      for (int ox = -reach; ox <= reach + 1; ++ox) {
        bool in = false;
        if (ox <= reach) {
          const double along = (ox * c + oy * s) * res, lateral = (-ox * s + oy * c) * res;
          const double l = std::abs(lateral);
          in = std::abs(along) <= half_length + e && !(l + e < inner || l - e > outer);
        }
        if (in && !open) runs.push_back({oy, ox, ox});
        if (in) runs.back().ox_last = ox;
        open = in;
      }
    }
    // the rover centres x = q − o of each obstacle q, run by run
    std::fill(cover.begin(), cover.end(), 0);
    for (int i : obstacles) {
      const int qx = i % sx, qy = i / sx;
      for (const Run& r : runs) {
        const int y = qy - r.oy;
        if (y < 0 || y >= sy) continue;
        const int x0 = std::max(0, qx - r.ox_last), x1 = std::min(sx - 1, qx - r.ox_first);
        if (x0 > x1) continue;
        int* row = &cover[static_cast<std::size_t>(y) * (sx + 1)];
        ++row[x0];
        --row[x1 + 1];
      }
    }
    const std::uint8_t bit = static_cast<std::uint8_t>(1u << k);
    for (int y = 0; y < sy; ++y) {
      const int* row = &cover[static_cast<std::size_t>(y) * (sx + 1)];
      int count = 0;
      for (int x = 0; x < sx; ++x) {
        count += row[x];
        if (count > 0) masks[y * sx + x] |= bit;
      }
    }
  }
  return masks;
}

bool TracksClear(const GridMap& map, const std::vector<std::uint8_t>& masks,
                 const Eigen::Vector2d& p_W, double dx, double dy) {
  if (masks.empty()) return true;
  const auto cell = map.CellOf(p_W);
  if (!cell) return true;
  return (masks[map.Index(*cell)] & (1u << StraddleHeadingBin(dx, dy))) == 0;
}

namespace {

// is q (a cell centre) under a rover at X (from the outer edge of one track to the other's),
// grown by e?
bool UnderRover(const StraddleParams& p, const Eigen::Isometry2d& X, const Eigen::Vector2d& q,
                double e) {
  const Eigen::Vector2d d = q - X.translation();
  const double along = d.dot(X.linear().col(0)), lateral = d.dot(X.linear().col(1));
  return std::abs(along) <= 0.5 * p.length_m + e &&
         std::abs(lateral) <= 0.5 * (p.track_m + p.wheel_width_m) + p.margin_m + e;
}

}  // namespace

namespace {

// Calls visit(index, centre) for each cell of `layer` that overlaps a track at X_WR and would
// block it (an obstacle, or an unknown cell outside the rover at unknown_exempt_W when that is
// given), until visit returns true; returns whether it did.
template <class Visit>
bool VisitTrackCells(const GridMap& map, const std::string& layer, const StraddleParams& params,
                     const Eigen::Isometry2d& X_WR, const Eigen::Isometry2d* unknown_exempt_W,
                     Visit&& visit) {
  const auto& cost = map.layer(layer);
  const double res = map.resolution_m();
  const Eigen::Vector2d p = X_WR.translation();
  const Eigen::Vector2d ax = X_WR.linear().col(0), ay = X_WR.linear().col(1);
  const double c = ax.x(), s = ax.y();
  const double e = 0.5 * res * (std::abs(c) + std::abs(s));
  const double half_length = 0.5 * params.length_m + e;
  const double half_width = 0.5 * params.wheel_width_m + params.margin_m + e;
  for (const double side : {-1.0, 1.0}) {
    const Eigen::Vector2d centre = p + side * 0.5 * params.track_m * ay;
    // the strip's bounding box on the grid
    const double bx = std::abs(c) * half_length + std::abs(s) * half_width;
    const double by = std::abs(s) * half_length + std::abs(c) * half_width;
    const Eigen::Vector2d lo = (centre - Eigen::Vector2d(bx, by) - map.origin_W()) / res;
    const Eigen::Vector2d hi = (centre + Eigen::Vector2d(bx, by) - map.origin_W()) / res;
    const int x0 = std::max(0, static_cast<int>(std::floor(lo.x())));
    const int y0 = std::max(0, static_cast<int>(std::floor(lo.y())));
    const int x1 = std::min(map.size_x() - 1, static_cast<int>(std::floor(hi.x())));
    const int y1 = std::min(map.size_y() - 1, static_cast<int>(std::floor(hi.y())));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const int idx = y * map.size_x() + x;
        const float v = cost[idx];
        const bool unknown = v < 0.0f;
        if (unknown ? unknown_exempt_W == nullptr : v < params.obstacle_cost) continue;
        const Eigen::Vector2d q = map.origin_W() + res * Eigen::Vector2d(x + 0.5, y + 0.5);
        const Eigen::Vector2d d = q - centre;
        if (std::abs(d.dot(ax)) > half_length || std::abs(d.dot(ay)) > half_width) continue;
        if (unknown && UnderRover(params, *unknown_exempt_W, q, e)) continue;
        if (visit(idx, q)) return true;
      }
  }
  return false;
}

}  // namespace

bool TracksClearAt(const GridMap& map, const std::string& layer, const StraddleParams& params,
                   const Eigen::Isometry2d& X_WR, Eigen::Vector2d* blocking_W,
                   const Eigen::Isometry2d* unknown_exempt_W, const std::vector<int>* exempt_cells) {
  if (!params.enabled()) return true;
  return !VisitTrackCells(map, layer, params, X_WR, unknown_exempt_W,
                          [&](int idx, const Eigen::Vector2d& q) {
                            if (exempt_cells &&
                                std::binary_search(exempt_cells->begin(), exempt_cells->end(), idx))
                              return false;
                            if (blocking_W) *blocking_W = q;
                            return true;
                          });
}

std::vector<int> TrackObstacleCells(const GridMap& map, const std::string& layer,
                                    const StraddleParams& params, const Eigen::Isometry2d& X_WR) {
  std::vector<int> cells;
  if (!params.enabled()) return cells;
  VisitTrackCells(map, layer, params, X_WR, nullptr, [&](int idx, const Eigen::Vector2d&) {
    cells.push_back(idx);
    return false;
  });
  std::sort(cells.begin(), cells.end());
  cells.erase(std::unique(cells.begin(), cells.end()), cells.end());
  return cells;
}

}  // namespace rover::nav
