#pragma once
/// Triangulated 3D convex hull of a point set (incremental construction, as in O'Rourke,
/// "Computational Geometry in C", ch. 4). Rocks come as hull vertices only; the camera needs
/// their faces. O(n²), meant for the tens of vertices of a rock.
#include <Eigen/Core>
#include <array>
#include <vector>

namespace rover::sim {

/// Triangles of the hull as indices into `points`, counter-clockwise seen from outside (the
/// right-hand normal points out). Points inside the hull are not used.
/// Empty when the points span no volume (fewer than 4 points, or all within `tolerance_m` of a
/// plane).
std::vector<std::array<int, 3>> ConvexHullTriangles(const std::vector<Eigen::Vector3d>& points,
                                                    double tolerance_m = 1e-9);

}  // namespace rover::sim
