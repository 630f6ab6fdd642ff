#pragma once
/// Uniform cubic B-splines for paths: the efficient mode's smooth path from the rover pose to the
/// waypoint, and smoothing of A* paths without leaving free space.
///
/// The spline interpolates its first and last control points: the control polygon P0…Pn is
/// padded with the reflections 2·P0 − P1 and 2·Pn − Pn−1, so the curve starts at P0 tangent to
/// P0→P1 with zero curvature and ends likewise at Pn. Segment i (parameter t ∈ [0, 1]) blends
/// padded points i…i+3 with the uniform cubic basis; the curve is C² everywhere (de Boor,
/// "A Practical Guide to Splines", 1978) and each segment lies in the convex hull of its four
/// control points.
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "nav/grid_map.h"
#include "nav/path.h"
#include "nav/straddle.h"

namespace rover::nav {

class CubicBSpline {
 public:
  /// @pre control_points.size() >= 2 (demanded).
  explicit CubicBSpline(const std::vector<Eigen::Vector2d>& control_points);

  int num_segments() const { return static_cast<int>(padded_.size()) - 3; }
  const std::vector<Eigen::Vector2d>& control_points() const { return control_; }

  /// Position (derivative 0) or its 1st–3rd derivative with respect to t on one segment.
  /// @pre 0 <= segment < num_segments(), 0 <= derivative <= 3 (demanded).
  Eigen::Vector2d Evaluate(int segment, double t, int derivative = 0) const;
  /// Position at the global parameter u ∈ [0, num_segments()] (clamped).
  Eigen::Vector2d At(double u) const;
  /// Signed curvature (1/m, positive turning left) on one segment; 0 where the speed vanishes.
  double Curvature(int segment, double t) const;
  /// Largest |curvature| over `samples_per_segment` + 1 samples of every segment.
  double MaxCurvature(int samples_per_segment = 20) const;
  /// Points along the curve no more than about `max_step_m` apart, ends included.
  /// @pre max_step_m > 0.
  Path2 Sample(double max_step_m) const;

 private:
  std::vector<Eigen::Vector2d> control_;
  std::vector<Eigen::Vector2d> padded_;
};

/// Tuning for the efficient mode's path. Lengths in metres.
struct CurvePathParams {
  double min_turn_radius_m{2.0};  ///< the rover's minimum turn radius, 0..100 m (0 = no bound)
  double control_spacing_m{0.5};  ///< control points along the turn-then-straight guide, 0.05..10
  double sample_step_m{0.1};      ///< spacing of the output path points, 0.01..5

  template <class A>
  void Serialize(A* a) {
    a->Visit("min_turn_radius_m", &min_turn_radius_m);
    a->Visit("control_spacing_m", &control_spacing_m);
    a->Visit("sample_step_m", &sample_step_m);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

struct CurvePath {
  Path2 path_W;                            ///< from the rover position to the waypoint
  std::vector<Eigen::Vector2d> control_W;  ///< the spline's control polygon
  double max_curvature_per_m{0.0};         ///< sampled maximum |curvature| of the spline
  double turn_radius_m{0.0};               ///< radius of the guide arc that met the bound
};

/// A smooth path from the rover pose to `waypoint_W`: the shortest "turn, then straight" guide
/// (a Dubins CS curve) with a radius just above min_turn_radius_m is sampled into control points
/// and B-splined; the radius grows until the spline's sampled curvature is ≤ 1/min_turn_radius_m.
/// The path leaves along the rover's heading. @pre params valid.
CurvePath CurvePathToWaypoint(const Eigen::Isometry2d& X_WR, const Eigen::Vector2d& waypoint_W,
                              const CurvePathParams& params);

/// Tuning for SmoothPathInFreeSpace(). Lengths in metres.
struct SmoothingParams {
  double control_spacing_m{1.5};  ///< first spacing of control points along the path, 0.05..20
  double max_deviation_m{0.3};    ///< largest distance of the smooth path from the input, 0..5
  double sample_step_m{0.05};     ///< spacing of the output points, 0.01..5

  template <class A>
  void Serialize(A* a) {
    a->Visit("control_spacing_m", &control_spacing_m);
    a->Visit("max_deviation_m", &max_deviation_m);
    a->Visit("sample_step_m", &sample_step_m);
  }
  void Validate() const;
};

struct SmoothedPath {
  Path2 path_W;                     ///< the smooth path, or the input when no spline stayed free
  bool smoothed{false};             ///< false: path_W is the input polyline
  double max_curvature_per_m{0.0};  ///< of the spline (0 when not smoothed)
};

/// Smooths a polyline (an A* path) with a B-spline whose every sample lies on a passable cell
/// (factors[i] >= 0, as AStarPlanner::factors(); geometry from `map`) no costlier than the
/// costliest cell the input crosses, and within max_deviation_m of the input. The control spacing
/// halves until both hold; below one cell the input itself is returned (smoothed = false).
/// With straddle masks (AStarPlanner::straddle_masks(), non-empty), each sample's wheel tracks
/// along the spline's direction there must be clear too. With `exact_tracks`, that test is
/// TracksClearAt on `layer` at the spline's exact heading (every 0.1 m) instead of the masks'
/// 22.5° bins: a spline runs at any heading, and a wheel 1.9 m out moves 0.37 m across a bin,
/// so a binned check passes splines whose wheels the motion check then finds on a rock.
SmoothedPath SmoothPathInFreeSpace(const Path2& path_W, const GridMap& map,
                                   const std::vector<float>& factors, const SmoothingParams& params,
                                   const std::vector<std::uint8_t>* straddle_masks = nullptr,
                                   const StraddleParams* exact_tracks = nullptr,
                                   const std::string& layer = "cost");

}  // namespace rover::nav
