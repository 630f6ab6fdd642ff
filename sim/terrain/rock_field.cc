#include "sim/terrain/rock_field.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <unordered_map>

#include "sim/demand.h"
#include "sim/terrain/random.h"

namespace rover::sim {
namespace {

constexpr int kCdfBins = 4096;

double Round4(double v) { return std::round(v * 1e4) / 1e4; }
// hull vertices are kept to the millimetre (rocks.json stores them as integer millimetres)
double Round3(double v) { return std::round(v * 1e3) / 1e3; }
constexpr double kSmallRockDiameterM = 0.5;

// 2-D cross product of (a - o) and (b - o)
double Cross(const Eigen::Vector2d& o, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
}

// convex hull by Andrew's monotone chain, counter-clockwise
std::vector<Eigen::Vector2d> ConvexHull2(std::vector<Eigen::Vector2d> pts) {
  std::sort(pts.begin(), pts.end(), [](const auto& a, const auto& b) {
    return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y());
  });
  if (pts.size() < 3) return pts;
  std::vector<Eigen::Vector2d> hull(2 * pts.size());
  std::size_t k = 0;
  for (const auto& p : pts) {
    while (k >= 2 && Cross(hull[k - 2], hull[k - 1], p) <= 0) --k;
    hull[k++] = p;
  }
  for (std::size_t i = pts.size() - 1, t = k + 1; i > 0; --i) {
    while (k >= t && Cross(hull[k - 2], hull[k - 1], pts[i - 1]) <= 0) --k;
    hull[k++] = pts[i - 1];
  }
  hull.resize(k - 1);
  return hull;
}

double PolygonArea(const std::vector<Eigen::Vector2d>& poly) {
  double a = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const auto& p = poly[i];
    const auto& q = poly[(i + 1) % poly.size()];
    a += p.x() * q.y() - q.x() * p.y();
  }
  return 0.5 * std::abs(a);
}

}  // namespace

double GolombekRappQ(double k) {
  ROVER_DEMAND(k > 0.0);
  return 1.79 + 0.152 / k;
}

double GolombekRappCumulativeArea(double k, double diameter_m) {
  return k * std::exp(-GolombekRappQ(k) * diameter_m);
}

RockSizeSampler::RockSizeSampler(double k, double min_d, double max_d)
    : min_d_(min_d), max_d_(max_d) {
  ROVER_DEMAND(k > 0.0 && min_d > 0.0 && max_d >= min_d);
  const double q = GolombekRappQ(k);
  cdf_.assign(kCdfBins + 1, 0.0);
  if (max_d_ == min_d_) return;
  // trapezoid integration of exp(-qD)/D^2 on a uniform grid
  const double step = (max_d_ - min_d_) / kCdfBins;
  auto density = [q](double d) { return std::exp(-q * d) / (d * d); };
  for (int i = 1; i <= kCdfBins; ++i) {
    const double d0 = min_d_ + (i - 1) * step, d1 = min_d_ + i * step;
    cdf_[i] = cdf_[i - 1] + 0.5 * (density(d0) + density(d1)) * step;
  }
  for (auto& c : cdf_) c /= cdf_.back();
}

double RockSizeSampler::Sample(std::mt19937_64& rng) const {
  if (max_d_ == min_d_) return min_d_;
  const double u = Uniform01(rng);
  const auto it = std::upper_bound(cdf_.begin(), cdf_.end(), u);
  const int i = std::clamp(static_cast<int>(it - cdf_.begin()), 1, kCdfBins);
  const double c0 = cdf_[i - 1], c1 = cdf_[i];
  const double f = c1 > c0 ? (u - c0) / (c1 - c0) : 0.0;
  const double step = (max_d_ - min_d_) / kCdfBins;
  return min_d_ + (i - 1 + f) * step;
}

double RockSizeSampler::FractionAtLeast(double d) const {
  if (d <= min_d_) return 1.0;
  if (d >= max_d_) return 0.0;
  const double x = (d - min_d_) / (max_d_ - min_d_) * kCdfBins;
  const int i = static_cast<int>(x);
  const double f = x - i;
  return 1.0 - (cdf_[i] + f * (cdf_[std::min(i + 1, kCdfBins)] - cdf_[i]));
}

