#include "sim/sphere_sweep.h"

#include <cmath>

#include "sim/demand.h"

namespace rover::sim {

SphereSweep::SphereSweep(const Eigen::Vector3d& from, const Eigen::Vector3d& to, double radius_m,
                         double max_fraction)
    : from_(from),
      d_(to - from),
      r_(radius_m),
      r2_(radius_m * radius_m),
      dd_((to - from).squaredNorm()),
      fraction_(max_fraction) {
  ROVER_DEMAND(radius_m > 0.0 && max_fraction >= 0.0 && max_fraction <= 1.0);
}

Eigen::Vector3d SphereSweep::min_corner() const {
  return from_.cwiseMin(from_ + d_) - Eigen::Vector3d::Constant(r_);
}
Eigen::Vector3d SphereSweep::max_corner() const {
  return from_.cwiseMax(from_ + d_) + Eigen::Vector3d::Constant(r_);
}

void SphereSweep::Accept(double s, const Eigen::Vector3d& q, const Eigen::Vector3d& fallback) {
  if (s >= fraction_ && hit_) return;
  if (s > fraction_) return;
  hit_ = true;
  fraction_ = s;
  point_ = q;
  const Eigen::Vector3d c = from_ + s * d_ - q;
  const double len = c.norm();
  normal_ = len > 1e-9 ? Eigen::Vector3d(c / len) : fallback;
  hit_tag_ = tag_;
}

void SphereSweep::Face(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                       const Eigen::Vector3d& p2) {
  const Eigen::Vector3d e0 = p1 - p0, e1 = p2 - p1, e2 = p0 - p2;
  Eigen::Vector3d n = e0.cross(p2 - p0);
  const double len = n.norm();
  if (len < 1e-15) return;
  n /= len;
  const Eigen::Vector3d n_oriented = n;
  // the side the sphere starts on
  double dist0 = n.dot(from_ - p0);
  if (dist0 < 0.0) {
    n = -n;
    dist0 = -dist0;
  }
  double s = 0.0;
  if (dist0 > r_) {
    const double denom = n.dot(d_);
    if (denom >= 0.0) return;  // parallel or moving away
    s = (dist0 - r_) / -denom;
    if (s > fraction_) return;
  }
  // the point of the plane the sphere touches first must lie inside the triangle
  const Eigen::Vector3d q = from_ + s * d_ - std::min(dist0, r_) * n;
  if (e0.cross(q - p0).dot(n_oriented) < 0.0 || e1.cross(q - p1).dot(n_oriented) < 0.0 ||
      e2.cross(q - p2).dot(n_oriented) < 0.0)
    return;
  Accept(s, q, n);
}

void SphereSweep::Edge(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // |(m + s d) − ((m + s d)·e / e·e) e|² = r², scaled by e·e
  const Eigen::Vector3d e = b - a, m = from_ - a;
  const double ee = e.squaredNorm();
  if (ee < 1e-24) return;
  const double md = m.dot(e), de = d_.dot(e);
  const double qa = dd_ * ee - de * de;
  const double qb = ee * m.dot(d_) - md * de;
  const double qc = ee * (m.squaredNorm() - r2_) - md * md;
  double s = 0.0;
  if (qc > 0.0) {
    if (qa <= 1e-12 * ee * dd_ || qb >= 0.0) return;  // parallel, or moving away
    const double disc = qb * qb - qa * qc;
    if (disc < 0.0) return;
    s = (-qb - std::sqrt(disc)) / qa;
    if (s > fraction_) return;
  }
  // inside the edge's length (beyond it the end points' spheres are nearer)
  const double u = (md + s * de) / ee;
  if (u <= 0.0 || u >= 1.0) return;
  Accept(s, a + u * e, (from_ + s * d_ - a - u * e).normalized());
}

void SphereSweep::Vertex(const Eigen::Vector3d& p) {
  const Eigen::Vector3d m = from_ - p;
  const double c = m.squaredNorm() - r2_;
  double s = 0.0;
  if (c > 0.0) {
    const double b = m.dot(d_);
    if (b >= 0.0 || dd_ <= 0.0) return;
    const double disc = b * b - dd_ * c;
    if (disc < 0.0) return;
    s = (-b - std::sqrt(disc)) / dd_;
    if (s > fraction_) return;
  }
  Accept(s, p, Eigen::Vector3d::UnitZ());
}

void SphereSweep::Triangle(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1,
                           const Eigen::Vector3d& p2) {
  Face(p0, p1, p2);
  Edge(p0, p1);
  Edge(p1, p2);
  Edge(p2, p0);
  Vertex(p0);
  Vertex(p1);
  Vertex(p2);
}

}  // namespace rover::sim
