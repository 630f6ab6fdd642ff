#include "sim/render/convex_hull.h"

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <utility>

namespace rover::sim {

namespace {

struct Face {
  std::array<int, 3> v;
  Eigen::Vector3d normal;  // unit, outward
  double offset;           // normal · p for points p on the face
  bool alive{true};
};

Face MakeFace(const std::vector<Eigen::Vector3d>& p, int a, int b, int c) {
  Face f{{a, b, c}, Eigen::Vector3d::Zero(), 0.0};
  const Eigen::Vector3d n = (p[b] - p[a]).cross(p[c] - p[a]);
  f.normal = n.norm() > 0 ? Eigen::Vector3d(n.normalized()) : Eigen::Vector3d::Zero();
  f.offset = f.normal.dot(p[a]);
  return f;
}

}  // namespace

std::vector<std::array<int, 3>> ConvexHullTriangles(const std::vector<Eigen::Vector3d>& points,
                                                    double tolerance_m) {
  const int n = static_cast<int>(points.size());
  if (n < 4) return {};
  // scale-aware tolerance: the extent of the cloud sets what "on the plane" means
  Eigen::Vector3d lo = points[0], hi = points[0];
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double eps = std::max(tolerance_m, 1e-12 * (hi - lo).norm());

  // initial tetrahedron: two far-apart points, the farthest from their line, the farthest from
  // their plane
  int i0 = 0, i1 = -1;
  for (int i = 1; i < n; ++i)
    if (points[i].x() < points[i0].x()) i0 = i;
  double best = 0;
  for (int i = 0; i < n; ++i) {
    const double d = (points[i] - points[i0]).squaredNorm();
    if (d > best) best = d, i1 = i;
  }
  if (i1 < 0 || best <= eps * eps) return {};
  int i2 = -1;
  best = 0;
  const Eigen::Vector3d axis = (points[i1] - points[i0]).normalized();
  for (int i = 0; i < n; ++i) {
    const double d = (points[i] - points[i0]).cross(axis).norm();
    if (d > best) best = d, i2 = i;
  }
  if (i2 < 0 || best <= eps) return {};
  int i3 = -1;
  best = 0;
  const Eigen::Vector3d plane_n =
      (points[i1] - points[i0]).cross(points[i2] - points[i0]).normalized();
  for (int i = 0; i < n; ++i) {
    const double d = std::abs(plane_n.dot(points[i] - points[i0]));
    if (d > best) best = d, i3 = i;
  }
  if (i3 < 0 || best <= eps) return {};

  std::vector<Face> faces;
  const bool flip = plane_n.dot(points[i3] - points[i0]) > 0;  // i3 above (i0,i1,i2)
  auto add = [&](int a, int b, int c) { faces.push_back(MakeFace(points, a, b, c)); };
  if (flip) {
    add(i0, i2, i1), add(i0, i1, i3), add(i1, i2, i3), add(i2, i0, i3);
  } else {
    add(i0, i1, i2), add(i0, i3, i1), add(i1, i3, i2), add(i2, i3, i0);
  }

  // add the remaining points one by one: remove the faces they see, close the hole with a cone
  for (int p = 0; p < n; ++p) {
    if (p == i0 || p == i1 || p == i2 || p == i3) continue;
    std::vector<int> visible;
    for (int f = 0; f < static_cast<int>(faces.size()); ++f)
      if (faces[f].alive && faces[f].normal.dot(points[p]) - faces[f].offset > eps)
        visible.push_back(f);
    if (visible.empty()) continue;  // inside or on the hull
    // horizon: directed edges of visible faces whose reverse edge is not on a visible face
    std::map<std::pair<int, int>, int> edges;
    for (int f : visible) {
      faces[f].alive = false;
      for (int e = 0; e < 3; ++e) ++edges[{faces[f].v[e], faces[f].v[(e + 1) % 3]}];
    }
    for (const auto& [edge, count] : edges) {
      if (edges.count({edge.second, edge.first})) continue;
      add(edge.first, edge.second, p);
    }
  }

  std::vector<std::array<int, 3>> out;
  for (const auto& f : faces)
    if (f.alive) out.push_back(f.v);
  return out;
}

}  // namespace rover::sim