Rock MakeRockShape(double diameter_m, const RockSpec& spec, std::mt19937_64& rng) {
  Rock rock;
  const double irr = spec.irregularity;
  // footprint: an ellipse of mean diameter D, elongated up to 1.5:1, outline perturbed by
  // harmonics 2..4 with random phases
  const double elongation = 1.0 + 0.5 * Uniform01(rng) * (0.4 + irr);
  const double ax = 0.5 * diameter_m * std::sqrt(elongation);
  const double ay = 0.5 * diameter_m / std::sqrt(elongation);
  std::array<double, 5> c{}, phase{};
  for (int k = 2; k <= 4; ++k) {
    c[k] = UniformIn(rng, -1.0, 1.0) / k;
    phase[k] = UniformIn(rng, 0.0, 2.0 * M_PI);
  }
  auto outline = [&](double theta) {
    double r = 1.0;
    for (int k = 2; k <= 4; ++k) r += irr * c[k] * std::cos(k * theta + phase[k]);
    return std::max(r, 0.5);
  };
  const double ratio = UniformIn(rng, spec.min_height_ratio, spec.max_height_ratio);
  const double visible = ratio * diameter_m;
  const double buried = visible * spec.burial_fraction / (1.0 - spec.burial_fraction);
  // top offset: rocks are rarely symmetric, the summit leans off centre
  const Eigen::Vector2d summit(UniformIn(rng, -0.15, 0.15) * ax, UniformIn(rng, -0.15, 0.15) * ay);

  auto ring = [&](int n, double z, double scale, double shift_fraction, double angle0) {
    for (int i = 0; i < n; ++i) {
      const double theta = angle0 + 2.0 * M_PI * i / n;
      const double jitter = 1.0 + 0.3 * irr * UniformIn(rng, -1.0, 1.0);
      const double r = scale * outline(theta) * jitter;
      const Eigen::Vector2d xy =
          Eigen::Vector2d(ax * r * std::cos(theta), ay * r * std::sin(theta)) +
          shift_fraction * summit;
      rock.hull_R.emplace_back(Round3(xy.x()), Round3(xy.y()), Round3(z));
    }
  };
  const double a0 = UniformIn(rng, 0.0, 2.0 * M_PI);
  // small rocks get a coarser hull: they matter to the eye and to wheels, not in detail, and a
  // scene holds tens of thousands of them
  const bool small = diameter_m < kSmallRockDiameterM;
  const int ground_n = small ? 6 : 8;
  ring(ground_n, 0.0, 1.0, 0.0, a0);  // ground ring: the footprint
  if (small) {
    ring(5, 0.55 * visible, 0.75, 0.55, a0 + 0.5);  // flank
  } else {
    ring(7, 0.45 * visible, 0.9, 0.45, a0 + 0.4);   // shoulders
    ring(5, 0.82 * visible, 0.55, 0.82, a0 + 0.9);  // upper flank
  }
  rock.hull_R.emplace_back(Round3(summit.x()), Round3(summit.y()), Round3(visible));  // summit
  if (!small) ring(5, -0.5 * buried, 0.85, 0.0, a0 + 0.2);                            // buried part
  rock.hull_R.emplace_back(0.0, 0.0, Round3(-buried));

  std::vector<Eigen::Vector2d> ground;
  for (int i = 0; i < ground_n; ++i) ground.emplace_back(rock.hull_R[i].x(), rock.hull_R[i].y());
  rock.footprint_R = ConvexHull2(ground);
  rock.footprint_area_m2 = PolygonArea(rock.footprint_R);
  rock.diameter_m = Round4(diameter_m);
  rock.height_m = Round3(visible);
  rock.buried_m = Round3(buried);
  rock.yaw_rad = Round4(UniformIn(rng, -M_PI, M_PI));
  return rock;
}

double FootprintRadius(const Rock& rock) {
  double r = 0.0;
  for (const auto& p : rock.footprint_R) r = std::max(r, p.norm());
  return r;
}

