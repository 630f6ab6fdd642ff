#pragma once
/// A* on a cost grid (Hart, Nilsson & Raphael 1968), 8-connected, for the safe mode (binary
/// obstacle map) and the conservative mode (costmap).
///
/// Step cost from cell a into its neighbour b: length(a→b) × factor(b), length = res or res·√2,
///  - binary model:        factor = 1 for every passable cell;
///  - cost-weighted model: factor = 1 + α·cost(b)/100 (Nav2 Smac's cost penalty, cost 0–100).
/// A cell is blocked when its cost ≥ lethal_cost, when it is unknown under UnknownPolicy::kLethal,
/// or when its centre lies within inflation_radius_m of the centre of a lethal (known) cell.
/// A diagonal step needs both orthogonal cells it passes to be passable (no corner cutting).
///
/// The heuristic is the octile distance to the goal cell times the smallest factor on the grid,
/// cells reopened by the start escape included (Euclidean distance when the goal is off the
/// map): admissible and consistent, so the cost found equals Dijkstra's. Flat arrays padded with
/// a blocked border, an open list of Dial's buckets (R. Dial, "Algorithm 360", CACM 12, 1969)
/// that pops in exact heap order, and buffers reused between calls.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "nav/grid_map.h"
#include "nav/path.h"
#include "nav/straddle.h"

namespace rover::nav {

enum class CostModel { kBinary, kCostWeighted };
inline constexpr std::array<std::pair<CostModel, const char*>, 2> kCostModelNames{{
    {CostModel::kBinary, "binary"},
    {CostModel::kCostWeighted, "cost_weighted"},
}};
inline constexpr const auto& EnumNames(CostModel) { return kCostModelNames; }

/// What an unknown cell (kUnknownCost, −1) is to the planner.
enum class UnknownPolicy {
  kFree,    ///< passable at cost 0
  kLethal,  ///< blocked (not inflated)
  kCost,    ///< passable at `unknown_cost` (blocked if unknown_cost ≥ lethal_cost)
};
inline constexpr std::array<std::pair<UnknownPolicy, const char*>, 3> kUnknownPolicyNames{{
    {UnknownPolicy::kFree, "free"},
    {UnknownPolicy::kLethal, "lethal"},
    {UnknownPolicy::kCost, "cost"},
}};
inline constexpr const auto& EnumNames(UnknownPolicy) { return kUnknownPolicyNames; }

/// Tuning for A*. Costs on the OccupancyGrid scale 0–100, lengths in metres.
struct AStarParams {
  CostModel cost_model{CostModel::kCostWeighted};
  double cost_weight{3.0};         ///< α of the cost-weighted model, 0..100 (dimensionless)
  double lethal_cost{100.0};       ///< cost ≥ this blocks a cell, 1..100
  double inflation_radius_m{0.0};  ///< rover half-width: clearance kept from lethal cells, 0..50 m
  /// Beyond the inflation radius, a band this wide where the step factor is multiplied by
  /// 1 + inflation_band_weight·(1 − (d − r) / band) (d: distance to the nearest lethal cell), so
  /// paths keep off obstacles where there is room and still thread narrow gaps (Nav2's
  /// inflation-layer decay), 0..20 m; 0 = off.
  double inflation_band_m{0.0};
  double inflation_band_weight{0.0};  ///< penalty at the band's inner edge, 0..100
  UnknownPolicy unknown_policy{UnknownPolicy::kCost};
  double unknown_cost{50.0};     ///< cost of an unknown cell under kCost, 0..100
  double goal_tolerance_m{0.0};  ///< a cell whose centre is this close to the goal cell ends
                                 ///< the search, 0..100 m
  /// A goal region: cells whose centre lies within this distance d of the goal cell's centre
  /// (and beyond goal_tolerance_m) also end the search, each at a terminal cost of
  /// kOctileOverEuclid × (largest factor on the grid) × d, the remainder priced pessimistically
  /// as for a goal off the map. The path reaches the goal itself wherever the detour to it costs
  /// less than that, and stops short of a goal that sits on an obstacle (a waypoint planned on
  /// the satellite map, where rocks under a metre are not seen), as Nav2's NavFn plans to the
  /// nearest free cell within its `tolerance`. 0..100 m; 0 = off.
  double goal_region_m{0.0};
  /// When the start sits in the inflated band of an obstacle (but not on it), cells within one
  /// inflation radius of the start whose clearance is at least the start's stay passable, so the
  /// rover can back away instead of reporting kStartBlocked.
  bool escape_inflation_at_start{true};
  int max_expansions{0};  ///< 0 = unlimited; else the search gives up (kNoPath)
  /// PlanInputs::start_blocked_directions hold for steps out of cells this close to the start,
  /// 0..50 m (the rover turns on the spot where it stands, and pure pursuit aims this far on).
  double start_turn_radius_m{1.0};
  /// Obstacles the rover may straddle (off by default): a step into a cell is allowed only when
  /// the wheel tracks along the step's direction are clear at both ends (nav/straddle.h; the
  /// start cell is exempt: the rover is already there).
  StraddleParams straddle;
  /// With straddling: where the path changes direction, the tracks must also be clear at the
  /// headings between (22.5° apart) at that cell, as for a rover turning there; a cell-state
  /// search judges this with each cell's best parent. Without it a path may turn at the mouth
  /// of a corridor the rover's corners cannot swing through.
  bool check_turn_sweep{true};

