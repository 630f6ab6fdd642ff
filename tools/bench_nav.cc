// `rover bench nav`: A* corner to corner on random cost grids of 200², 400² and 2000² cells
// (binary and cost-weighted), the efficient-mode B-spline, A*-path smoothing and one pure-pursuit
// step, each per call.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "nav/astar.h"
#include "nav/bspline.h"
#include "nav/pose2.h"
#include "nav/pure_pursuit.h"
#include "tools/atomic_file.h"
#include "tools/benches.h"
#include "tools/cli.h"

namespace rover::tools {

namespace {

using Clock = std::chrono::steady_clock;

// a cost grid like a conservative-mode costmap: smooth graded cost (0–60) from a few random
// waves, and lethal discs (radius 1–4 cells) over ~8 % of the area; two corners kept clear
nav::GridMap RandomCostGrid(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  nav::GridMap map({0, 0}, 0.1, n, n);
  map.AddLayer("cost", 0.0f);
  auto& cost = map.layer("cost");
  double kx[3], ky[3], ph[3];
  for (int k = 0; k < 3; ++k) {
    kx[k] = (0.02 + 0.1 * u(rng)) * (k + 1);
    ky[k] = (0.02 + 0.1 * u(rng)) * (k + 1);
    ph[k] = 6.28 * u(rng);
  }
  for (int iy = 0; iy < n; ++iy)
    for (int ix = 0; ix < n; ++ix) {
      double s = 0.0;
      for (int k = 0; k < 3; ++k) s += std::sin(kx[k] * ix + ky[k] * iy + ph[k]);
      cost[map.Index(ix, iy)] = static_cast<float>(std::floor(10.0 * (s + 3.0)));
    }
  const int discs = static_cast<int>(0.08 * n * n / (3.14159 * 6.25));
  for (int d = 0; d < discs; ++d) {
    const int cx = static_cast<int>(u(rng) * n), cy = static_cast<int>(u(rng) * n);
    const int r = 1 + static_cast<int>(u(rng) * 4);
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const int x = cx + dx, y = cy + dy;
        if (x < 0 || y < 0 || x >= n || y >= n || dx * dx + dy * dy > r * r) continue;
        // corners clear by more than the inflation, so every row can start and end
        if ((x < 12 && y < 12) || (x >= n - 12 && y >= n - 12)) continue;
        cost[map.Index(x, y)] = nav::kLethalCost;
      }
  }
  return map;
}

struct Timing {
  double median_ms{0};
  double min_ms{0};
};

template <class F>
Timing Time(int repeats, F f) {
  std::vector<double> ms;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = Clock::now();
    f();
    ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
  }
  std::sort(ms.begin(), ms.end());
  return {ms[ms.size() / 2], ms.front()};
}

}  // namespace

