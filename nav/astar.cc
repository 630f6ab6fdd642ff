#include "nav/astar.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "nav/demand.h"
#include "nav/distance_transform.h"
#include "nav/validate.h"

namespace rover::nav {
namespace {

constexpr double kSqrt2 = 1.41421356237309504880;
// octile distance ≤ this × Euclidean distance (worst case at 22.5°): sqrt(4 − 2·√2)
constexpr double kOctileOverEuclid = 1.08239220029239396;

bool IsUnknown(float c) { return c < 0.0f || std::isnan(c); }

// the factor of a cell before inflation; < 0 when blocked
float RawFactor(float cost, const AStarParams& p) {
  if (IsUnknown(cost)) {
    if (p.unknown_policy == UnknownPolicy::kLethal) return -1.0f;
    cost = p.unknown_policy == UnknownPolicy::kFree ? 0.0f : static_cast<float>(p.unknown_cost);
  }
  if (cost >= p.lethal_cost) return -1.0f;
  if (p.cost_model == CostModel::kBinary) return 1.0f;
  return static_cast<float>(1.0 + p.cost_weight * std::max(0.0f, cost) / 100.0);
}

// known lethal cells seed the inflation (unknown cells never do)
bool IsLethalSource(float cost, const AStarParams& p) {
  return !IsUnknown(cost) && cost >= p.lethal_cost;
}

// fills `factor` (and `clearance2`, squared clearance in cells², when inflating); returns the
// smallest factor of a passable cell (1 when none) and, in max_factor_out, the largest (>= 1)
double ComputeFactors(const GridMap& map, const std::string& layer, const AStarParams& p,
                      std::vector<float>* factor, std::vector<float>* clearance2,
                      float* max_factor_out = nullptr) {
  const auto& cost = map.layer(layer);
  const int n = map.num_cells();
  factor->resize(n);
  for (int i = 0; i < n; ++i) (*factor)[i] = RawFactor(cost[i], p);
  clearance2->clear();
  if (p.inflation_radius_m > 0.0) {
    std::vector<bool> source(n);
    for (int i = 0; i < n; ++i) source[i] = IsLethalSource(cost[i], p);
    *clearance2 = SquaredDistanceTransform(source, map.size_x(), map.size_y());
    const double r_cells = p.inflation_radius_m / map.resolution_m();
    const float r2 = static_cast<float>(r_cells * r_cells);
    for (int i = 0; i < n; ++i)
      if ((*clearance2)[i] <= r2) (*factor)[i] = -1.0f;
    if (p.inflation_band_m > 0.0 && p.inflation_band_weight > 0.0) {
      const double band_cells = p.inflation_band_m / map.resolution_m();
      const float outer2 = static_cast<float>((r_cells + band_cells) * (r_cells + band_cells));
      for (int i = 0; i < n; ++i) {
        const float c2 = (*clearance2)[i];
        if ((*factor)[i] < 0.0f || c2 > outer2) continue;
        const double u = 1.0 - (std::sqrt(static_cast<double>(c2)) - r_cells) / band_cells;
        (*factor)[i] *= static_cast<float>(1.0 + p.inflation_band_weight * std::clamp(u, 0.0, 1.0));
      }
    }
  }
  float min_factor = std::numeric_limits<float>::infinity();
  float max_factor = 1.0f;
  for (int i = 0; i < n; ++i)
    if ((*factor)[i] >= 0.0f) {
      min_factor = std::min(min_factor, (*factor)[i]);
      max_factor = std::max(max_factor, (*factor)[i]);
    }
  if (max_factor_out) *max_factor_out = max_factor;
  return std::isfinite(min_factor) ? min_factor : 1.0;
}

struct HeapGreater {
  template <class E>
  bool operator()(const E& a, const E& b) const {
    return a.f > b.f || (a.f == b.f && a.h > b.h);
  }
};

}  // namespace

void AStarParams::Validate() const {
  CheckRange("cost_weight", cost_weight, 0.0, 100.0);
  CheckRange("lethal_cost", lethal_cost, 1.0, 100.0);
  CheckRange("inflation_radius_m", inflation_radius_m, 0.0, 50.0);
  CheckRange("inflation_band_m", inflation_band_m, 0.0, 20.0);
  CheckRange("inflation_band_weight", inflation_band_weight, 0.0, 100.0);
  CheckRange("unknown_cost", unknown_cost, 0.0, 100.0);
  CheckRange("goal_tolerance_m", goal_tolerance_m, 0.0, 100.0);
  CheckRange("max_expansions", max_expansions, 0.0, 2.0e9);
  ValidateNested("straddle", straddle);
  CheckThat(straddle.obstacle_cost < lethal_cost || !straddle.enabled(), "straddle.obstacle_cost",
            "must be below lethal_cost");
}

std::vector<float> StepFactors(const GridMap& map, const std::string& layer,
                               const AStarParams& params) {
  std::vector<float> factor, clearance2;
  ComputeFactors(map, layer, params, &factor, &clearance2);
  return factor;
}

double PathCost(const std::vector<Eigen::Vector2i>& cells, const std::vector<float>& factors,
                int size_x, double resolution_m) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  double cost = 0.0;
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const int i = cells[k].y() * size_x + cells[k].x();
    if (factors[i] < 0.0f) return kInf;
    if (k == 0) continue;
    const Eigen::Vector2i d = cells[k] - cells[k - 1];
    if (std::abs(d.x()) > 1 || std::abs(d.y()) > 1 || d.isZero()) return kInf;
    const double len = (d.x() != 0 && d.y() != 0) ? resolution_m * kSqrt2 : resolution_m;
    cost += len * factors[i];
  }
  return cost;
}

