#include "sim/heightfield_ray.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace rover::sim {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// a segment counts as reaching a height range this close to it (float heights, rounding)
constexpr double kZPad = 1e-4;
// barycentric slack: a ray through a shared edge or the diagonal meets one of its triangles
constexpr double kBary = 1e-9;

// index k of the step [v[k], v[k+1]] holding x (clamped to the ends); v is regular at `res`
// except possibly for its last step
int StepOf(const std::vector<double>& v, double res, double x) {
  const int last = static_cast<int>(v.size()) - 2;
  int k = static_cast<int>(std::floor((x - v.front()) / res));
  k = std::clamp(k, 0, last);
  while (k < last && x >= v[k + 1]) ++k;
  while (k > 0 && x < v[k]) --k;
  return k;
}

// distance along the ray to the boundary it crosses next on one axis: the upper one moving up,
// the lower one moving down
double ExitAlong(double o, double d, double lo, double hi) {
  if (d > 1e-12) return (hi - o) / d;
  if (d < -1e-12) return (lo - o) / d;
  return kInf;
}

// Möller–Trumbore against the upper face of triangle (p0, p1, p2), counter-clockwise from above:
// t ≥ 0 of the hit, or −1
double UpperFaceHit(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& p0,
                    const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) {
  const Eigen::Vector3d e1 = p1 - p0, e2 = p2 - p0;
  const Eigen::Vector3d pv = d.cross(e2);
  const double det = e1.dot(pv);  // = −d · (e1 × e2): positive when the ray meets the upper side
  if (det <= 1e-14) return -1.0;
  const double inv = 1.0 / det;
  const Eigen::Vector3d tv = o - p0;
  const double u = tv.dot(pv) * inv;
  if (u < -kBary || u > 1.0 + kBary) return -1.0;
  const Eigen::Vector3d qv = tv.cross(e1);
  const double v = d.dot(qv) * inv;
  if (v < -kBary || u + v > 1.0 + kBary) return -1.0;
  const double t = e2.dot(qv) * inv;
  return t >= 0.0 ? t : -1.0;
}

}  // namespace

HeightfieldRay::HeightfieldRay(std::vector<double> xs, std::vector<double> ys, std::vector<float> z,
                               int block)
    : xs_(std::move(xs)), ys_(std::move(ys)), z_(std::move(z)), block_(block) {
  nx_ = static_cast<int>(xs_.size());
  ny_ = static_cast<int>(ys_.size());
  if (nx_ < 2 || ny_ < 2)
    throw std::invalid_argument("HeightfieldRay: need at least 2 x 2 vertices, got " +
                                std::to_string(nx_) + " x " + std::to_string(ny_));
  if (z_.size() != static_cast<std::size_t>(nx_) * ny_)
    throw std::invalid_argument("HeightfieldRay: z has " + std::to_string(z_.size()) +
                                " heights, the lattice " + std::to_string(nx_ * ny_));
  if (block_ < 1 || block_ > 256)
    throw std::invalid_argument("HeightfieldRay: block must be in [1, 256], got " +
                                std::to_string(block_));
  for (int i = 0; i + 1 < nx_; ++i)
    if (!(xs_[i + 1] > xs_[i])) throw std::invalid_argument("HeightfieldRay: xs not increasing");
  for (int j = 0; j + 1 < ny_; ++j)
    if (!(ys_[j + 1] > ys_[j])) throw std::invalid_argument("HeightfieldRay: ys not increasing");
  res_x_ = xs_[1] - xs_[0];
  res_y_ = ys_[1] - ys_[0];
  const int qx = nx_ - 1, qy = ny_ - 1;
  bnx_ = (qx + block_ - 1) / block_;
  bny_ = (qy + block_ - 1) / block_;
  bmin_.assign(static_cast<std::size_t>(bnx_) * bny_, std::numeric_limits<float>::max());
  bmax_.assign(bmin_.size(), std::numeric_limits<float>::lowest());
  for (int j = 0; j < ny_; ++j) {
    // a vertex on a block border belongs to both blocks' quads
    const int bj_lo = std::max(0, (j - 1) / block_), bj_hi = std::min(bny_ - 1, j / block_);
    for (int i = 0; i < nx_; ++i) {
      const float h = z_[static_cast<std::size_t>(j) * nx_ + i];
      const int bi_lo = std::max(0, (i - 1) / block_), bi_hi = std::min(bnx_ - 1, i / block_);
      for (int bj = bj_lo; bj <= bj_hi; ++bj)
        for (int bi = bi_lo; bi <= bi_hi; ++bi) {
          const std::size_t b = static_cast<std::size_t>(bj) * bnx_ + bi;
          bmin_[b] = std::min(bmin_[b], h);
          bmax_[b] = std::max(bmax_[b], h);
        }
    }
  }
}

