#pragma once
/// Straddling: a rock taller than the wheels can climb but lower than the belly may pass between
/// the wheel tracks, as MSL and M2020 drive over rocks their rocker-bogie cannot climb. Such
/// cells (cost in [StraddleParams::obstacle_cost, lethal), the obstacle grid's "step" level)
/// are passable for the rover's centre but must stay out of both wheel tracks, which depends on
/// the heading. A disc inflation by the half-width would block them from every side and close
/// the corridors of a rock field.
///
/// StraddleMasks() gives, per cell, one bit per heading bin (kStraddleHeadings bins of 22.5° over
/// [0°, 180°): a heading and its reverse share the tracks) set when the tracks of a rover centred
/// on that cell with that heading cover such a cell, or a lethal one: the disc inflation by the
/// half-width keeps lethal cells from the centre's side, but the wheels at the corners of a
/// 3.3 m × 3.2 m rover reach 1.9 m out, beyond it (only the edge cells of a lethal region enter:
/// a track in one crosses its edge). The tracks: two strips wheel_width_m wide
/// (plus margin_m on each side) centred track_m / 2 left and right of the centre line, length_m
/// long (the wheels sweep the whole length as the rover drives); a cell covers a strip when its
/// square, projected on the heading's axes, overlaps it.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "nav/grid_map.h"

namespace rover::nav {

inline constexpr int kStraddleHeadings = 8;

struct StraddleParams {
  /// 0 = off; else cells with cost in [obstacle_cost, lethal_cost) block the wheel tracks only,
  /// 0..100.
  double obstacle_cost{0.0};
  double track_m{2.8};        ///< distance between the wheel tracks' centres, (0, 50] m
  double wheel_width_m{0.4};  ///< width of one track, (0, 10] m
  double length_m{3.3};       ///< length of the tracks along the heading, (0, 50] m
  double margin_m{0.1};       ///< clearance kept between a wheel and such a cell, [0, 5] m

  template <class A>
  void Serialize(A* a) {
    a->Visit("obstacle_cost", &obstacle_cost);
    a->Visit("track_m", &track_m);
    a->Visit("wheel_width_m", &wheel_width_m);
    a->Visit("length_m", &length_m);
    a->Visit("margin_m", &margin_m);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
  bool enabled() const { return obstacle_cost > 0.0; }
};

/// The heading bin (0..kStraddleHeadings−1) of a direction; 0 for a zero vector.
int StraddleHeadingBin(double dx, double dy);

/// Per-cell heading masks (see above) for `layer` of `map`; all zero when !params.enabled().
/// Unknown cells (< 0) are not obstacles here (the planner's unknown policy decides on them).
std::vector<std::uint8_t> StraddleMasks(const GridMap& map, const std::string& layer,
                                        double lethal_cost, const StraddleParams& params);

/// True when the tracks of a rover at p_W heading along (dx, dy) are clear on `masks` (off-map
/// points are clear: the planner's map decides there).
bool TracksClear(const GridMap& map, const std::vector<std::uint8_t>& masks,
                 const Eigen::Vector2d& p_W, double dx, double dy);

/// The same test at an exact pose (any heading, no bins), straight on the cost layer: true when
/// no cell of `layer` with cost >= params.obstacle_cost (lethal ones included) overlaps either
/// track of a rover at X_WR. Cells off the map and unknown cells are clear. Costs about 400 cell
/// reads for the default rover at 0.1 m; for checking a few poses, not a whole map.
/// `blocking_W`, when given, receives the centre of the first cell found under a track. With
/// `unknown_exempt_W`, unknown cells block too, except those under the rover at that pose
/// (where it stands: its own footprint is the sensors' blind spot). Cells whose index is in
/// `exempt_cells` (ascending) do not block.
bool TracksClearAt(const GridMap& map, const std::string& layer, const StraddleParams& params,
                   const Eigen::Isometry2d& X_WR, Eigen::Vector2d* blocking_W = nullptr,
                   const Eigen::Isometry2d* unknown_exempt_W = nullptr,
                   const std::vector<int>* exempt_cells = nullptr);

/// The indices (ascending, each once) of the cells of `layer` with cost >= obstacle_cost under
/// either track at X_WR; empty when !params.enabled().
std::vector<int> TrackObstacleCells(const GridMap& map, const std::string& layer,
                                    const StraddleParams& params, const Eigen::Isometry2d& X_WR);

}  // namespace rover::nav
