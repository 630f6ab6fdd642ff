#include "sim/terrain/perlin_noise.h"

#include <cmath>

#include "sim/terrain/random.h"

namespace rover::sim {
namespace {

double Fade(double t) { return t * t * t * (t * (t * 6.0 - 15.0) + 10.0); }
double Lerp(double t, double a, double b) { return a + t * (b - a); }

// gradient of one of 8 directions (the 2-D restriction of Perlin's 12 cube-edge gradients)
double Grad(std::uint8_t hash, double x, double y) {
  switch (hash & 7) {
    case 0:
      return x + y;
    case 1:
      return -x + y;
    case 2:
      return x - y;
    case 3:
      return -x - y;
    case 4:
      return x;
    case 5:
      return -x;
    case 6:
      return y;
    default:
      return -y;
  }
}

}  // namespace

PerlinNoise::PerlinNoise(std::uint64_t seed) {
  std::mt19937_64 rng(Mix64(seed));
  std::array<std::uint8_t, 256> p{};
  for (int i = 0; i < 256; ++i) p[i] = static_cast<std::uint8_t>(i);
  // Fisher–Yates with our own draws (std::shuffle is implementation-defined)
  for (int i = 255; i > 0; --i) {
    const int j = static_cast<int>(rng() % static_cast<std::uint64_t>(i + 1));
    std::swap(p[i], p[j]);
  }
  for (int i = 0; i < 512; ++i) perm_[i] = p[i & 255];
}

double PerlinNoise::operator()(double x, double y) const {
  const double fx = std::floor(x), fy = std::floor(y);
  const int X = static_cast<int>(static_cast<long long>(fx) & 255);
  const int Y = static_cast<int>(static_cast<long long>(fy) & 255);
  x -= fx;
  y -= fy;
  const double u = Fade(x), v = Fade(y);
  const int a = perm_[X] + Y, b = perm_[X + 1] + Y;
  return Lerp(v, Lerp(u, Grad(perm_[a], x, y), Grad(perm_[b], x - 1, y)),
              Lerp(u, Grad(perm_[a + 1], x, y - 1), Grad(perm_[b + 1], x - 1, y - 1)));
}

FbmNoise::FbmNoise(const NoiseSpec& spec, std::uint64_t seed) : spec_(spec), noise_(seed) {
  std::mt19937_64 rng(Mix64(seed ^ 0xF00DF00Dull));
  double f = spec.base_frequency_per_m, a = 1.0;
  for (int o = 0; o < spec.octaves && o < 16; ++o) {
    offset_x_[o] = UniformIn(rng, 0.0, 256.0);
    offset_y_[o] = UniformIn(rng, 0.0, 256.0);
    frequency_[o] = f;
    amplitude_[o] = a;
    f *= spec.lacunarity;
    a *= spec.persistence;
  }
}

double FbmNoise::operator()(double x_m, double y_m) const {
  double sum = 0.0;
  for (int o = 0; o < spec_.octaves && o < 16; ++o)
    sum += amplitude_[o] *
           noise_(x_m * frequency_[o] + offset_x_[o], y_m * frequency_[o] + offset_y_[o]);
  return sum;
}

}  // namespace rover::sim