int BenchNav(const std::vector<std::string>& args) {
  const ParsedArgs a = ParseArgs(args, {{"--repeats"}, {"--json"}});
  if (a.help()) {
    std::printf(
        "usage: rover bench nav [--repeats N] [--json FILE]\n\n"
        "Times nav's planners and controller on this machine (median of N calls, planner buffers\n"
        "reused as the modes reuse them):\n"
        "  A* corner to corner on random 0.1 m cost grids of 200x200, 400x400 and 2000x2000 cells\n"
        "  (graded cost 0-60, ~8 %% lethal discs), binary and cost-weighted (alpha 3), no "
        "inflation,\n"
        "  a 0.2 m inflation, and 0.2 m plus the modes' 1 m inflation band (weight 2); target\n"
        "  <= 5 ms for 200x200 cost-weighted without inflation;\n"
        "  the efficient mode's B-spline to a waypoint 20 m away; smoothing a 200x200 A* path;\n"
        "  one pure-pursuit step on a 500-point path.\n\n"
        "example:\n  rover bench nav --repeats 20 --json bench-nav.json\n");
    return kExitOk;
  }
  const int repeats = a.GetInt("--repeats", 10);
  if (repeats < 1 || repeats > 10000) throw UsageError("--repeats: must be in [1, 10000]");
  nlohmann::json report;
  report["repeats"] = repeats;
  nlohmann::json astar_rows = nlohmann::json::array();

  std::printf("A* corner to corner (median / min of %d, ms)\n", repeats);
  std::printf("%-10s %-14s %-10s %-7s %10s %10s %11s %10s %9s\n", "grid", "model", "inflate_m",
              "band_m", "median_ms", "min_ms", "expansions", "length_m", "status");
  nav::AStarPlanner planner;
  for (int n : {200, 400, 2000}) {
    const nav::GridMap map = RandomCostGrid(n, 42 + n);
    const int reps = n >= 2000 ? std::max(1, std::min(repeats, 3)) : repeats;
    // inflation 0 and 0.2 m, then 0.2 m with the modes' 1 m inflation band (weight 2)
    struct Inflation {
      double radius_m, band_m;
    };
    for (const auto model : {nav::CostModel::kBinary, nav::CostModel::kCostWeighted})
      for (const Inflation inflation : {Inflation{0.0, 0.0}, {0.2, 0.0}, {0.2, 1.0}}) {
        nav::AStarParams p;
        p.cost_model = model;
        p.cost_weight = 3.0;
        p.inflation_radius_m = inflation.radius_m;
        p.inflation_band_m = inflation.band_m;
        p.inflation_band_weight = inflation.band_m > 0.0 ? 2.0 : 0.0;
        const Eigen::Vector2d s = map.CenterOf({1, 1}), g = map.CenterOf({n - 2, n - 2});
        nav::AStarResult r;
        const Timing t = Time(reps, [&] { r = planner.Plan(map, "cost", s, g, p); });
        const char* model_name = model == nav::CostModel::kBinary ? "binary" : "cost_weighted";
        std::printf("%4dx%-5d %-14s %-10.1f %-7.1f %10.2f %10.2f %11d %10.1f %9s\n", n, n,
                    model_name, inflation.radius_m, inflation.band_m, t.median_ms, t.min_ms,
                    r.expansions, nav::PathLength(r.path_W), nav::ToString(r.status));
        astar_rows.push_back({{"size", n},
                              {"model", model_name},
                              {"inflation_m", inflation.radius_m},
                              {"band_m", inflation.band_m},
                              {"cost", r.cost},
                              {"median_ms", t.median_ms},
                              {"min_ms", t.min_ms},
                              {"repeats", reps},
                              {"expansions", r.expansions},
                              {"length_m", nav::PathLength(r.path_W)},
                              {"status", nav::ToString(r.status)}});
      }
  }
  report["astar"] = astar_rows;

  // the controllers and curves, per call
  std::printf("\nper call (median of %d)\n", repeats);
  nav::CurvePathParams cp;
  cp.min_turn_radius_m = 3.3;
  const Timing curve = Time(repeats * 10, [&] {
    const auto c = nav::CurvePathToWaypoint(nav::MakePose2(0, 0, 0.3), {15, -12}, cp);
    if (c.path_W.empty()) std::abort();
  });
  const nav::GridMap small = RandomCostGrid(200, 242);
  nav::AStarParams sp;
  sp.inflation_radius_m = 0.3;
  const nav::AStarResult sr =
      planner.Plan(small, "cost", small.CenterOf({1, 1}), small.CenterOf({198, 198}), sp);
  const std::vector<float> factors = planner.factors();
  nav::SmoothedPath smoothed;
  const Timing smooth =
      Time(repeats, [&] { smoothed = nav::SmoothPathInFreeSpace(sr.path_W, small, factors, {}); });
  nav::Path2 path;
  for (int i = 0; i < 500; ++i) path.push_back({0.1 * i, 2.0 * std::sin(0.01 * i)});
  nav::PurePursuitState state;
  const Timing pursuit = Time(repeats * 100, [&] {
    state = {};
    const auto o = nav::PurePursuitStep(nav::MakePose2(20, 0.5, 0.1), path, 2.0, 2.0, {}, &state);
    if (o.lookahead_m <= 0) std::abort();
  });
  std::printf("  %-44s %9.1f us\n", "efficient B-spline to a waypoint 19 m away",
              curve.median_ms * 1e3);
  std::printf("  %-44s %9.1f us  (%s, %zu points)\n", "smooth a 200x200 A* path in free space",
              smooth.median_ms * 1e3, smoothed.smoothed ? "smoothed" : "kept raw",
              smoothed.path_W.size());
  std::printf("  %-44s %9.2f us\n", "pure-pursuit step, 500-point path", pursuit.median_ms * 1e3);
  report["bspline_curve_us"] = curve.median_ms * 1e3;
  report["smooth_path_us"] = smooth.median_ms * 1e3;
  report["pure_pursuit_step_us"] = pursuit.median_ms * 1e3;
  if (const auto p = a.Get("--json")) WriteFileAtomic(*p, report.dump(2) + "\n");
  return kExitOk;
}

}  // namespace rover::tools
