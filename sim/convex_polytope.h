#pragma once
/// ConvexPolytope: a rock's hull as vertices, edges and face triangles (exact, no margin), for
/// the wheels' swept-sphere contact in sim::World. Built once per rock from its hull points by
/// btConvexHullComputer (its faces fanned into triangles; a face that rounding left not quite
/// planar may come split, which changes nothing), its vertices snapped back to the input points
/// (the computer returns them rounded by up to ~5e-5 m), with the face planes of
/// sim/hull_planes.h for a quick rejection.
///
/// Sweep() gives a SphereSweep the polytope's features (each edge and vertex once): the first
/// contact is then the exact one of the sphere with the solid's surface. It replaced a GJK
/// conservative-advancement cast (Bullet's btContinuousConvexCollision, which also rounds the
/// hull's edges by its collision margin) that took 63 % of the physics in the closed loop; the
/// physics there then ran 2.6× faster (`rover bench loop`).
#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "sim/sphere_sweep.h"

namespace rover::sim {

struct ConvexPolytope {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::array<int, 2>> edges;      ///< each hull edge once (vertex indices)
  std::vector<std::array<int, 3>> triangles;  ///< the faces, fanned (vertex indices)
  std::vector<Eigen::Vector4d> planes;        ///< outward n·p + d ≤ 0 inside, |n| = 1

  /// The hull of `points`; empty (no vertices) when they span no volume.
  static ConvexPolytope FromPoints(const std::vector<Eigen::Vector3d>& points);

  bool empty() const { return planes.empty(); }

  /// Clips the line o + t d to the solid pushed out by `offset_m` along every face normal:
  /// narrows [*t0, *t1] to where it lies inside every plane and returns false when nothing is
  /// left. `entry_plane`, when given, receives the index of the plane the line enters by last
  /// (unchanged when *t0 is not raised).
  bool Clip(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double offset_m, double* t0,
            double* t1, int* entry_plane = nullptr) const {
    for (std::size_t k = 0; k < planes.size(); ++k) {
      const Eigen::Vector4d& pl = planes[k];
      const double denom = pl.x() * d.x() + pl.y() * d.y() + pl.z() * d.z();
      const double dist = pl.x() * o.x() + pl.y() * o.y() + pl.z() * o.z() + pl.w() - offset_m;
      if (std::abs(denom) < 1e-15) {
        if (dist > 0.0) return false;  // parallel, outside
        continue;
      }
      const double t = -dist / denom;
      if (denom < 0.0) {
        if (t > *t0) {
          *t0 = t;
          if (entry_plane) *entry_plane = static_cast<int>(k);
        }
      } else {
        *t1 = std::min(*t1, t);
      }
      if (*t0 > *t1) return false;
    }
    return true;
  }

  /// Tests the swept sphere against the surface: no feature is tested when the sweep's segment
  /// stays outside the faces' planes pushed out by the radius (then no contact is possible).
  void Sweep(SphereSweep* sweep, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
             double radius_m) const;
};

}  // namespace rover::sim