bool FootprintContains(const Rock& rock, const Eigen::Vector2d& p_m) {
  // into the rock frame: translate, then rotate by -yaw
  const Eigen::Vector2d d = p_m - rock.center_W.head<2>();
  const double c = std::cos(rock.yaw_rad), s = std::sin(rock.yaw_rad);
  const Eigen::Vector2d q(c * d.x() + s * d.y(), -s * d.x() + c * d.y());
  const auto& poly = rock.footprint_R;
  if (poly.size() < 3) return false;
  for (std::size_t i = 0; i < poly.size(); ++i)
    if (Cross(poly[i], poly[(i + 1) % poly.size()], q) < 0) return false;
  return true;
}

std::vector<Rock> PlaceRocks(const RockSpec& spec, const RockPlacementRequest& request,
                             const std::vector<Rock>& existing, std::mt19937_64& rng) {
  std::vector<Rock> placed;
  if (spec.coverage <= 0.0 || request.target_area_m2 <= 0.0) return placed;
  const RockSizeSampler sizes(spec.law_k.value_or(spec.coverage), spec.min_diameter_m,
                              spec.max_diameter_m);
  // spatial hash of bounding circles, cell = the largest possible bounding diameter
  const double cell = std::max(1.6 * spec.max_diameter_m, 0.5);
  struct Circle {
    Eigen::Vector2d c;
    double r;
  };
  std::unordered_map<long long, std::vector<Circle>> hash;
  auto key = [](int ix, int iy) {
    return (static_cast<long long>(ix) << 32) ^ static_cast<long long>(static_cast<unsigned>(iy));
  };
  auto insert = [&](const Eigen::Vector2d& c, double r) {
    hash[key(static_cast<int>(std::floor(c.x() / cell)),
             static_cast<int>(std::floor(c.y() / cell)))]
        .push_back({c, r});
  };
  double max_r = 0.0;
  for (const auto& rock : existing) {
    const double r = FootprintRadius(rock);
    max_r = std::max(max_r, r);
    insert(rock.center_W.head<2>(), r);
  }
  auto free_at = [&](const Eigen::Vector2d& c, double r) {
    const double reach = r + std::max(max_r, r) + spec.min_gap_m;
    const int x0 = static_cast<int>(std::floor((c.x() - reach) / cell));
    const int x1 = static_cast<int>(std::floor((c.x() + reach) / cell));
    const int y0 = static_cast<int>(std::floor((c.y() - reach) / cell));
    const int y1 = static_cast<int>(std::floor((c.y() + reach) / cell));
    for (int ix = x0; ix <= x1; ++ix)
      for (int iy = y0; iy <= y1; ++iy) {
        const auto it = hash.find(key(ix, iy));
        if (it == hash.end()) continue;
        for (const auto& o : it->second)
          if ((o.c - c).norm() < o.r + r + spec.min_gap_m) return false;
      }
    return true;
  };

  // draw, shape and place rocks until the footprints cover the target (the last rock counts
  // when it brings the total nearer the target than leaving it out would)
  double area = 0.0;
  int consecutive_failures = 0;
  while (area < request.target_area_m2 && consecutive_failures < 2000) {
    Rock rock = MakeRockShape(sizes.Sample(rng), spec, rng);
    if (area + 0.5 * rock.footprint_area_m2 > request.target_area_m2) break;
    const double r = FootprintRadius(rock);
    bool ok = false;
    for (int attempt = 0; attempt < 40 && !ok; ++attempt) {
      const Eigen::Vector2d c(Round4(UniformIn(rng, request.min_m.x(), request.max_m.x())),
                              Round4(UniformIn(rng, request.min_m.y(), request.max_m.y())));
      if (!request.allowed(c, r) || !free_at(c, r)) continue;
      rock.center_W = Eigen::Vector3d(c.x(), c.y(), 0.0);
      ok = true;
    }
    if (!ok) {
      ++consecutive_failures;
      continue;
    }
    consecutive_failures = 0;
    insert(rock.center_W.head<2>(), r);
    max_r = std::max(max_r, r);
    area += rock.footprint_area_m2;
    placed.push_back(std::move(rock));
  }
  return placed;
}

}  // namespace rover::sim
