#include "sim/hull_planes.h"

#include <LinearMath/btConvexHullComputer.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace rover::sim {

std::vector<Eigen::Vector4d> ConvexHullPlanes(const std::vector<Eigen::Vector3d>& points) {
  std::vector<Eigen::Vector4d> planes;
  if (points.size() < 4) return planes;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  double radius = 0.0;
  std::vector<double> coords;
  coords.reserve(3 * points.size());
  for (const auto& p : points) {
    radius = std::max(radius, (p - mean).norm());
    for (int a = 0; a < 3; ++a) coords.push_back(p[a] - mean[a]);
  }
  if (radius <= 0.0) return planes;
  btConvexHullComputer hull;
  hull.compute(coords.data(), 3 * static_cast<int>(sizeof(double)), static_cast<int>(points.size()),
               0.0, 0.0);
  const double tol = 1e-9 * radius;
  for (int f = 0; f < hull.faces.size(); ++f) {
    // the face's vertex loop
    std::vector<Eigen::Vector3d> loop;
    const btConvexHullComputer::Edge* first = &hull.edges[hull.faces[f]];
    const btConvexHullComputer::Edge* e = first;
    do {
      const btVector3& v = hull.vertices[e->getSourceVertex()];
      loop.emplace_back(v.x(), v.y(), v.z());
      e = e->getNextEdgeOfFace();
    } while (e != first && loop.size() <= points.size());
    if (loop.size() < 3) continue;
    // Newell's normal of the loop (robust for any planar polygon), oriented away from the mean
    Eigen::Vector3d n = Eigen::Vector3d::Zero(), c = Eigen::Vector3d::Zero();
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const Eigen::Vector3d& a = loop[i];
      const Eigen::Vector3d& b = loop[(i + 1) % loop.size()];
      n += Eigen::Vector3d((a.y() - b.y()) * (a.z() + b.z()), (a.z() - b.z()) * (a.x() + b.x()),
                           (a.x() - b.x()) * (a.y() + b.y()));
      c += a;
    }
    c /= static_cast<double>(loop.size());
    if (n.norm() < tol) continue;
    n.normalize();
    if (n.dot(-c) > 0.0) n = -n;  // the mean (origin here) lies behind every face
    // the plane through the outermost input point along n: every point is inside, exactly
    double d = -n.dot(c);
    for (int i = 0; i < static_cast<int>(points.size()); ++i) {
      const Eigen::Vector3d q(coords[3 * i], coords[3 * i + 1], coords[3 * i + 2]);
      d = std::min(d, -n.dot(q));
    }
    planes.emplace_back(n.x(), n.y(), n.z(), d - n.dot(mean));  // back to the input frame
  }
  // a flat set gives a two-sided polygon, not a solid: no polytope
  if (planes.size() < 4) planes.clear();
  return planes;
}

}  // namespace rover::sim
