#pragma once
/// Rock size–frequency, shapes and placement.
///
/// Size law: Golombek & Rapp (1997), "Size-frequency distributions of rocks on Mars and Earth
/// analog sites": the cumulative fractional area covered by rocks of diameter ≥ D is
/// F_k(D) = k·exp(−q(k)·D), q(k) = 1.79 + 0.152/k. Differentiating, the number density per unit
/// diameter is n(D) = (4kq/π)·exp(−qD)/D², which is what RockSizeSampler draws from.
#include <Eigen/Core>
#include <functional>
#include <random>
#include <vector>

#include "sim/terrain/scene_spec.h"
#include "sim/terrain/terrain_model.h"

namespace rover::sim {

/// q(k) of the Golombek–Rapp law. @pre k > 0.
double GolombekRappQ(double k);

/// Cumulative fractional area F_k(D) = k·exp(−q(k)·D).
double GolombekRappCumulativeArea(double k, double diameter_m);

/// Draws diameters from n(D) ∝ exp(−qD)/D² on [min_d, max_d] by inverting a tabulated CDF.
class RockSizeSampler {
 public:
  /// @pre 0 < min_d <= max_d, k > 0 (demanded).
  RockSizeSampler(double k, double min_d, double max_d);
  double Sample(std::mt19937_64& rng) const;
  /// Fraction of drawn rocks with diameter ≥ d (the model's, for tests).
  double FractionAtLeast(double d) const;

 private:
  double min_d_, max_d_;
  std::vector<double> cdf_;  // on a uniform grid of diameters
};

/// A rock's shape in its own frame: a ground ring (the footprint, mean diameter `diameter_m`),
/// rings above it narrowing to a rounded top at the visible height, and a buried part below.
/// Irregularity perturbs the outline with low harmonics and jitters each vertex. Rocks under
/// 0.5 m get a 13-vertex hull, larger ones 27. Vertices are rounded to 1 mm so that a rock read
/// back from rocks.json (integer millimetres) is the same rock.
Rock MakeRockShape(double diameter_m, const RockSpec& spec, std::mt19937_64& rng);

/// Placement of rocks in one region until their footprints cover `target_area_m2`.
struct RockPlacementRequest {
  Eigen::Vector2d min_m{0, 0};  ///< sampling rectangle
  Eigen::Vector2d max_m{0, 0};
  double target_area_m2{0.0};
  /// True where a rock of bounding radius r may sit at p (in the region, away from start, goal
  /// and negative hazards). Overlap with other rocks is checked by PlaceRocks itself.
  std::function<bool(const Eigen::Vector2d& p, double radius_m)> allowed;
};

/// Places rocks without overlap (bounding circles + spec.min_gap_m) against `existing` and each
/// other; returns the new rocks with center_W.z = 0 (the generator drapes them on the ground),
/// ids not yet assigned. Gives up on a rock after 40 rejected positions, and on the region after
/// 2000 consecutive failures (a region too full for the requested coverage).
std::vector<Rock> PlaceRocks(const RockSpec& spec, const RockPlacementRequest& request,
                             const std::vector<Rock>& existing, std::mt19937_64& rng);

/// Radius of the circle about the rock's centre that holds its footprint.
double FootprintRadius(const Rock& rock);

/// True if the world point p (x, y) lies inside the rock's footprint polygon.
bool FootprintContains(const Rock& rock, const Eigen::Vector2d& p_m);

}  // namespace rover::sim
