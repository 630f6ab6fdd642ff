#include "perception/elevation_map.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "nav/demand.h"
#include "nav/validate.h"

namespace rover::perception {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

long FloorDiv(double v, double res) { return static_cast<long>(std::floor(v / res)); }

long PositiveMod(long a, long n) {
  const long m = a % n;
  return m < 0 ? m + n : m;
}

}  // namespace

void ElevationMapParams::Validate() const {
  nav::CheckRange("resolution_m", resolution_m, 0.01, 2.0);
  nav::CheckRange("size_m", size_m, 1.0, 500.0);
  nav::CheckThat(size_m >= 3.0 * resolution_m, "size_m", "must span at least 3 cells");
  nav::CheckRange("min_range_m", min_range_m, 0.0, 1000.0);
  nav::CheckRange("max_range_m", max_range_m, 0.0, 1000.0);
  nav::CheckThat(min_range_m < max_range_m, "min_range_m", "must be < max_range_m");
  nav::CheckRange("noise_base_m", noise_base_m, 1e-6, 10.0);
  nav::CheckRange("noise_per_m", noise_per_m, 0.0, 1.0);
  nav::CheckRange("mahalanobis_threshold", mahalanobis_threshold, 1e-3, 100.0);
  nav::CheckRange("outlier_variance_m2", outlier_variance_m2, 0.0, 100.0);
  nav::CheckRange("min_variance_m2", min_variance_m2, 1e-12, 1.0);
  nav::CheckRange("inpaint_passes", inpaint_passes, 0, 10);
  nav::CheckRange("inpaint_min_neighbors", inpaint_min_neighbors, 1, 8);
}

int ElevationMapParams::cells() const {
  return static_cast<int>(std::lround(size_m / resolution_m));
}

ElevationMap::ElevationMap(const ElevationMapParams& params) : params_(params) {
  params_.Validate();
  n_ = params_.cells();
  height_m_.assign(static_cast<std::size_t>(n_) * n_, kNaN);
  variance_m2_.assign(height_m_.size(), kNaN);
  origin_gx_ = -n_ / 2;
  origin_gy_ = -n_ / 2;
}

Eigen::Vector2d ElevationMap::origin_W() const {
  return Eigen::Vector2d(origin_gx_, origin_gy_) * params_.resolution_m;
}

Eigen::Vector2d ElevationMap::center_W() const {
  return origin_W() + Eigen::Vector2d::Constant(0.5 * n_ * params_.resolution_m);
}

int ElevationMap::Slot(long gx, long gy) const {
  return static_cast<int>(PositiveMod(gy, n_) * n_ + PositiveMod(gx, n_));
}

void ElevationMap::Clear() {
  std::fill(height_m_.begin(), height_m_.end(), kNaN);
  std::fill(variance_m2_.begin(), variance_m2_.end(), kNaN);
}

void ElevationMap::MoveTo(const Eigen::Vector2d& p_W) {
  if (!p_W.allFinite()) return;
  const double res = params_.resolution_m;
  // the window's centre is the corner nearest p_W, so the rover sits in the middle
  const long new_gx = std::lround(p_W.x() / res) - n_ / 2;
  const long new_gy = std::lround(p_W.y() / res) - n_ / 2;
  const long dx = new_gx - origin_gx_, dy = new_gy - origin_gy_;
  if (dx == 0 && dy == 0) return;
  if (std::abs(dx) >= n_ || std::abs(dy) >= n_) {
    Clear();
  } else {
    // columns leaving the window: global x in [old, new) when moving east, [new+N, old+N) west
    const auto clear_column = [&](long gx) {
      const int sx = static_cast<int>(PositiveMod(gx, n_));
      for (int sy = 0; sy < n_; ++sy) {
        height_m_[sy * n_ + sx] = kNaN;
        variance_m2_[sy * n_ + sx] = kNaN;
      }
    };
    const auto clear_row = [&](long gy) {
      const int sy = static_cast<int>(PositiveMod(gy, n_));
      std::fill_n(height_m_.begin() + sy * n_, n_, kNaN);
      std::fill_n(variance_m2_.begin() + sy * n_, n_, kNaN);
    };
    for (long k = 0; k < std::abs(dx); ++k) clear_column(dx > 0 ? origin_gx_ + k : new_gx + n_ + k);
    for (long k = 0; k < std::abs(dy); ++k) clear_row(dy > 0 ? origin_gy_ + k : new_gy + n_ + k);
  }
  origin_gx_ = new_gx;
  origin_gy_ = new_gy;
}

