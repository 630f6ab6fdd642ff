#include "nav/astar.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <numbers>
#include <optional>

#include "nav/demand.h"
#include "nav/distance_transform.h"
#include "nav/validate.h"

namespace rover::nav {
namespace {

// kTurnSweep[a][b]: the straddle heading bins (22.5° each over 180°, nav/straddle.h) a rover
// passes through turning on the spot from compass direction a to b (45° steps counter-clockwise
// from +x) the shorter way; a reversal (180°) passes them all.
constexpr std::array<std::array<std::uint8_t, 8>, 8> MakeTurnSweep() {
  std::array<std::array<std::uint8_t, 8>, 8> t{};
  for (int a = 0; a < 8; ++a)
    for (int b = 0; b < 8; ++b) {
      int d = ((b - a) % 8 + 8) % 8;  // 0..7 steps counter-clockwise
      if (d > 4) d -= 8;              // −3..4
      if (d == 4) {
        t[a][b] = 0xff;
        continue;
      }
      std::uint8_t bins = 0;
      const int sign = d >= 0 ? 1 : -1;
      for (int s = 0; s <= 2 * d * sign; ++s)
        bins = static_cast<std::uint8_t>(bins | 1u << (((2 * a + sign * s) % 8 + 8) % 8));
      t[a][b] = bins;
    }
  return t;
}
constexpr auto kTurnSweep = MakeTurnSweep();

// Calls fn(cell) for every in-bounds cell whose centre lies within radius_m of centre's.
template <class Fn>
void ForCellsWithin(const GridMap& map, const Eigen::Vector2i& centre, double radius_m,
                    const Fn& fn) {
  const double rc = radius_m / map.resolution_m();
  const int r = static_cast<int>(std::ceil(rc));
  for (int dy = -r; dy <= r; ++dy)
    for (int dx = -r; dx <= r; ++dx) {
      const Eigen::Vector2i c = centre + Eigen::Vector2i(dx, dy);
      if (map.InBounds(c) && dx * dx + dy * dy <= rc * rc) fn(c);
    }
}

}  // namespace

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
  float* f = factor->data();
  // RawFactor() per cell, its branches hoisted so the loop vectorises (same values)
  const double lethal = p.lethal_cost, weight = p.cost_weight;
  const bool binary = p.cost_model == CostModel::kBinary;
  const double unknown_as = p.unknown_policy == UnknownPolicy::kLethal
                                ? std::numeric_limits<double>::infinity()
                            : p.unknown_policy == UnknownPolicy::kFree
                                ? 0.0
                                : static_cast<double>(static_cast<float>(p.unknown_cost));
  for (int i = 0; i < n; ++i) {
    const float c = cost[i];
    const double v = c >= 0.0f ? static_cast<double>(c) : unknown_as;  // NaN is unknown too
    const float raw = binary ? 1.0f : static_cast<float>(1.0 + weight * v / 100.0);
    f[i] = v >= lethal ? -1.0f : raw;
  }
  clearance2->clear();
  if (p.inflation_radius_m > 0.0) {
    std::vector<bool> source(n);
    for (int i = 0; i < n; ++i) source[i] = IsLethalSource(cost[i], p);
    *clearance2 = SquaredDistanceTransform(source, map.size_x(), map.size_y());
    const float* clear2 = clearance2->data();
    const double r_cells = p.inflation_radius_m / map.resolution_m();
    const float r2 = static_cast<float>(r_cells * r_cells);
    const bool band = p.inflation_band_m > 0.0 && p.inflation_band_weight > 0.0;
    const double band_cells = p.inflation_band_m / map.resolution_m();
    const float outer2 = static_cast<float>((r_cells + band_cells) * (r_cells + band_cells));
    for (int i = 0; i < n; ++i) {
      const float c2 = clear2[i];
      if (c2 <= r2) {
        f[i] = -1.0f;
      } else if (band && f[i] >= 0.0f && c2 <= outer2) {
        const double u = 1.0 - (std::sqrt(static_cast<double>(c2)) - r_cells) / band_cells;
        f[i] *= static_cast<float>(1.0 + p.inflation_band_weight * std::clamp(u, 0.0, 1.0));
      }
    }
  }
  constexpr float kInfF = std::numeric_limits<float>::infinity();
  float min_factor = kInfF;
  float max_factor = 1.0f;
  for (int i = 0; i < n; ++i) {
    min_factor = std::min(min_factor, f[i] >= 0.0f ? f[i] : kInfF);
    max_factor = std::max(max_factor, f[i]);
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
  CheckRange("goal_region_m", goal_region_m, 0.0, 100.0);
  CheckRange("max_expansions", max_expansions, 0.0, 2.0e9);
  CheckRange("start_turn_radius_m", start_turn_radius_m, 0.0, 50.0);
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

// the open list (see the header)
void AStarPlanner::OpenQueue::Reset(double f0_in, double width, int num_buckets) {
  ROVER_DEMAND(width > 0.0 && num_buckets > 0 && (num_buckets & (num_buckets - 1)) == 0);
  if (static_cast<int>(buckets.size()) != num_buckets) buckets.resize(num_buckets);
  for (auto& b : buckets) b.clear();
  low.clear();
  overflow.clear();
  f0 = f0_in;
  inv_width = 1.0 / width;
  cursor = 0;
  mask = num_buckets - 1;
  bucketed = 0;
}

inline void AStarPlanner::OpenQueue::Push(const HeapEntry& e) {
  // below the first bucket (rounding) counts as the lowest; beyond the last (or NaN, from a NaN
  // goal) goes to the overflow
  const double u = (e.f - f0) * inv_width;
  const std::int64_t index = u <= static_cast<double>(cursor) ? cursor
                             : u < static_cast<double>(cursor + mask + 1)
                                 ? static_cast<std::int64_t>(u)
                                 : cursor + mask + 1;
  const HeapGreater greater;
  if (index <= cursor) {
    low.push_back(e);
    std::push_heap(low.begin(), low.end(), greater);
  } else if (index <= cursor + mask) {
    buckets[index & mask].push_back(e);
    ++bucketed;
  } else {
    overflow.push_back(e);
    std::push_heap(overflow.begin(), overflow.end(), greater);
  }
}

inline bool AStarPlanner::OpenQueue::Pop(HeapEntry* e) {
  const HeapGreater greater;
  // the lowest non-empty bucket becomes the heap
  if (low.empty() && bucketed > 0) {
    do ++cursor;
    while (buckets[cursor & mask].empty());
    low.swap(buckets[cursor & mask]);
    bucketed -= low.size();
    std::make_heap(low.begin(), low.end(), greater);
  }
  // every bucket lies above `low`; the overflow may hold anything from the cursor up
  const bool from_low =
      !low.empty() && (overflow.empty() || !greater(low.front(), overflow.front()));
  auto& heap = from_low ? low : overflow;
  if (heap.empty()) return false;
  std::pop_heap(heap.begin(), heap.end(), greater);
  *e = heap.back();
  heap.pop_back();
  if (!from_low && bucketed == 0 && low.empty()) {
    // buckets all empty: restart them at the popped key so later pushes are bucketed again
    const double u = (e->f - f0) * inv_width;
    if (u > static_cast<double>(cursor) && u < 9.0e18) cursor = static_cast<std::int64_t>(u);
  }
  return true;
}

AStarResult AStarPlanner::Plan(const GridMap& map, const std::string& layer,
                               const Eigen::Vector2d& start_W, const Eigen::Vector2d& goal_W,
                               const AStarParams& params, const PlanInputs& inputs) {
  ROVER_DEMAND(params.lethal_cost >= 1.0 && params.cost_weight >= 0.0 &&
               params.inflation_radius_m >= 0.0 && params.goal_tolerance_m >= 0.0);
  AStarResult result;
  const int sx = map.size_x(), sy = map.size_y();
  const double res = map.resolution_m();
  const auto start_cell = map.CellOf(start_W);
  if (!start_cell) {
    result.status = PlanStatus::kStartOffMap;
    return result;
  }

  // per-cell factors, inflation included
  std::vector<float> clearance2;
  float max_factor = 1.0f;
  double min_factor = ComputeFactors(map, layer, params, &factor_, &clearance2, &max_factor);
  const int start = map.Index(*start_cell);
  if (!params.straddle.enabled())
    masks_.clear();
  else if (inputs.straddle_masks && inputs.straddle_masks->size() == factor_.size())
    masks_ = *inputs.straddle_masks;
  else
    masks_ = StraddleMasks(map, layer, params.lethal_cost, params.straddle);
  const bool straddle = !masks_.empty();
  if (straddle && inputs.start_track_escape_m > 0.0) {
    StraddleParams bare = params.straddle;
    bare.margin_m = 0.0;
    const std::vector<int>* exempt =
        inputs.start_exempt_cells.empty() ? nullptr : &inputs.start_exempt_cells;
    ForCellsWithin(map, *start_cell, inputs.start_track_escape_m, [&](const Eigen::Vector2i& c) {
      std::uint8_t& mask = masks_[map.Index(c)];
      std::optional<bool> clear_at_heading;  // the bare wheels at the rover's own heading
      for (int b = 0; b < kStraddleHeadings; ++b) {
        if (!(mask & (1u << b))) continue;
        const double heading = b * std::numbers::pi / kStraddleHeadings;
        const Eigen::Isometry2d X(Eigen::Translation2d(map.CenterOf(c)) *
                                  Eigen::Rotation2Dd(heading));
        bool clear = TracksClearAt(map, layer, bare, X, nullptr, nullptr, exempt);
        if (!clear && inputs.start_heading_rad &&
            std::abs(std::remainder(heading - *inputs.start_heading_rad, std::numbers::pi)) <=
                std::numbers::pi / kStraddleHeadings + 1e-9) {
          if (!clear_at_heading) {
            const Eigen::Isometry2d Xh(Eigen::Translation2d(map.CenterOf(c)) *
                                       Eigen::Rotation2Dd(*inputs.start_heading_rad));
            clear_at_heading = TracksClearAt(map, layer, bare, Xh, nullptr, nullptr, exempt);
          }
          clear = *clear_at_heading;
        }
        if (clear) mask &= static_cast<std::uint8_t>(~(1u << b));
      }
    });
  }
  if (factor_[start] < 0.0f) {
    const float raw = RawFactor(map.layer(layer)[start], params);
    if (!(params.escape_inflation_at_start && raw >= 0.0f && !clearance2.empty())) {
      result.status = PlanStatus::kStartBlocked;
      return result;
    }
    // reopen the inflated band near the start where clearance does not drop
    const auto& cost = map.layer(layer);
    const float c0 = clearance2[start];
    ForCellsWithin(map, *start_cell, params.inflation_radius_m, [&](const Eigen::Vector2i& c) {
      const int i = map.Index(c);
      if (factor_[i] >= 0.0f || clearance2[i] < c0) return;
      const float f = RawFactor(cost[i], params);
      if (f < 0.0f) return;
      factor_[i] = f;
      // a reopened cell may be cheaper than any other: the heuristic must know
      min_factor = std::min(min_factor, static_cast<double>(f));
    });
  }

  // padded copies (a blocked border spares the bounds checks); stamps avoid clearing the
  // O(cells) node array per plan
  const int w = sx + 2, np = w * (sy + 2);
  const auto pad = [w](int i, int row) { return i + w + 1 + 2 * row; };  // row = i / sx
  if (static_cast<int>(nodes_.size()) < np) {
    nodes_.assign(np, Node{0.0, -1, 0});
    terminal_.assign(np, -1.0f);
    open_gen_ = 0;
  }
  if (++open_gen_ == 0) {
    for (auto& node : nodes_) node.stamp = 0;
    open_gen_ = 1;
  }
  const std::uint32_t open_gen = open_gen_;
  pad_factor_.assign(np, -1.0f);
  for (int iy = 0; iy < sy; ++iy)
    std::copy_n(factor_.begin() + iy * sx, sx, pad_factor_.begin() + pad(iy * sx, iy));
  if (straddle) {
    pad_masks_.assign(np, 0);
    for (int iy = 0; iy < sy; ++iy)
      std::copy_n(masks_.begin() + iy * sx, sx, pad_masks_.begin() + pad(iy * sx, iy));
  }
  const auto padded = [&](int i) { return pad(i, i / sx); };

  // the goal set and its terminal costs
  std::vector<int> goal_cells;  // padded indices
  const auto goal_cell_in_map = map.CellOf(goal_W);
  Eigen::Vector2d goal_ref_W = goal_W;  // what the heuristic aims at
  if (goal_cell_in_map) {
    goal_ref_W = map.CenterOf(*goal_cell_in_map);
    const double tol = params.goal_tolerance_m;
    const double region = std::max(tol, params.goal_region_m);
    // the region by metric distance from the goal cell's centre (the terminal cost's d)
    const int r = static_cast<int>(std::ceil(region / res));
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const Eigen::Vector2i c = *goal_cell_in_map + Eigen::Vector2i(dx, dy);
        if (!map.InBounds(c)) continue;
        const double d = (map.CenterOf(c) - goal_ref_W).norm();
        if ((dx != 0 || dy != 0) && d > region) continue;
        const int i = map.Index(c);
        if (factor_[i] < 0.0f) continue;
        // beyond the tolerance, at least the cheapest way on to the goal (keeps h admissible)
        terminal_[padded(i)] = (dx == 0 && dy == 0) || d <= tol
                                   ? 0.0f
                                   : static_cast<float>(kOctileOverEuclid * max_factor * d);
        goal_cells.push_back(padded(i));
      }
  } else {
    result.goal_projected = true;
    const auto add_border = [&](int ix, int iy) {
      const int i = map.Index(ix, iy), pi = padded(i);
      if (factor_[i] < 0.0f || terminal_[pi] >= 0.0f) return;
      // the remainder priced pessimistically: the border facing the goal wins unless reaching it
      // costs more than the detour saves (admissible: the heuristic uses the smallest factor)
      terminal_[pi] = static_cast<float>(max_factor * (map.CenterOf({ix, iy}) - goal_W).norm());
      goal_cells.push_back(pi);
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

  // admissible, consistent heuristic (see the header), of padded cell coordinates
  const Eigen::Vector2i goal_ref_cell = goal_cell_in_map.value_or(Eigen::Vector2i(0, 0));
  const int gx = goal_ref_cell.x() + 1, gy = goal_ref_cell.y() + 1;
  const double tol_slack = kOctileOverEuclid * params.goal_tolerance_m;
  const bool projected = result.goal_projected;
  // rounding must never push the heuristic above the true remainder (exact optimality)
  constexpr double kHeuristicShrink = 1.0 - 1e-12;
  const double h_scale = kHeuristicShrink * min_factor;
  const double ox = map.origin_W().x() - goal_W.x(), oy = map.origin_W().y() - goal_W.y();
  const auto heuristic = [&](int px, int py) -> double {
    if (projected) {
      const double ex = ox + (px - 0.5) * res, ey = oy + (py - 0.5) * res;
      return h_scale * std::sqrt(ex * ex + ey * ey);
    }
    const int ax = std::abs(px - gx), ay = std::abs(py - gy);
    const double octile = res * (std::max(ax, ay) + (kSqrt2 - 1.0) * std::min(ax, ay));
    return h_scale * std::max(0.0, octile - tol_slack);
  };

  // the open list's buckets: a hundredth of the cheapest step wide (a few entries each),
  // spanning two dearest steps
  const double width = 0.01 * res * min_factor;
  const double span = 2.0 * kSqrt2 * res * max_factor;
  int num_buckets = 8;
  while (num_buckets < 4096 && num_buckets < span / width + 2.0) num_buckets *= 2;
  const int pstart = padded(start);
  // the sources: the start cell, or the seeds (PlanInputs::seeds), each the cheapest of those
  // in its cell; Node::parent −1 marks the start, −2 − s seed s
  struct Source {
    int index;  ///< padded
    double g;
    int parent;
  };
  std::vector<Source> sources;
  if (inputs.seeds.empty()) {
    sources.push_back({pstart, 0.0, -1});
  } else {
    for (std::size_t s = 0; s < inputs.seeds.size(); ++s) {
      const PlanSeed& seed = inputs.seeds[s];
      const auto cell = map.CellOf(seed.point_W);
      if (seed.directions == 0 || !cell || !(seed.extra_cost >= 0.0)) continue;
      // the straight line from the start, over passable cells, at their factors
      const Eigen::Vector2d d = seed.point_W - start_W;
      const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / (0.5 * res))));
      double g = seed.extra_cost;
      bool passable = true;
      for (int k = 1; k <= n && passable; ++k) {
        const auto c = map.CellOf(start_W + d * (static_cast<double>(k) / n));
        const float f = c ? factor_[map.Index(*c)] : -1.0f;
        passable = f >= 0.0f;
        g += d.norm() / n * f;
      }
      if (!passable) continue;
      const int pi = padded(map.Index(*cell));
      auto same = std::find_if(sources.begin(), sources.end(),
                               [pi](const Source& o) { return o.index == pi; });
      if (same == sources.end())
        sources.push_back({pi, g, -2 - static_cast<int>(s)});
      else if (g < same->g)
        *same = {pi, g, -2 - static_cast<int>(s)};
    }
    if (sources.empty()) {
      clear_terminals();
      result.status = PlanStatus::kNoPath;
      return result;
    }
  }
  double f_min = std::numeric_limits<double>::infinity();
  for (const Source& src : sources)
    f_min = std::min(f_min, src.g + heuristic(src.index % w, src.index / w));
  open_.Reset(f_min, width, num_buckets);

