#pragma once
/// SphereSweep: the first contact of a sphere moving along a straight segment with triangle-mesh
/// features (faces, edges, vertices), in closed form. The wheels of sim::World find the ground
/// with it on the terrain's regular triangle grid, whose triangles they index directly, instead
/// of a convex sweep through Bullet's broadphase and GJK per triangle.
///
/// The sphere of radius r has its centre at c(s) = from + s (to − from), s ∈ [0, 1]. A feature is
/// touched at the smallest s at which its distance to c(s) is ≤ r: for a face interior the
/// plane offset by r along the normal, for an edge the cylinder of radius r about it (within the
/// edge's length), for a vertex the sphere of radius r about it (Ericson, Real-Time Collision
/// Detection, 2005, §5.5.7 "intersecting a moving sphere against a triangle"). The union of the
/// features of a triangle is the triangle, so Triangle() = Face() + 3 × Edge() + 3 × Vertex();
/// a mesh passes each shared edge and vertex once. A sphere that already overlaps a feature at
/// s = 0 touches it at s = 0. Faces are two-sided.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rover::sim {

class SphereSweep {
 public:
  /// @pre radius_m > 0, max_fraction in [0, 1].
  SphereSweep(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double radius_m,
              double max_fraction = 1.0);

  /// The interior of triangle (p0, p1, p2) (its edges and vertices are not tested).
  void Face(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2);
  /// The segment a–b without its end points.
  void Edge(const Eigen::Vector3d& a, const Eigen::Vector3d& b);
  void Vertex(const Eigen::Vector3d& p);
  /// The whole triangle: face, edges and vertices.
  void Triangle(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2);

  bool hit() const { return hit_; }
  /// First contact along the sweep in [0, max_fraction]; max_fraction when there is none.
  double fraction() const { return fraction_; }
  /// The contact point on the feature (valid when hit()).
  const Eigen::Vector3d& point() const { return point_; }
  /// Unit normal from the feature toward the sphere's centre at contact (valid when hit()).
  const Eigen::Vector3d& normal() const { return normal_; }
  /// Which feature gave the hit: user tag passed by the caller through set_tag() before testing.
  int tag() const { return hit_tag_; }
  void set_tag(int tag) { tag_ = tag; }
  /// Axis-aligned bounds of the swept sphere (for choosing the features to test).
  Eigen::Vector3d min_corner() const;
  Eigen::Vector3d max_corner() const;

 private:
  void Accept(double s, const Eigen::Vector3d& q, const Eigen::Vector3d& fallback_normal);

  Eigen::Vector3d from_, d_;
  double r_, r2_, dd_;
  bool hit_{false};
  double fraction_;
  Eigen::Vector3d point_{0, 0, 0}, normal_{0, 0, 1};
  int tag_{0}, hit_tag_{0};
};

}  // namespace rover::sim
