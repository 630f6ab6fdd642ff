#pragma once
/// Scan-to-map registration: the pose fix a rover takes from its own terrain map between drives,
/// in the place of MER/MSL visual odometry. A new depth scan, placed in the world with the pose
/// the odometry believes, is matched against the elevation map the earlier scans built; the
/// horizontal shift, height shift and heading change that best lay it onto the map's surface is
/// the odometry's error since those scans, and the pose estimate is corrected by it before the
/// scan is fused (so the map and the pose stay consistent, and rocks mapped earlier stay where
/// the rover now believes they are).
///
/// The match is a 2.5D point-to-surface least-squares problem in the six degrees of freedom
/// θ = (t, ω): a point p moves to p' = R(ω)(p − c) + c + t about the pivot c (R(ω) the rotation
/// by |ω| about ω), and its residual is p'_z − h(p'_xy), h the map's height interpolated
/// bilinearly; with n = (−∂h/∂x, −∂h/∂y, 1) its Jacobian is (n, q × n), q = p' − c − t, the
/// point-to-plane form. Roll and pitch are in it because the IMU's attitude is off by a few
/// tenths of a degree on rough ground, which tilts a 10 m scan by centimetres: a heading-and-
/// translation-only match would turn that tilt into a heading error. Gauss–Newton, Huber weights;
/// points the map does not know well (no data, variance above max_variance_m2) or that lie far
/// off its surface (a rock seen for the first time, the far side of an occlusion) are not used.
/// The odometry's own uncertainty since the last fix enters as a Gaussian prior on θ, so a
/// direction the terrain does not constrain (x and y on a flat plane, the heading in a straight
/// furrow) keeps the odometry's value instead of drifting with the noise: the result is the MAP
/// estimate, the same update an EKF would make with the registration as its measurement.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "perception/elevation_map.h"

namespace rover::perception {

struct ScanRegistrationParams {
  bool enabled{true};  ///< the closed loop takes pose fixes (conservative: depth scans)
  bool lidar{true};    ///< the safe mode's lidar scans too
  /// Both sensors' scans register against one map that each fuses into, so that a fix matches
  /// the latest ground wherever it was seen from. false: each against a map of its own (the
  /// depth camera's is the conservative mode's, the lidar's one kept for the fixes alone); a
  /// mode switched to then matches ground its sensor saw before the other mode drove on,
  /// and its first fix pulls the estimate back toward that older frame, away from the cells the
  /// other mode has just mapped around the rover (mixed multi seed 5: 8 cm, at a rock's edge).
  bool shared_map{true};
  int max_points{3000};       ///< the scan is thinned evenly to at most this many, 50..1000000
  int max_iterations{10};     ///< Gauss–Newton iterations, 1..100
  double max_variance_m2{4e-4};  ///< only map cells known at least this well match, (0, 1] m²
  double inlier_m{0.08};      ///< points farther off the surface than this do not match, (0, 2] m
  /// A point whose four surrounding cells span more height than the ground's own rise across
  /// them by more than this lies on an edge (a rock's side, a step): its height depends on where
  /// the sensor saw the edge from, so it does not match, (0, 10] m. The rise comes from the
  /// gradient over the 4 × 4 cells around the patch, which an edge inside the patch barely
  /// tilts. The raw span holds the rise too, 0.06 m over a 0.1 m patch on a 23° slope falling
  /// diagonally: a raw-span test left a rover climbing such a slope without a point to match,
  /// just where its wheels slip (challenging conservative seed 3, Gale multi seed 8).
  double max_step_m{0.05};
  /// A point on a patch steeper than this lies on a rock's side, (0, 90) degrees: the steepest
  /// ground the rover drives (RoverLimits::max_slope_deg). `rover bench pose --seeds 3`, drift
  /// with the fixes per 100 m, rocky / challenging / Gale: the 0.05 m span test 0.51 / 0.11 /
  /// 0.31 m; twist and 25° 0.26 / 0.10 / 0.18 m; 30° 0.17 / 0.16 / 0.14 m; 35° 0.10 / 0.26 /
  /// 0.13 m.
  double max_slope_deg{25.0};
  double huber_m{0.015};      ///< residuals beyond this weigh as |r| (Huber), (0, 1] m
  /// σ of one matched point's height residual (sensor noise, interpolation, the correlation of
  /// neighbouring points), added to its cell's variance: weighs the scan against the prior,
  /// (0, 1] m
  double point_sigma_m{0.02};
  int min_points{200};        ///< fewer matching points: no fix, 3..1000000
  double max_correction_m{0.5};  ///< a larger horizontal correction is refused, (0, 100] m
  double max_rms_m{0.04};  ///< a fix whose matched points sit farther off is refused, (0, 1] m
  /// The prior: σ of the odometry's horizontal error since the last fix, σ_min + frac × distance
  /// + per_rad × heading change.
  double odometry_sigma_min_m{0.005};  ///< (0, 10] m
  double odometry_sigma_frac{0.03};    ///< per metre driven since the last fix, [0, 1]
  /// per radian turned since the last fix, [0, 10] m: a skid-steered rover slides sideways as it
  /// turns, which its encoders do not see (mixed multi seed 1: 4-5 cm in a 0.45 rad turn on the
  /// spot among rocks, where the 5 mm floor of the prior held the fixes back). Off by default:
  /// 0.05 left more error on `rover bench pose` (challenging, depth: 0.20 against 0.09 m per
  /// 100 m; 0.02: 0.15; lidar rocky 0.13 against 0.10), and on mixed conservative seed 3 the
  /// heading drifted 0.7° in the rock field and the rover ended 5 m off the goal; mixed multi
  /// went 4/5 against 3/5 (no hazard either way), which five chaotic runs cannot tell apart.
  double odometry_sigma_per_rad_m{0.0};
  /// (0, 1] rad: the gyro drifts < 0.1° per 100 m, so the heading is held close (`rover bench
  /// pose`: 0.003 let the scans' own misfit turn the heading by 0.4–1.1° over 80 m)
  double yaw_sigma_rad{3e-4};
  double tilt_sigma_rad{0.01};  ///< roll and pitch, (0, 1] rad (the IMU's tilt is off ≤ 1°)
  double z_sigma_m{0.1};               ///< (0, 100] m