void ElevationMap::FuseOne(const Eigen::Vector3d& p_W, const Eigen::Vector3d& p_WS,
                           ElevationUpdateStats* stats) {
  if (!p_W.allFinite()) {
    ++stats->points_invalid;
    return;
  }
  const double range = (p_W - p_WS).norm();
  if (range < params_.min_range_m || range > params_.max_range_m) {
    ++stats->points_out_of_range;
    return;
  }
  const long gx = FloorDiv(p_W.x(), params_.resolution_m) - origin_gx_;
  const long gy = FloorDiv(p_W.y(), params_.resolution_m) - origin_gy_;
  if (gx < 0 || gy < 0 || gx >= n_ || gy >= n_) {
    ++stats->points_off_map;
    return;
  }
  const int slot = Slot(gx + origin_gx_, gy + origin_gy_);
  const double sigma = params_.noise_base_m + params_.noise_per_m * range;
  const double v_meas = sigma * sigma;
  const double z = p_W.z();
  float& h = height_m_[slot];
  float& v = variance_m2_[slot];
  if (std::isnan(h)) {
    h = static_cast<float>(z);
    v = static_cast<float>(std::max(v_meas, params_.min_variance_m2));
    ++stats->points_fused;
    return;
  }
  // gate on the Mahalanobis distance of the innovation
  const double innovation = z - h;
  const double gate = params_.mahalanobis_threshold * std::sqrt(v + v_meas);
  if (innovation > gate) {
    h = static_cast<float>(z);
    v = static_cast<float>(std::max(v_meas, params_.min_variance_m2));
    ++stats->cells_reset;
    return;
  }
  if (innovation < -gate) {
    v = static_cast<float>(v + params_.outlier_variance_m2);
    ++stats->points_lower;
    return;
  }
  // 1-D Kalman update
  const double gain = v / (v + v_meas);
  h = static_cast<float>(h + gain * innovation);
  v = static_cast<float>(std::max((1.0 - gain) * v, params_.min_variance_m2));
  ++stats->points_fused;
}

ElevationUpdateStats ElevationMap::Update(const std::vector<Eigen::Vector3f>& points_L,
                                          const Eigen::Isometry3d& X_WL) {
  ElevationUpdateStats stats;
  stats.points_in = static_cast<int>(points_L.size());
  const Eigen::Vector3d p_WS = X_WL.translation();
  if (!X_WL.matrix().allFinite()) {
    stats.points_invalid = stats.points_in;
    return stats;
  }
  for (const auto& p_L : points_L) FuseOne(X_WL * p_L.cast<double>(), p_WS, &stats);
  return stats;
}

ElevationUpdateStats ElevationMap::UpdateWorld(const std::vector<Eigen::Vector3f>& points_W,
                                               const Eigen::Vector3d& p_WS) {
  ElevationUpdateStats stats;
  stats.points_in = static_cast<int>(points_W.size());
  if (!p_WS.allFinite()) {
    stats.points_invalid = stats.points_in;
    return stats;
  }
  for (const auto& p_W : points_W) FuseOne(p_W.cast<double>(), p_WS, &stats);
  return stats;
}