  template <class A>
  void Serialize(A* a) {
    a->Visit("cost_model", &cost_model);
    a->Visit("cost_weight", &cost_weight);
    a->Visit("lethal_cost", &lethal_cost);
    a->Visit("inflation_radius_m", &inflation_radius_m);
    a->Visit("inflation_band_m", &inflation_band_m);
    a->Visit("inflation_band_weight", &inflation_band_weight);
    a->Visit("unknown_policy", &unknown_policy);
    a->Visit("unknown_cost", &unknown_cost);
    a->Visit("goal_tolerance_m", &goal_tolerance_m);
    a->Visit("goal_region_m", &goal_region_m);
    a->Visit("escape_inflation_at_start", &escape_inflation_at_start);
    a->Visit("max_expansions", &max_expansions);
    a->Visit("start_turn_radius_m", &start_turn_radius_m);
    a->Visit("straddle", &straddle);
    a->Visit("check_turn_sweep", &check_turn_sweep);
  }
  /// @throws std::invalid_argument naming the field.
  void Validate() const;
};

enum class PlanStatus {
  kFound,         ///< path_W leads from the start to the goal (or to the projected border cell)
  kNoPath,        ///< start and goal are passable but not connected (or max_expansions hit)
  kStartBlocked,  ///< the start cell is blocked (lethal, unknown-lethal or inflated)
  kGoalBlocked,   ///< every goal cell (within tolerance, or on the border) is blocked
  kStartOffMap,   ///< the start is not inside the grid
};
inline constexpr std::array<std::pair<PlanStatus, const char*>, 5> kPlanStatusNames{{
    {PlanStatus::kFound, "found"},
    {PlanStatus::kNoPath, "no_path"},
    {PlanStatus::kStartBlocked, "start_blocked"},
    {PlanStatus::kGoalBlocked, "goal_blocked"},
    {PlanStatus::kStartOffMap, "start_off_map"},
}};
inline constexpr const auto& EnumNames(PlanStatus) { return kPlanStatusNames; }
inline const char* ToString(PlanStatus s) { return kPlanStatusNames[static_cast<int>(s)].second; }

/// A place the rover can reach from where it stands by a motion the caller has checked at the
/// exact heading (nav/start_seeds.h: a turn on the spot, then a straight drive), from which the
/// search may start instead of the start cell.
struct PlanSeed {
  Eigen::Vector2d point_W{0, 0};  ///< where the motion ends
  /// The motion's cost beyond the straight line from the start (a turn on the spot, priced as
  /// metres of driving at factor 1), ≥ 0.
  double extra_cost{0.0};
  /// Directions (bit c: c·45° counter-clockwise from +x) the path may leave the seed's cell in:
  /// those the rover, holding the motion's heading there, can take without turning on the spot.
  /// 0 = none (the seed is unused).
  std::uint8_t directions{0xFF};
};

/// What one Plan() call knows beyond the map and the parameters.
struct PlanInputs {
  /// Directions the rover cannot set off in from where it stands: bit c forbids steps toward
  /// c·45° counter-clockwise from +x out of cells within start_turn_radius_m of the start
  /// (nav/motion_check.h BlockedTurnDirections: the turn to them sweeps a wheel over an
  /// obstacle). 0 = none.
  std::uint8_t start_blocked_directions{0};
  /// StraddleMasks(map, layer, lethal_cost, straddle) computed already by the caller for this
  /// very map and these parameters (the mode's path check needs them too); nullptr: Plan()
  /// computes them.
  const std::vector<std::uint8_t>* straddle_masks{nullptr};
  /// With straddling: cells within this distance of the start take their heading bits from the
  /// bare wheels (the tracks without StraddleParams::margin_m), so that a rover standing within
  /// the margin of a rock, where every neighbouring cell is blocked with it, can still drive
  /// out; the bits are re-tested at the exact bin headings (TracksClearAt). 0..5 m; 0 = off.
  double start_track_escape_m{0.0};
  /// With start_track_escape_m: cells (ascending indices) that do not block the bare wheels
  /// there: those the map shows under the rover's bare wheels where it stands (JudgeStart in
  /// nav/motion_check.h), so that the planner lets a rover move off them, as the motion check
  /// does; else every step out of the start meets them and the rover is walled in where it stands
  /// (mixed multi seed 1, at 225 m: the A* expanded the start cell alone, with every recovery
  /// used up).
  std::vector<int> start_exempt_cells;
  /// With start_track_escape_m: the rover's exact heading (rad), if known. There a heading bit is
  /// also cleared when the bin lies within 22.5° of this heading or its reverse (so the grid
  /// steps nearest the heading are among them) and the bare wheels are clear at this exact
  /// heading: the rover can drive straight on or back from where it stands even where the bin's
  /// own heading is not clear, and the motion check judges the drive at the real heading (mixed
  /// multi seed 4: the A* expanded the start cell alone, at −38°, between bins, with the wheels
  /// clear).
  std::optional<double> start_heading_rad;
  /// Non-empty: the search starts from these instead of the start cell (a heading-aware start:
  /// the grid's 8 directions and its heading bins are too coarse to tell which way a rover
  /// hemmed in by rocks can set off). A seed counts only when the straight line from the start
  /// to it crosses passable cells; it costs that line's length × the cells' factors plus its
  /// extra_cost. start_blocked_directions is then ignored (the seeds hold the turns).
  std::vector<PlanSeed> seeds;
};

struct AStarResult {
  PlanStatus status{PlanStatus::kNoPath};
  std::vector<Eigen::Vector2i> cells;  ///< start cell … goal cell (empty unless kFound)
  /// The exact start, the centres of the intermediate cells, then the goal point when it lies in
  /// the last cell, else that cell's centre. Empty unless kFound.
  Path2 path_W;
  double cost{0.0};                 ///< Σ step costs along `cells` (metres × factor)
  bool goal_projected{false};       ///< the goal was off the map: the path ends on the border
  Eigen::Vector2i goal_cell{0, 0};  ///< the cell the path ends in
  int expansions{0};                ///< cells expanded
  /// With PlanInputs::seeds: the seed the path starts from (cells[0] is its cell, and path_W
  /// runs start → seed point → …), else −1.
  int seed{-1};
};

/// A* with reusable buffers: one planner per thread; Plan() allocates only when a grid is larger
/// than any seen before.
class AStarPlanner {
 public:
  /// Plans from start_W to goal_W on `layer` of `map` (OccupancyGrid costs). A goal off the map is
  /// projected: the path ends on the reachable border cell minimising cost-so-far + (largest
  /// factor on the grid × straight-line distance to the goal) — the remainder priced
  /// pessimistically, so the path heads for the border nearest the goal.
  /// @pre params.Validate() passes (demanded through a cheap check); map has `layer`.
  AStarResult Plan(const GridMap& map, const std::string& layer, const Eigen::Vector2d& start_W,
                   const Eigen::Vector2d& goal_W, const AStarParams& params,
                   const PlanInputs& inputs = {});