  // search; the virtual node (index np) joins every goal cell at its terminal cost
  const int kVirtual = np;
  double g_virtual = std::numeric_limits<double>::infinity();
  double g_goal = 0.0;  // g of the goal cell behind g_virtual
  int parent_virtual = -1;
  constexpr double kClosed = -std::numeric_limits<double>::infinity();
  for (const Source& src : sources) {
    const double h = heuristic(src.index % w, src.index / w);
    nodes_[src.index] = {src.g, src.parent, open_gen};
    open_.Push({src.g + h, static_cast<float>(h), src.index});
  }
  // neighbours: east, west, north, south, then NE, SE, NW, SW
  static constexpr int kDx[8] = {1, -1, 0, 0, 1, 1, -1, -1};
  static constexpr int kDy[8] = {0, 0, 1, -1, 1, -1, 1, -1};
  static constexpr int kBin[8] = {0, 0, 4, 4, 2, 6, 6, 2};      // StraddleHeadingBin of (kDx, kDy)
  static constexpr int kCompass[8] = {0, 4, 2, 6, 1, 7, 3, 5};  // (kDx, kDy) in 45° steps
  // steps out of a seed's cell keep near its heading (PlanSeed::directions), as move bits
  const auto seed_moves = [&](int parent) {
    const std::uint8_t dirs = inputs.seeds[-2 - parent].directions;
    unsigned moves = 0;
    for (int k = 0; k < 8; ++k)
      if (dirs & (1u << kCompass[k])) moves |= 1u << k;
    return moves;
  };
  const bool sweep = straddle && params.check_turn_sweep;
  unsigned start_blocked_moves = 0;
  if (inputs.seeds.empty())
    for (int k = 0; k < 8; ++k)
      if (inputs.start_blocked_directions & (1u << kCompass[k])) start_blocked_moves |= 1u << k;
  const double turn_cells = params.start_turn_radius_m / res;
  const double start_turn_cells2 = turn_cells * turn_cells;
  int offset[8];
  for (int k = 0; k < 8; ++k) offset[k] = kDy[k] * w + kDx[k];
  const double step_len[2] = {res, res * kSqrt2};
  const float* pf = pad_factor_.data();
  const std::uint8_t* pm = pad_masks_.data();
  Node* nodes = nodes_.data();
  bool reached = false;
  HeapEntry e;
  while (open_.Pop(&e)) {
    if (e.index == kVirtual) {
      reached = true;
      break;
    }
    const int i = e.index;
    Node& ni = nodes[i];
    const double gi = ni.g;
    if (gi == kClosed) continue;  // a stale entry: i was reached cheaper since
    ni.g = kClosed;
    ++result.expansions;
    if (params.max_expansions > 0 && result.expansions > params.max_expansions) break;
    if (terminal_[i] >= 0.0f) {
      const double gv = gi + terminal_[i];
      if (gv < g_virtual) {
        g_virtual = gv;
        g_goal = gi;
        parent_virtual = i;
        open_.Push({gv, 0.0f, kVirtual});
      }
    }
    const int py = i / w, px = i - py * w;
    // the passable moves as bits; a diagonal also needs both orthogonal cells it passes
    float fn[8];
    unsigned moves = 0;
    for (int k = 0; k < 8; ++k) {
      fn[k] = pf[i + offset[k]];
      moves |= static_cast<unsigned>(fn[k] >= 0.0f) << k;
    }
    const unsigned e0 = moves & 1u, w0 = (moves >> 1) & 1u, n0 = (moves >> 2) & 1u,
                   s0 = (moves >> 3) & 1u;
    moves &= 0x0Fu | (e0 & n0) << 4 | (e0 & s0) << 5 | (w0 & n0) << 6 | (w0 & s0) << 7;
    if (straddle) {
      // the start's cell and a seed's are exempt: the rover is there, its tracks clear
      const unsigned mask_i = ni.parent >= 0 ? pm[i] : 0u;
      for (int k = 0; k < 8; ++k)
        if ((mask_i | pm[i + offset[k]]) & (1u << kBin[k])) moves &= ~(1u << k);
      // a change of direction here sweeps the headings between
      if (sweep && mask_i != 0u && ni.parent >= 0) {
        const int d = i - ni.parent;
        int in = 0;
        while (in < 8 && offset[in] != d) ++in;
        if (in < 8)
          for (int k = 0; k < 8; ++k)
            if (mask_i & kTurnSweep[kCompass[in]][kCompass[k]]) moves &= ~(1u << k);
      }
    }
    if (ni.parent <= -2) moves &= seed_moves(ni.parent);
    if (start_blocked_moves != 0) {
      const int dx = px - pstart % w, dy = py - pstart / w;
      if (dx * dx + dy * dy <= start_turn_cells2) moves &= ~start_blocked_moves;
    }
    for (; moves != 0; moves &= moves - 1) {
      const int k = std::countr_zero(moves);
      const int j = i + offset[k];
      const double ng = gi + step_len[k >= 4] * fn[k];
      Node& nj = nodes[j];
      // closed cells hold kClosed, below any ng
      if (nj.stamp == open_gen) {
        if (!(ng < nj.g)) continue;
      } else {
        nj.stamp = open_gen;
      }
      nj.g = ng;
      nj.parent = i;
      const double h = heuristic(px + kDx[k], py + kDy[k]);
      open_.Push({ng + h, static_cast<float>(h), j});
    }
  }
  clear_terminals();
  if (!reached) {
    result.status = PlanStatus::kNoPath;
    return result;
  }