std::optional<float> ElevationMap::HeightAt(const Eigen::Vector2d& p_W) const {
  if (!p_W.allFinite()) return std::nullopt;
  const long gx = FloorDiv(p_W.x(), params_.resolution_m);
  const long gy = FloorDiv(p_W.y(), params_.resolution_m);
  if (gx < origin_gx_ || gy < origin_gy_ || gx >= origin_gx_ + n_ || gy >= origin_gy_ + n_)
    return std::nullopt;
  const float h = height_m_[Slot(gx, gy)];
  if (std::isnan(h)) return std::nullopt;
  return h;
}

std::optional<float> ElevationMap::VarianceAt(const Eigen::Vector2d& p_W) const {
  if (!HeightAt(p_W)) return std::nullopt;
  return variance_m2_[Slot(FloorDiv(p_W.x(), params_.resolution_m),
                           FloorDiv(p_W.y(), params_.resolution_m))];
}

std::optional<ElevationMap::Cell> ElevationMap::CellAt(long gx, long gy) const {
  if (gx < origin_gx_ || gy < origin_gy_ || gx >= origin_gx_ + n_ || gy >= origin_gy_ + n_)
    return std::nullopt;
  const int slot = Slot(gx, gy);
  if (std::isnan(height_m_[slot])) return std::nullopt;
  return Cell{height_m_[slot], variance_m2_[slot]};
}

nav::GridMap ElevationMap::ToGridMap() const {
  nav::GridMap map(origin_W(), params_.resolution_m, n_, n_);
  map.AddLayer("elevation_m", nav::kNoData);
  map.AddLayer("variance_m2", nav::kNoData);
  map.AddLayer("inpainted", 0.0f);
  auto& height = map.layer("elevation_m");
  auto& variance = map.layer("variance_m2");
  auto& inpainted = map.layer("inpainted");
  // unroll the ring into the window's row-major order
  for (int iy = 0; iy < n_; ++iy) {
    const int sy = static_cast<int>(PositiveMod(origin_gy_ + iy, n_));
    const int sx0 = static_cast<int>(PositiveMod(origin_gx_, n_));
    const int first = n_ - sx0;  // cells before the ring wraps in x
    std::copy_n(height_m_.begin() + sy * n_ + sx0, first, height.begin() + iy * n_);
    std::copy_n(height_m_.begin() + sy * n_, sx0, height.begin() + iy * n_ + first);
    std::copy_n(variance_m2_.begin() + sy * n_ + sx0, first, variance.begin() + iy * n_);
    std::copy_n(variance_m2_.begin() + sy * n_, sx0, variance.begin() + iy * n_ + first);
  }

  // inpainting: fill holes whose 8-neighbourhood is mostly known, a few passes so holes up to
  // ~2·passes cells across close; each pass reads the previous pass only (order independent)
  std::vector<float> next_h, next_v;
  for (int pass = 0; pass < params_.inpaint_passes; ++pass) {
    next_h = height;
    next_v = variance;
    int filled = 0;
    for (int iy = 0; iy < n_; ++iy) {
      for (int ix = 0; ix < n_; ++ix) {
        if (!std::isnan(height[iy * n_ + ix])) continue;
        int known = 0;
        double sum_h = 0.0, max_v = 0.0;
        for (int dy = -1; dy <= 1; ++dy) {
          for (int dx = -1; dx <= 1; ++dx) {
            const int jx = ix + dx, jy = iy + dy;
            if ((dx == 0 && dy == 0) || jx < 0 || jy < 0 || jx >= n_ || jy >= n_) continue;
            const float hn = height[jy * n_ + jx];
            if (std::isnan(hn)) continue;
            ++known;
            sum_h += hn;
            max_v = std::max<double>(max_v, variance[jy * n_ + jx]);
          }
        }
        if (known < params_.inpaint_min_neighbors) continue;
        next_h[iy * n_ + ix] = static_cast<float>(sum_h / known);
        next_v[iy * n_ + ix] = static_cast<float>(max_v);
        inpainted[iy * n_ + ix] = 1.0f;
        ++filled;
      }
    }
    height.swap(next_h);
    variance.swap(next_v);
    if (filled == 0) break;
  }
  return map;
}

}  // namespace rover::perception