AStarResult AStarPlanner::Plan(const GridMap& map, const std::string& layer,
                               const Eigen::Vector2d& start_W, const Eigen::Vector2d& goal_W,
                               const AStarParams& params) {
  ROVER_DEMAND(params.lethal_cost >= 1.0 && params.cost_weight >= 0.0 &&
               params.inflation_radius_m >= 0.0 && params.goal_tolerance_m >= 0.0);
  AStarResult result;
  const int sx = map.size_x(), sy = map.size_y(), n = map.num_cells();
  const double res = map.resolution_m();
  const auto start_cell = map.CellOf(start_W);
  if (!start_cell) {
    result.status = PlanStatus::kStartOffMap;
    return result;
  }

  // per-cell factors, inflation included
  std::vector<float> clearance2;
  float max_factor = 1.0f;
  const double min_factor = ComputeFactors(map, layer, params, &factor_, &clearance2, &max_factor);
  const int start = map.Index(*start_cell);
  if (params.straddle.enabled())
    masks_ = StraddleMasks(map, layer, params.lethal_cost, params.straddle);
  else
    masks_.clear();
  const bool straddle = !masks_.empty();
  if (factor_[start] < 0.0f) {
    const float raw = RawFactor(map.layer(layer)[start], params);
    if (!(params.escape_inflation_at_start && raw >= 0.0f && !clearance2.empty())) {
      result.status = PlanStatus::kStartBlocked;
      return result;
    }
    // reopen the inflated band near the start where clearance does not drop
    const auto& cost = map.layer(layer);
    const float c0 = clearance2[start];
    const int r = static_cast<int>(std::ceil(params.inflation_radius_m / res));
    const double r2 = std::pow(params.inflation_radius_m / res, 2);
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const Eigen::Vector2i c = *start_cell + Eigen::Vector2i(dx, dy);
        if (!map.InBounds(c) || dx * dx + dy * dy > r2) continue;
        const int i = map.Index(c);
        if (factor_[i] < 0.0f && clearance2[i] >= c0) {
          const float f = RawFactor(cost[i], params);
          if (f >= 0.0f) factor_[i] = f;
        }
      }
  }

  // buffers, reused; stamps avoid clearing O(cells) arrays per plan
  if (static_cast<int>(g_.size()) < n) {
    g_.resize(n);
    parent_.resize(n);
    stamp_.assign(n, 0);
    closed_.assign(n, 0);
    terminal_.assign(n, -1.0f);
    generation_ = 0;
  }
  if (++generation_ == 0) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    generation_ = 1;
  }
  // closed_ is a byte per cell, reset when the cell is first touched in this generation
  const std::uint32_t gen = generation_;

  // the goal set and its terminal costs
  std::vector<int> goal_cells;
  const auto goal_cell_in_map = map.CellOf(goal_W);
  Eigen::Vector2d goal_ref_W = goal_W;  // what the heuristic aims at
  if (goal_cell_in_map) {
    goal_ref_W = map.CenterOf(*goal_cell_in_map);
    const double tol = params.goal_tolerance_m;
    const int r = static_cast<int>(std::ceil(tol / res));
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const Eigen::Vector2i c = *goal_cell_in_map + Eigen::Vector2i(dx, dy);
        if (!map.InBounds(c)) continue;
        if ((dx != 0 || dy != 0) && (map.CenterOf(c) - goal_ref_W).norm() > tol) continue;
        const int i = map.Index(c);
        if (factor_[i] < 0.0f) continue;
        terminal_[i] = 0.0f;
        goal_cells.push_back(i);
      }
  } else {
    result.goal_projected = true;
    const auto add_border = [&](int ix, int iy) {
      const int i = map.Index(ix, iy);
      if (factor_[i] < 0.0f || terminal_[i] >= 0.0f) return;
      // the remainder priced pessimistically: the border facing the goal wins unless reaching it
      // costs more than the detour saves (admissible: the heuristic uses the smallest factor)
      terminal_[i] = static_cast<float>(max_factor * (map.CenterOf({ix, iy}) - goal_W).norm());
      goal_cells.push_back(i);
    };
    for (int ix = 0; ix < sx; ++ix) {
      add_border(ix, 0);
      add_border(ix, sy - 1);
    }
    for (int iy = 0; iy < sy; ++iy) {
      add_border(0, iy);
      add_border(sx - 1, iy);
    }
  }
  const auto clear_terminals = [&] {
    for (int i : goal_cells) terminal_[i] = -1.0f;
  };
  if (goal_cells.empty()) {
    result.status = PlanStatus::kGoalBlocked;
    return result;
  }

  // admissible, consistent heuristic (see the header)
  const Eigen::Vector2i goal_ref_cell = goal_cell_in_map.value_or(Eigen::Vector2i(0, 0));
  const double tol_slack = kOctileOverEuclid * params.goal_tolerance_m;
  const bool projected = result.goal_projected;
  // rounding must never push the heuristic above the true remainder (exact optimality)
  constexpr double kHeuristicShrink = 1.0 - 1e-12;
  const auto heuristic = [&](int i) -> double {
    const int ix = i % sx, iy = i / sx;
    if (projected) {
      const double ex = map.origin_W().x() + (ix + 0.5) * res - goal_W.x();
      const double ey = map.origin_W().y() + (iy + 0.5) * res - goal_W.y();
      return kHeuristicShrink * min_factor * std::sqrt(ex * ex + ey * ey);
    }
    const int ax = std::abs(ix - goal_ref_cell.x()), ay = std::abs(iy - goal_ref_cell.y());
    const double octile = res * (std::max(ax, ay) + (kSqrt2 - 1.0) * std::min(ax, ay));
    return kHeuristicShrink * min_factor * std::max(0.0, octile - tol_slack);
  };

  // search; the virtual node (index n) joins every goal cell at its terminal cost
  const int kVirtual = n;
  double g_virtual = std::numeric_limits<double>::infinity();
  int parent_virtual = -1;
  heap_.clear();
  g_[start] = 0.0;
  parent_[start] = -1;
  stamp_[start] = gen;
  closed_[start] = 0;
  heap_.push_back({heuristic(start), 0.0f, start});
  const HeapGreater greater;
  static constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  static constexpr int kBin[8] = {0, 0, 4, 4, 2, 6, 6, 2};  // StraddleHeadingBin of (kDx, kDy)
  bool reached = false;
  while (!heap_.empty()) {
    std::pop_heap(heap_.begin(), heap_.end(), greater);
    const HeapEntry e = heap_.back();
    heap_.pop_back();
    if (e.index == kVirtual) {
      reached = true;
      break;
    }
    const int i = e.index;
    if (closed_[i]) continue;
    closed_[i] = 1;
    ++result.expansions;
    if (params.max_expansions > 0 && result.expansions > params.max_expansions) break;
    const double gi = g_[i];
    if (terminal_[i] >= 0.0f) {
      const double gv = gi + terminal_[i];
      if (gv < g_virtual) {
        g_virtual = gv;
        parent_virtual = i;
        heap_.push_back({gv, 0.0f, kVirtual});
        std::push_heap(heap_.begin(), heap_.end(), greater);
      }
    }
    const int ix = i % sx, iy = i / sx;
    for (int k = 0; k < 8; ++k) {
      const int nx = ix + kDx[k], ny = iy + kDy[k];
      if (nx < 0 || ny < 0 || nx >= sx || ny >= sy) continue;
      const int j = ny * sx + nx;
      const float fj = factor_[j];
      if (fj < 0.0f) continue;
      if (k >= 4 && (factor_[iy * sx + nx] < 0.0f || factor_[ny * sx + ix] < 0.0f)) continue;
      if (straddle) {
        const unsigned bit = 1u << kBin[k];
        if ((masks_[j] & bit) || (i != start && (masks_[i] & bit))) continue;
      }
      const double ng = gi + (k >= 4 ? res * kSqrt2 : res) * fj;
      if (stamp_[j] != gen) {
        stamp_[j] = gen;
        closed_[j] = 0;
      } else if (closed_[j] || ng >= g_[j]) {
        continue;
      }
      g_[j] = ng;
      parent_[j] = i;
      const double h = heuristic(j);
      heap_.push_back({ng + h, static_cast<float>(h), j});
      std::push_heap(heap_.begin(), heap_.end(), greater);
    }
  }
  clear_terminals();
  if (!reached) {
    result.status = PlanStatus::kNoPath;
    return result;
  }

  // walk the parents back from the chosen goal cell
  for (int i = parent_virtual; i >= 0; i = parent_[i]) result.cells.push_back(map.CellOfIndex(i));
  std::reverse(result.cells.begin(), result.cells.end());
  result.status = PlanStatus::kFound;
  result.goal_cell = result.cells.back();
  result.cost = g_[parent_virtual];
  result.path_W.reserve(result.cells.size() + 1);
  result.path_W.push_back(start_W);
  for (std::size_t k = 1; k + 1 < result.cells.size(); ++k)
    result.path_W.push_back(map.CenterOf(result.cells[k]));
  const bool goal_in_last = goal_cell_in_map && *goal_cell_in_map == result.goal_cell;
  result.path_W.push_back(goal_in_last ? goal_W : map.CenterOf(result.goal_cell));
  return result;
}

AStarResult PlanAStar(const GridMap& map, const std::string& layer, const Eigen::Vector2d& start_W,
                      const Eigen::Vector2d& goal_W, const AStarParams& params) {
  AStarPlanner planner;
  return planner.Plan(map, layer, start_W, goal_W, params);
}

}  // namespace rover::nav