double HeightfieldRay::Cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                            double t_max) const {
  // clip to the lattice's box
  double t_lo = 0.0, t_hi = t_max;
  for (int a = 0; a < 2; ++a) {
    const std::vector<double>& v = a == 0 ? xs_ : ys_;
    const double oa = o[a], da = d[a];
    if (std::abs(da) < 1e-12) {
      if (oa < v.front() || oa > v.back()) return -1.0;
      continue;
    }
    double ta = (v.front() - oa) / da, tb = (v.back() - oa) / da;
    if (ta > tb) std::swap(ta, tb);
    t_lo = std::max(t_lo, ta);
    t_hi = std::min(t_hi, tb);
  }
  if (t_lo > t_hi) return -1.0;
  const int qx = nx_ - 1, qy = ny_ - 1;
  int bi = StepOf(xs_, res_x_, o.x() + t_lo * d.x()) / block_;
  int bj = StepOf(ys_, res_y_, o.y() + t_lo * d.y()) / block_;
  const int step_x = d.x() > 0 ? 1 : -1, step_y = d.y() > 0 ? 1 : -1;
  double t = t_lo;
  for (;;) {
    const double ex =
        ExitAlong(o.x(), d.x(), xs_[bi * block_], xs_[std::min((bi + 1) * block_, qx)]);
    const double ey =
        ExitAlong(o.y(), d.y(), ys_[bj * block_], ys_[std::min((bj + 1) * block_, qy)]);
    const double t_exit = std::min({ex, ey, t_hi});
    const double za = o.z() + t * d.z(), zb = o.z() + t_exit * d.z();
    const std::size_t b = static_cast<std::size_t>(bj) * bnx_ + bi;
    if (std::min(za, zb) <= bmax_[b] + kZPad && std::max(za, zb) >= bmin_[b] - kZPad) {
      const double hit = WalkBlock(o, d, bi, bj, t, t_exit);
      if (hit >= 0.0) return hit <= t_max ? hit : -1.0;
    }
    if (t_exit >= t_hi) return -1.0;
    if (ex <= ey)
      bi += step_x;
    else
      bj += step_y;
    if (bi < 0 || bj < 0 || bi >= bnx_ || bj >= bny_) return -1.0;
    t = t_exit;
  }
}

double HeightfieldRay::WalkBlock(const Eigen::Vector3d& o, const Eigen::Vector3d& d, int bi, int bj,
                                 double t0, double t1) const {
  const int i_lo = bi * block_, i_hi = std::min((bi + 1) * block_, nx_ - 1) - 1;
  const int j_lo = bj * block_, j_hi = std::min((bj + 1) * block_, ny_ - 1) - 1;
  int i = std::clamp(StepOf(xs_, res_x_, o.x() + t0 * d.x()), i_lo, i_hi);
  int j = std::clamp(StepOf(ys_, res_y_, o.y() + t0 * d.y()), j_lo, j_hi);
  const int step_x = d.x() > 0 ? 1 : -1, step_y = d.y() > 0 ? 1 : -1;
  double t = t0;
  for (;;) {
    const double ex = ExitAlong(o.x(), d.x(), xs_[i], xs_[i + 1]);
    const double ey = ExitAlong(o.y(), d.y(), ys_[j], ys_[j + 1]);
    const double te = std::min({ex, ey, t1});
    const double za = o.z() + t * d.z(), zb = o.z() + te * d.z();
    const double h00 = Z(i, j), h10 = Z(i + 1, j), h01 = Z(i, j + 1), h11 = Z(i + 1, j + 1);
    const double lo = std::min(std::min(h00, h10), std::min(h01, h11));
    const double hi = std::max(std::max(h00, h10), std::max(h01, h11));
    if (std::min(za, zb) <= hi + kZPad && std::max(za, zb) >= lo - kZPad) {
      const double hit = HitQuad(o, d, i, j);
      if (hit >= 0.0) return hit;
    }
    if (te >= t1) return -1.0;
    if (ex <= ey)
      i += step_x;
    else
      j += step_y;
    if (i < i_lo || j < j_lo || i > i_hi || j > j_hi) return -1.0;
    t = te;
  }
}

double HeightfieldRay::HitQuad(const Eigen::Vector3d& o, const Eigen::Vector3d& d, int i,
                               int j) const {
  const Eigen::Vector3d a(xs_[i], ys_[j], Z(i, j)), b(xs_[i + 1], ys_[j], Z(i + 1, j)),
      c(xs_[i], ys_[j + 1], Z(i, j + 1)), e(xs_[i + 1], ys_[j + 1], Z(i + 1, j + 1));
  // a hit of either triangle lies in this quad's footprint, which the ray crosses now: the
  // nearer of the two is the ray's first hit
  const double t1 = UpperFaceHit(o, d, a, b, e), t2 = UpperFaceHit(o, d, a, e, c);
  if (t1 < 0.0) return t2;
  if (t2 < 0.0) return t1;
  return std::min(t1, t2);
}

}  // namespace rover::sim
