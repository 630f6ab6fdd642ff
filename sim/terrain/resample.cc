#include "sim/terrain/resample.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "sim/demand.h"

namespace rover::sim {
namespace {

// the taps of one output coordinate along one axis: source indices (clamped) and weights
struct Taps {
  std::vector<int> first;  // offset of each output's taps in index/weight
  std::vector<int> index;
  std::vector<double> weight;
};

Taps AxisTaps(int n_out, double origin, double step, int n_src) {
  Taps taps;
  taps.first.reserve(n_out + 1);
  const double scale = std::max(1.0, std::abs(step));
  const double radius = 2.0 * scale;
  for (int i = 0; i < n_out; ++i) {
    taps.first.push_back(static_cast<int>(taps.index.size()));
    const double x = origin + i * step;
    const int lo = static_cast<int>(std::floor(x - radius)) + 1;
    const int hi = static_cast<int>(std::floor(x + radius));
    double sum = 0.0;
    const int begin = static_cast<int>(taps.weight.size());
    for (int k = lo; k <= hi; ++k) {
      const double w = KeysCubic((k - x) / scale);
      if (w == 0.0) continue;
      taps.index.push_back(std::clamp(k, 0, n_src - 1));
      taps.weight.push_back(w);
      sum += w;
    }
    // normalise: the widened kernel's discrete weights sum to 1 only approximately
    for (std::size_t k = begin; k < taps.weight.size(); ++k) taps.weight[k] /= sum;
  }
  taps.first.push_back(static_cast<int>(taps.index.size()));
  return taps;
}

}  // namespace

double KeysCubic(double t) {
  constexpr double a = -0.5;
  const double x = std::abs(t);
  if (x < 1.0) return ((a + 2.0) * x - (a + 3.0)) * x * x + 1.0;
  if (x < 2.0) return ((a * x - 5.0 * a) * x + 8.0 * a) * x - 4.0 * a;
  return 0.0;
}

double SampleBicubic(const FloatRaster& src, double x, double y) {
  ROVER_DEMAND(src.width >= 1 && src.height >= 1);
  const int cx = static_cast<int>(std::floor(x)), cy = static_cast<int>(std::floor(y));
  double sum = 0.0;
  for (int j = cy - 1; j <= cy + 2; ++j) {
    const double wy = KeysCubic(j - y);
    if (wy == 0.0) continue;
    const int r = std::clamp(j, 0, src.height - 1);
    double row = 0.0;
    for (int i = cx - 1; i <= cx + 2; ++i) {
      const double wx = KeysCubic(i - x);
      if (wx != 0.0) row += wx * src.at(std::clamp(i, 0, src.width - 1), r);
    }
    sum += wy * row;
  }
  return sum;
}

FloatRaster ResampleBicubic(const FloatRaster& src, int out_width, int out_height, double x0,
                            double y0, double dx, double dy) {
  ROVER_DEMAND(src.width >= 1 && src.height >= 1);
  ROVER_DEMAND(out_width >= 0 && out_height >= 0);
  ROVER_DEMAND(std::isfinite(dx) && std::isfinite(dy) && dx != 0.0 && dy != 0.0);
  FloatRaster out(out_width, out_height);
  if (out_width == 0 || out_height == 0) return out;
  const Taps tx = AxisTaps(out_width, x0, dx, src.width);
  const Taps ty = AxisTaps(out_height, y0, dy, src.height);

  // horizontal pass over only the source rows some output row reads
  const auto [rmin_it, rmax_it] = std::minmax_element(ty.index.begin(), ty.index.end());
  const int rmin = *rmin_it, rmax = *rmax_it;
  const int rows = rmax - rmin + 1;
  std::vector<double> tmp(static_cast<std::size_t>(rows) * out_width);
  for (int r = rmin; r <= rmax; ++r) {
    const float* in = &src.values[static_cast<std::size_t>(r) * src.width];
    double* row = &tmp[static_cast<std::size_t>(r - rmin) * out_width];
    for (int i = 0; i < out_width; ++i) {
      double s = 0.0;
      for (int k = tx.first[i]; k < tx.first[i + 1]; ++k) s += tx.weight[k] * in[tx.index[k]];
      row[i] = s;
    }
  }

  // vertical pass: each output row is a weighted sum of a few horizontal-pass rows
  std::vector<double> acc(out_width);
  for (int j = 0; j < out_height; ++j) {
    std::fill(acc.begin(), acc.end(), 0.0);
    for (int k = ty.first[j]; k < ty.first[j + 1]; ++k) {
      const double w = ty.weight[k];
      const double* row = &tmp[static_cast<std::size_t>(ty.index[k] - rmin) * out_width];
      for (int i = 0; i < out_width; ++i) acc[i] += w * row[i];
    }
    float* o = &out.values[static_cast<std::size_t>(j) * out_width];
    for (int i = 0; i < out_width; ++i) o[i] = static_cast<float>(acc[i]);
  }
  return out;
}

FillReport FillNoData(FloatRaster* raster) {
  ROVER_DEMAND(raster != nullptr);
  FloatRaster& r = *raster;
  const int w = r.width, h = r.height;
  const std::size_t n = static_cast<std::size_t>(w) * h;
  FillReport report;
  // known[i]: valid, or filled in an earlier ring
  std::vector<std::uint8_t> known(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    known[i] = std::isnan(r.values[i]) ? 0 : 1;
    report.valid += known[i];
  }
  if (report.valid == 0 || report.valid == static_cast<int>(n)) return report;

  // first ring: no-data posts with a known 8-neighbour
  auto has_known_neighbour = [&](int c, int rr) {
    for (int j = std::max(rr - 1, 0); j <= std::min(rr + 1, h - 1); ++j)
      for (int i = std::max(c - 1, 0); i <= std::min(c + 1, w - 1); ++i)
        if (known[static_cast<std::size_t>(j) * w + i]) return true;
    return false;
  };
  std::vector<std::uint8_t> queued(n, 0);
  std::vector<int> ring;
  for (int rr = 0; rr < h; ++rr)
    for (int c = 0; c < w; ++c) {
      const std::size_t i = static_cast<std::size_t>(rr) * w + c;
      if (!known[i] && has_known_neighbour(c, rr)) {
        ring.push_back(static_cast<int>(i));
        queued[i] = 1;
      }
    }

  // ring by ring: values from rings < k only, then mark the ring known and queue the next
  std::vector<float> values;
  std::vector<int> next;
  while (!ring.empty()) {
    ++report.max_distance;
    values.resize(ring.size());
    for (std::size_t q = 0; q < ring.size(); ++q) {
      const int c = ring[q] % w, rr = ring[q] / w;
      double sum = 0.0;
      int count = 0;
      for (int j = std::max(rr - 1, 0); j <= std::min(rr + 1, h - 1); ++j)
        for (int i = std::max(c - 1, 0); i <= std::min(c + 1, w - 1); ++i) {
          const std::size_t k = static_cast<std::size_t>(j) * w + i;
          if (known[k]) {
            sum += r.values[k];
            ++count;
          }
        }
      values[q] = static_cast<float>(sum / count);
    }
    for (std::size_t q = 0; q < ring.size(); ++q) {
      r.values[ring[q]] = values[q];
      known[ring[q]] = 1;
    }
    report.filled += static_cast<int>(ring.size());
    next.clear();
    for (const int idx : ring) {
      const int c = idx % w, rr = idx / w;
      for (int j = std::max(rr - 1, 0); j <= std::min(rr + 1, h - 1); ++j)
        for (int i = std::max(c - 1, 0); i <= std::min(c + 1, w - 1); ++i) {
          const std::size_t k = static_cast<std::size_t>(j) * w + i;
          if (!known[k] && !queued[k]) {
            queued[k] = 1;
            next.push_back(static_cast<int>(k));
          }
        }
    }
    ring.swap(next);
  }
  return report;
}

}  // namespace rover::sim
