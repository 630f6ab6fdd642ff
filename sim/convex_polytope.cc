#include "sim/convex_polytope.h"

#include <LinearMath/btConvexHullComputer.h>

#include <algorithm>
#include <limits>

#include "sim/hull_planes.h"

namespace rover::sim {

ConvexPolytope ConvexPolytope::FromPoints(const std::vector<Eigen::Vector3d>& points) {
  ConvexPolytope out;
  out.planes = ConvexHullPlanes(points);
  if (out.planes.empty()) return out;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  std::vector<double> coords;
  coords.reserve(3 * points.size());
  for (const auto& p : points)
    for (int a = 0; a < 3; ++a) coords.push_back(p[a] - mean[a]);
  btConvexHullComputer hull;
  hull.compute(coords.data(), 3 * static_cast<int>(sizeof(double)), static_cast<int>(points.size()),
               0.0, 0.0);
  // the hull's vertices come back rounded (it works on a scaled integer grid, in float): each is
  // one of the input points, so take the nearest
  for (int i = 0; i < hull.vertices.size(); ++i) {
    const btVector3& v = hull.vertices[i];
    const Eigen::Vector3d q = mean + Eigen::Vector3d(v.x(), v.y(), v.z());
    const Eigen::Vector3d* best = &points.front();
    for (const auto& p : points)
      if ((p - q).squaredNorm() < (*best - q).squaredNorm()) best = &p;
    out.vertices.push_back(*best);
  }
  // every edge appears once per direction: keep the one from the lower vertex
  for (int i = 0; i < hull.edges.size(); ++i) {
    const btConvexHullComputer::Edge& e = hull.edges[i];
    const int a = e.getSourceVertex(), b = e.getTargetVertex();
    if (a < b) out.edges.push_back({a, b});
  }
  for (int f = 0; f < hull.faces.size(); ++f) {
    std::vector<int> loop;
    const btConvexHullComputer::Edge* first = &hull.edges[hull.faces[f]];
    const btConvexHullComputer::Edge* e = first;
    do {
      loop.push_back(e->getSourceVertex());
      e = e->getNextEdgeOfFace();
    } while (e != first && loop.size() <= points.size());
    for (std::size_t k = 1; k + 1 < loop.size(); ++k)
      out.triangles.push_back({loop[0], loop[k], loop[k + 1]});
  }
  return out;
}

void ConvexPolytope::Sweep(SphereSweep* sweep, const Eigen::Vector3d& from,
                           const Eigen::Vector3d& to, double radius_m) const {
  // the segment clipped by the planes pushed out by r: the rounded solid lies inside them
  double s0 = 0.0, s1 = 1.0;
  if (!Clip(from, to - from, radius_m, &s0, &s1)) return;
  if (s0 > sweep->fraction()) return;  // a nearer contact is known already, or none is wanted
  for (const auto& t : triangles) sweep->Face(vertices[t[0]], vertices[t[1]], vertices[t[2]]);
  for (const auto& e : edges) sweep->Edge(vertices[e[0]], vertices[e[1]]);
  for (const auto& v : vertices) sweep->Vertex(v);
}

}  // namespace rover::sim
