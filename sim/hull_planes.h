#pragma once
/// Face planes of a convex hull, for exact ray–polytope clipping (sim::World's ray caster) and
/// for shrinking a hull by Bullet's collision margin.
///
/// Why not btGeometryUtil::getPlaneEquationsFromVertices: it tries every vertex triple in
/// single precision and accepts a plane when the other vertices lie within 1 cm behind it; on
/// small rocks (0.1–0.4 m, rings of coplanar vertices) it drops faces, the polytope of its
/// planes is then unbounded, and rays "hit" 1 m above a 0.2 m rock (seen: 3 % of a depth
/// image on the rocky scene). Here the hull comes from btConvexHullComputer (exact integer
/// arithmetic; coplanar points make one face) and each face's plane is fitted in double.
#include <Eigen/Core>
#include <vector>

namespace rover::sim {

/// Outward planes (n, d), |n| = 1, with n·p + d ≤ 0 for every point p inside the hull of
/// `points`. Empty when the points span no volume (fewer than 4, or all coplanar).
std::vector<Eigen::Vector4d> ConvexHullPlanes(const std::vector<Eigen::Vector3d>& points);

}  // namespace rover::sim
