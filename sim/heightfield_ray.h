#pragma once
/// HeightfieldRay: the first hit of a ray with a triangulated height lattice, by a two-level grid
/// walk (Amanatides & Woo's DDA, "A fast voxel traversal algorithm", 1987) instead of a BVH.
///
/// The lattice has vertices (xs[i], ys[j], z[j * nx + i]); quad (i, j) holds the triangles
/// (a, b, d) and (a, d, c) with a = (i, j), b = (i + 1, j), c = (i, j + 1), d = (i + 1, j + 1),
/// counter-clockwise from above, exactly as sim::World's Bullet tiles store them. Only their
/// upper sides are hit (a ray from below passes, as with Bullet's kF_FilterBackfaces).
///
/// The walk crosses blocks of block × block quads in the ray's order and skips a block whose
/// height range the ray's segment over it misses; inside a block it crosses the quads the same
/// way and skips a quad whose four heights the segment misses. The first quad that is hit holds
/// the nearest hit, since quads are crossed in order. A sensor ray from a mast looks down on
/// ground that lies far below it for most of its length, so it passes most blocks in one test:
/// this is why it is 2–2.6× faster than the tiles' quantized BVHs (`rover bench sim`, depth and
/// lidar).
#include <Eigen/Core>
#include <vector>

namespace rover::sim {

class HeightfieldRay {
 public:
  /// xs, ys strictly increasing (≥ 2 each), z of size xs.size() × ys.size(), row-major in y.
  /// @pre block in [1, 256].
  HeightfieldRay(std::vector<double> xs, std::vector<double> ys, std::vector<float> z,
                 int block = 16);

  /// Distance along the unit direction d from o to the first upward-facing hit within
  /// [0, t_max], or −1 when there is none.
  double Cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double t_max) const;

  int block() const { return block_; }

 private:
  // nearest hit of the segment [t0, t1] within the quads of block (bi, bj), or −1
  double WalkBlock(const Eigen::Vector3d& o, const Eigen::Vector3d& d, int bi, int bj, double t0,
                   double t1) const;
  // nearest upward-facing hit of quad (i, j)'s two triangles, or −1
  double HitQuad(const Eigen::Vector3d& o, const Eigen::Vector3d& d, int i, int j) const;
  double Z(int i, int j) const { return z_[static_cast<std::size_t>(j) * nx_ + i]; }

  std::vector<double> xs_, ys_;
  std::vector<float> z_;
  int nx_, ny_;  // vertices per axis
  int block_;
  int bnx_, bny_;                   // blocks per axis
  std::vector<float> bmin_, bmax_;  // height range per block (of its vertices)
  double res_x_, res_y_;            // the lattice's regular step (the last may be shorter)
};

}  // namespace rover::sim
