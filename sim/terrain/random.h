#pragma once
/// Deterministic random draws for the terrain generator. std::uniform_*_distribution are
/// implementation-defined, so the generator draws through these helpers on std::mt19937_64 to
/// keep a scene's rasters identical across standard libraries.
#include <cstdint>
#include <random>
#include <string_view>

namespace rover::sim {

/// SplitMix64 finaliser: a well-mixed 64-bit hash of x.
inline std::uint64_t Mix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// An independent stream for one purpose ("rocks", "craters", …) and one zone of a scene.
inline std::mt19937_64 StreamFor(std::uint64_t seed, std::string_view purpose, int index) {
  std::uint64_t h = 1469598103934665603ull;  // FNV-1a over the purpose name
  for (const char c : purpose) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
  return std::mt19937_64(Mix64(seed ^ Mix64(h ^ Mix64(static_cast<std::uint64_t>(index + 7)))));
}

/// Uniform in [0, 1) with 53 random bits.
inline double Uniform01(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * (1.0 / 9007199254740992.0);
}

inline double UniformIn(std::mt19937_64& rng, double lo, double hi) {
  return lo + (hi - lo) * Uniform01(rng);
}

}  // namespace rover::sim
