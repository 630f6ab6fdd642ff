#pragma once
/// Perlin's improved gradient noise in 2-D (Perlin 2002, "Improving Noise") and fractional
/// Brownian motion (fBm) built from it.
#include <array>
#include <cstdint>

#include "sim/terrain/scene_spec.h"

namespace rover::sim {

class PerlinNoise {
 public:
  /// A permutation drawn from `seed` (Fisher–Yates on std::mt19937_64).
  explicit PerlinNoise(std::uint64_t seed);
  /// Noise at (x, y) in lattice units; ≈ [−1, 1], 0 at every lattice point.
  double operator()(double x, double y) const;

 private:
  std::array<std::uint8_t, 512> perm_{};
};

/// fBm: Σ_o persistence^o · noise(f·lacunarity^o · p + offset_o), o < octaves, with a different
/// offset per octave (so lacunarity 1, as in the paper's Table I, still sums distinct fields).
class FbmNoise {
 public:
  FbmNoise(const NoiseSpec& spec, std::uint64_t seed);
  /// Un-normalised fBm at p (metres); the generator normalises over a zone.
  double operator()(double x_m, double y_m) const;

 private:
  NoiseSpec spec_;
  PerlinNoise noise_;
  std::array<double, 16> offset_x_{};
  std::array<double, 16> offset_y_{};
  std::array<double, 16> frequency_{};
  std::array<double, 16> amplitude_{};
};

}  // namespace rover::sim