  template <class A>
  void Serialize(A* a) {
    a->Visit("enabled", &enabled);
    a->Visit("lidar", &lidar);
    a->Visit("shared_map", &shared_map);
    a->Visit("max_points", &max_points);
    a->Visit("max_iterations", &max_iterations);
    a->Visit("max_variance_m2", &max_variance_m2);
    a->Visit("inlier_m", &inlier_m);
    a->Visit("max_step_m", &max_step_m);
    a->Visit("max_slope_deg", &max_slope_deg);
    a->Visit("huber_m", &huber_m);
    a->Visit("point_sigma_m", &point_sigma_m);
    a->Visit("min_points", &min_points);
    a->Visit("max_correction_m", &max_correction_m);
    a->Visit("max_rms_m", &max_rms_m);
    a->Visit("odometry_sigma_min_m", &odometry_sigma_min_m);
    a->Visit("odometry_sigma_frac", &odometry_sigma_frac);
    a->Visit("odometry_sigma_per_rad_m", &odometry_sigma_per_rad_m);
    a->Visit("yaw_sigma_rad", &yaw_sigma_rad);
    a->Visit("tilt_sigma_rad", &tilt_sigma_rad);
    a->Visit("z_sigma_m", &z_sigma_m);
  }
  void Validate() const;  ///< throws std::invalid_argument naming the field
};

/// The correction θ = (t, ω) about a pivot, as a world-frame transform.
struct PoseCorrection {
  Eigen::Vector3d translation_m{0, 0, 0};
  Eigen::Vector3d rotation_rad{0, 0, 0};  ///< axis × angle; z is the heading change
  Eigen::Vector3d pivot_W{0, 0, 0};
  /// T with p' = T p: the rotation about the pivot, then the translation. A pose is corrected
  /// as T * X_WR.
  Eigen::Isometry3d Transform() const;
};

struct ScanRegistration {
  bool accepted{false};
  std::string reason;  ///< why it was refused ("" when accepted)
  PoseCorrection correction;
  /// Posterior information (inverse covariance) of θ = (t, ω), prior included.
  Eigen::Matrix<double, 6, 6> information{Eigen::Matrix<double, 6, 6>::Zero()};
  /// The odometry prior's information alone (diagonal).
  Eigen::Matrix<double, 6, 6> prior_information{Eigen::Matrix<double, 6, 6>::Zero()};
  int points_used{0};       ///< matched points at the last iteration
  int iterations{0};
  double rms_before_m{0.0};  ///< weighted residual RMS of the matched points at θ = 0
  double rms_after_m{0.0};
};

/// Registers world-frame points (placed with the believed pose) against the map, about pivot_W
/// (the rover's believed position), with the odometry prior for `driven_since_fix_m` metres.
/// Never throws on data: an empty map or scan is a refusal with a reason.
ScanRegistration RegisterScan(const ElevationMap& map, const std::vector<Eigen::Vector3f>& points_W,
                              const Eigen::Vector3d& pivot_W, double driven_since_fix_m,
                              const ScanRegistrationParams& params,
                              double turned_since_fix_rad = 0.0);

/// The same for a sensor-frame cloud taken from the believed sensor pose X_WL; the points the
/// map would not fuse (closer than its min_range_m, farther than its max_range_m) are left out.
ScanRegistration RegisterCloud(const ElevationMap& map, const std::vector<Eigen::Vector3f>& points_L,
                               const Eigen::Isometry3d& X_WL, const Eigen::Vector3d& pivot_W,
                               double driven_since_fix_m, const ScanRegistrationParams& params,
                               double turned_since_fix_rad = 0.0);

}  // namespace rover::perception