  // walk the parents back from the chosen goal cell to the source
  int root = -1;
  for (int i = parent_virtual;; i = nodes[i].parent) {
    result.cells.emplace_back(i % w - 1, i / w - 1);
    if (nodes[i].parent < 0) {
      root = nodes[i].parent;
      break;
    }
  }
  std::reverse(result.cells.begin(), result.cells.end());
  result.status = PlanStatus::kFound;
  result.goal_cell = result.cells.back();
  result.cost = g_goal;
  result.seed = root <= -2 ? -2 - root : -1;
  result.path_W.reserve(result.cells.size() + 2);
  result.path_W.push_back(start_W);
  if (result.seed >= 0) result.path_W.push_back(inputs.seeds[result.seed].point_W);
  const bool goal_in_last = goal_cell_in_map && *goal_cell_in_map == result.goal_cell;
  if (result.seed >= 0 && result.cells.size() == 1) return result;  // ends at the seed
  for (std::size_t k = 1; k + 1 < result.cells.size(); ++k)
    result.path_W.push_back(map.CenterOf(result.cells[k]));
  result.path_W.push_back(goal_in_last ? goal_W : map.CenterOf(result.goal_cell));
  return result;
}

AStarResult PlanAStar(const GridMap& map, const std::string& layer, const Eigen::Vector2d& start_W,
                      const Eigen::Vector2d& goal_W, const AStarParams& params) {
  AStarPlanner planner;
  return planner.Plan(map, layer, start_W, goal_W, params);
}

}  // namespace rover::nav