  /// The per-cell step factors of the last Plan(): < 0 blocked, else the factor (see above).
  const std::vector<float>& factors() const { return factor_; }
  /// The straddle masks of the last Plan() (empty when straddling is off).
  const std::vector<std::uint8_t>& straddle_masks() const { return masks_; }

 private:
  struct HeapEntry {
    double f;
    float h;  ///< ties on f go to the smaller h (the entry nearer the goal)
    int index;
  };
  /// Per padded cell: g (−inf once closed), parent (padded index) and a stamp: == open_gen_
  /// when reached in this search, else untouched (g and parent stale).
  struct Node {
    double g;
    int parent;
    std::uint32_t stamp;
  };
  /// The open list: a monotone bucket queue (Dial's buckets, width `width` in f) whose lowest
  /// bucket is a binary heap, so entries leave in exact (f, h) order as from one binary heap,
  /// at the price of a heap of a few entries. A* with a consistent heuristic pushes f at least
  /// the last popped f (rounding aside: such entries join the lowest bucket), and at most two
  /// largest steps above it; entries beyond the buckets' span wait in an overflow heap that
  /// every pop consults, so the order stays exact for any key.
  struct OpenQueue {
    void Reset(double f0, double width, int num_buckets);
    void Push(const HeapEntry& e);
    bool Pop(HeapEntry* e);  ///< false when empty

    std::vector<std::vector<HeapEntry>> buckets;  ///< ring, slot = bucket index & mask
    std::vector<HeapEntry> low;                   ///< the current bucket, a heap
    std::vector<HeapEntry> overflow;              ///< a heap
    double f0{0.0}, inv_width{1.0};
    std::int64_t cursor{0};  ///< bucket index of `low`
    std::int64_t mask{0};
    std::size_t bucketed{0};  ///< entries in `buckets`
  };
  std::vector<float> factor_;
  std::vector<std::uint8_t> masks_;
  // the search works on a copy padded with a border of blocked cells (no bounds checks)
  std::vector<float> pad_factor_;
  std::vector<std::uint8_t> pad_masks_;
  std::vector<Node> nodes_;
  std::vector<float> terminal_;  ///< padded; goal-set terminal cost, < 0 not a goal cell
  OpenQueue open_;
  std::uint32_t open_gen_{0};
};

/// One-shot convenience over AStarPlanner.
AStarResult PlanAStar(const GridMap& map, const std::string& layer, const Eigen::Vector2d& start_W,
                      const Eigen::Vector2d& goal_W, const AStarParams& params);

/// Sum of step costs along a chain of 8-connected cells under `factors` (as AStarPlanner::
/// factors()); +infinity if a cell is blocked or two consecutive cells are not neighbours.
double PathCost(const std::vector<Eigen::Vector2i>& cells, const std::vector<float>& factors,
                int size_x, double resolution_m);

/// Per-cell step factors (see the file comment) without the start escape: what Plan() uses
/// before it looks at the start. Exposed for tests and for path checks.
std::vector<float> StepFactors(const GridMap& map, const std::string& layer,
                               const AStarParams& params);

}  // namespace rover::nav
