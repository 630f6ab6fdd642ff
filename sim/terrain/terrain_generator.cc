#include "sim/terrain/terrain_generator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/demand.h"
#include "sim/terrain/perlin_noise.h"
#include "sim/terrain/random.h"
#include "sim/terrain/rock_field.h"

namespace rover::sim {
namespace {

// Everything the generator needs to know about one zone; index −1 is the scene background.
struct ZoneView {
  int index{-1};
  GroundClass ground_class{GroundClass::kFlat};
  Eigen::Vector2d min_m{0, 0}, max_m{0, 0};
  const NoiseSpec* terrain{nullptr};
  const RockSpec* rocks{nullptr};
  const CraterSpec* craters{nullptr};
  const HazardSpec* hazards{nullptr};
};

std::vector<ZoneView> Zones(const SceneSpec& spec) {
  std::vector<ZoneView> zones;
  zones.push_back({-1,
                   spec.ground_class,
                   {0.0, 0.0},
                   {spec.size_x_m, spec.size_y_m},
                   &spec.terrain,
                   &spec.rocks,
                   &spec.craters,
                   &spec.hazards});
  for (std::size_t i = 0; i < spec.zones.size(); ++i) {
    const auto& z = spec.zones[i];
    zones.push_back({static_cast<int>(i), z.ground_class, z.min_m, z.max_m, &z.terrain, &z.rocks,
                     &z.craters, &z.hazards});
  }
  return zones;
}

// signed distance to a rectangle's border: positive inside
double SignedInside(const Eigen::Vector2d& p, const Eigen::Vector2d& lo,
                    const Eigen::Vector2d& hi) {
  const double dx = std::min(p.x() - lo.x(), hi.x() - p.x());
  const double dy = std::min(p.y() - lo.y(), hi.y() - p.y());
  if (dx >= 0 && dy >= 0) return std::min(dx, dy);
  const double ox = std::max(0.0, -dx), oy = std::max(0.0, -dy);
  return -std::hypot(ox, oy);
}

// blend weight of a zone at signed distance d: smoothstep across [−w/2, +w/2]
double BlendWeight(double d, double width) {
  if (width <= 0.0) return d >= 0.0 ? 1.0 : 0.0;
  const double t = std::clamp(d / width + 0.5, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

double SmoothStep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

// index of the zone that owns p: the last zone whose rectangle holds it, else −1
int OwnerZone(const SceneSpec& spec, const Eigen::Vector2d& p) {
  for (int i = static_cast<int>(spec.zones.size()) - 1; i >= 0; --i) {
    const auto& z = spec.zones[i];
    if (p.x() >= z.min_m.x() && p.x() < z.max_m.x() && p.y() >= z.min_m.y() && p.y() < z.max_m.y())
      return i;
  }
  return -1;
}

struct CellRange {
  int x0, x1, y0, y1;  // half-open
};

CellRange CellsOf(const RasterGeometry& g, const Eigen::Vector2d& lo, const Eigen::Vector2d& hi) {
  auto cx = [&](double x) {
    return std::clamp(static_cast<int>(std::floor(x / g.resolution_m)), 0, g.size_x);
  };
  auto cy = [&](double y) {
    return std::clamp(static_cast<int>(std::floor(y / g.resolution_m)), 0, g.size_y);
  };
  return {cx(lo.x()), std::min(cx(hi.x()) + 1, g.size_x), cy(lo.y()),
          std::min(cy(hi.y()) + 1, g.size_y)};
}

// relief: each zone's fBm, normalised over its core (cells of full weight) to
// [0, height_variation], composited in zone order with smooth blend weights
void GenerateRelief(const SceneSpec& spec, const std::vector<ZoneView>& zones, TerrainModel* t) {
  const auto& g = t->grid;
  std::vector<double> h(g.num_cells(), 0.0);
  std::vector<double> field;
  std::vector<double> weight;
  for (const auto& z : zones) {
    const double half = 0.5 * spec.zone_blend_m;
    const Eigen::Vector2d lo = z.index < 0 ? z.min_m : z.min_m - Eigen::Vector2d::Constant(half);
    const Eigen::Vector2d hi = z.index < 0 ? z.max_m : z.max_m + Eigen::Vector2d::Constant(half);
    const CellRange r = CellsOf(g, lo, hi);
    const int w = r.x1 - r.x0, n = (r.x1 - r.x0) * (r.y1 - r.y0);
    if (n <= 0) continue;
    // a zone border on the scene's edge does not blend: only borders with other ground do
    const double far = 1e9;
    const Eigen::Vector2d blend_lo(z.min_m.x() <= 0.0 ? -far : z.min_m.x(),
                                   z.min_m.y() <= 0.0 ? -far : z.min_m.y());
    const Eigen::Vector2d blend_hi(z.max_m.x() >= spec.size_x_m ? far : z.max_m.x(),
                                   z.max_m.y() >= spec.size_y_m ? far : z.max_m.y());
    const FbmNoise fbm(*z.terrain, Mix64(spec.seed ^ Mix64(0x7E77A1Bull + z.index + 1)));
    field.assign(n, 0.0);
    weight.assign(n, 1.0);
    double core_min = std::numeric_limits<double>::infinity(), core_max = -core_min;
    double all_min = core_min, all_max = -core_min;
    for (int iy = r.y0; iy < r.y1; ++iy) {
      for (int ix = r.x0; ix < r.x1; ++ix) {
        const Eigen::Vector2d p = g.CenterOf(ix, iy);
        const int k = (iy - r.y0) * w + (ix - r.x0);
        const double v = fbm(p.x(), p.y());
        field[k] = v;
        all_min = std::min(all_min, v);
        all_max = std::max(all_max, v);
        weight[k] =
            z.index < 0 ? 1.0 : BlendWeight(SignedInside(p, blend_lo, blend_hi), spec.zone_blend_m);
        if (weight[k] >= 1.0) {
          core_min = std::min(core_min, v);
          core_max = std::max(core_max, v);
        }
      }
    }
    if (!(core_max > core_min)) {
      core_min = all_min;
      core_max = all_max;
    }
    const double span = core_max - core_min;
    const double scale = span > 0.0 ? z.terrain->height_variation_m / span : 0.0;
    for (int iy = r.y0; iy < r.y1; ++iy) {
      for (int ix = r.x0; ix < r.x1; ++ix) {
        const int k = (iy - r.y0) * w + (ix - r.x0);
        const double v = (field[k] - core_min) * scale;
        double& out = h[g.Index(ix, iy)];
        out = out + weight[k] * (v - out);
      }
    }
  }
  t->height_m.resize(g.num_cells());
  for (int i = 0; i < g.num_cells(); ++i) t->height_m[i] = static_cast<float>(h[i]);
}

// craters, pits and cracks for every zone, drawn inside the zone's rectangle, away from the
// start and goal
void PlaceNegativeFeatures(const SceneSpec& spec, const std::vector<ZoneView>& zones,
                           TerrainModel* t) {
  const Eigen::Vector2d start(spec.start.x_m, spec.start.y_m);
  auto clear_of_route_ends = [&](const Eigen::Vector2d& p, double r) {
    return (p - start).norm() > spec.clear_radius_m + r &&
           (p - spec.goal_m).norm() > spec.clear_radius_m + r;
  };
  auto round4 = [](double v) { return std::round(v * 1e4) / 1e4; };
  for (const auto& z : zones) {
    // craters: N(>=D) ∝ D^-b, inverted
    std::mt19937_64 rng = StreamFor(spec.seed, "craters", z.index);
    const auto& cs = *z.craters;
    for (int i = 0, tries = 0; i < cs.count && tries < 50 * cs.count; ++tries) {
      const double u = Uniform01(rng);
      const double ratio = std::pow(cs.min_diameter_m / cs.max_diameter_m, cs.size_exponent);
      const double d =
          cs.min_diameter_m * std::pow(1.0 - u * (1.0 - ratio), -1.0 / cs.size_exponent);
      const Eigen::Vector2d c(round4(UniformIn(rng, z.min_m.x(), z.max_m.x())),
                              round4(UniformIn(rng, z.min_m.y(), z.max_m.y())));
      if (OwnerZone(spec, c) != z.index || !clear_of_route_ends(c, 1.25 * d)) continue;
      t->craters.push_back({c, round4(d), round4(cs.depth_to_diameter * d),
                            round4(cs.rim_height_to_diameter * d), z.index});
      ++i;
    }
    rng = StreamFor(spec.seed, "pits", z.index);
    const auto& hz = *z.hazards;
    for (int i = 0, tries = 0; i < hz.pit_count && tries < 50 * hz.pit_count; ++tries) {
      const double d = UniformIn(rng, hz.pit_min_diameter_m, hz.pit_max_diameter_m);
      const double depth = UniformIn(rng, hz.pit_min_depth_m, hz.pit_max_depth_m);
      const Eigen::Vector2d c(round4(UniformIn(rng, z.min_m.x(), z.max_m.x())),
                              round4(UniformIn(rng, z.min_m.y(), z.max_m.y())));
      if (OwnerZone(spec, c) != z.index || !clear_of_route_ends(c, d)) continue;
      t->pits.push_back({c, round4(d), round4(depth), z.index});
      ++i;
    }
    rng = StreamFor(spec.seed, "cracks", z.index);
    for (int i = 0, tries = 0; i < hz.crack_count && tries < 50 * hz.crack_count; ++tries) {
      const double length = UniformIn(rng, hz.crack_min_length_m, hz.crack_max_length_m);
      Eigen::Vector2d p(UniformIn(rng, z.min_m.x(), z.max_m.x()),
                        UniformIn(rng, z.min_m.y(), z.max_m.y()));
      double heading = UniformIn(rng, -M_PI, M_PI);
      Crack crack{{}, hz.crack_width_m, hz.crack_depth_m, z.index};
      crack.polyline_m.emplace_back(round4(p.x()), round4(p.y()));
      const int segments = 4;
      bool ok = OwnerZone(spec, p) == z.index && clear_of_route_ends(p, length);
      for (int s = 0; s < segments && ok; ++s) {
        heading += UniformIn(rng, -0.5, 0.5);
        p += (length / segments) * Eigen::Vector2d(std::cos(heading), std::sin(heading));
        ok = p.x() > 0 && p.y() > 0 && p.x() < spec.size_x_m && p.y() < spec.size_y_m &&
             clear_of_route_ends(p, 0.0);
        crack.polyline_m.emplace_back(round4(p.x()), round4(p.y()));
      }
      if (!ok) continue;
      t->cracks.push_back(std::move(crack));
      ++i;
    }
  }
}

double DistanceToSegment(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                         const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double s = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (a + s * ab - p).norm();
}

// carves craters (bowl + rim, Melosh's simple-crater shape), pits (flat floor, steep walls)
// and cracks (trench of parabolic section) into the relief
void CarveNegativeFeatures(TerrainModel* t) {
  const auto& g = t->grid;
  for (const auto& c : t->craters) {
    const double R = 0.5 * c.diameter_m, reach = 2.5 * R;
    const CellRange r = CellsOf(g, c.center_m - Eigen::Vector2d::Constant(reach),
                                c.center_m + Eigen::Vector2d::Constant(reach));
    for (int iy = r.y0; iy < r.y1; ++iy)
      for (int ix = r.x0; ix < r.x1; ++ix) {
        const double d = (g.CenterOf(ix, iy) - c.center_m).norm();
        double dz = 0.0;
        if (d < R) {
          dz = -c.depth_m + (c.depth_m + c.rim_height_m) * (d / R) * (d / R);
        } else if (d < reach) {
          const double tail = std::pow(R / d, 3.0), end = std::pow(R / reach, 3.0);
          dz = c.rim_height_m * (tail - end) / (1.0 - end);
        }
        t->height_m[g.Index(ix, iy)] += static_cast<float>(dz);
      }
  }
  for (const auto& p : t->pits) {
    const double R = 0.5 * p.diameter_m;
    const CellRange r = CellsOf(g, p.center_m - Eigen::Vector2d::Constant(R),
                                p.center_m + Eigen::Vector2d::Constant(R));
    for (int iy = r.y0; iy < r.y1; ++iy)
      for (int ix = r.x0; ix < r.x1; ++ix) {
        const double d = (g.CenterOf(ix, iy) - p.center_m).norm();
        if (d >= R) continue;
        const double wall = SmoothStep((d - 0.5 * R) / (0.5 * R));
        t->height_m[g.Index(ix, iy)] -= static_cast<float>(p.depth_m * (1.0 - wall));
      }
  }
  for (const auto& c : t->cracks) {
    const double half = 0.5 * c.width_m;
    for (std::size_t s = 0; s + 1 < c.polyline_m.size(); ++s) {
      const auto& a = c.polyline_m[s];
      const auto& b = c.polyline_m[s + 1];
      const Eigen::Vector2d lo = a.cwiseMin(b) - Eigen::Vector2d::Constant(half);
      const Eigen::Vector2d hi = a.cwiseMax(b) + Eigen::Vector2d::Constant(half);
      const CellRange r = CellsOf(g, lo, hi);
      for (int iy = r.y0; iy < r.y1; ++iy)
        for (int ix = r.x0; ix < r.x1; ++ix) {
          const Eigen::Vector2d p = g.CenterOf(ix, iy);
          // a cell on two segments takes the deeper cut once
          double d = std::numeric_limits<double>::infinity();
          for (std::size_t k = 0; k + 1 < c.polyline_m.size(); ++k)
            d = std::min(d, DistanceToSegment(p, c.polyline_m[k], c.polyline_m[k + 1]));
          if (d >= half || DistanceToSegment(p, a, b) > d) continue;
          t->height_m[g.Index(ix, iy)] -=
              static_cast<float>(c.depth_m * (1.0 - (d / half) * (d / half)));
        }
    }
  }
}

void PlaceAllRocks(const SceneSpec& spec, const std::vector<ZoneView>& zones, TerrainModel* t) {
  const Eigen::Vector2d start(spec.start.x_m, spec.start.y_m);
  const double res = t->grid.resolution_m;
  // ground area owned by each zone (cells), for the coverage target
  std::vector<double> owned_cells(zones.size(), 0.0);
  for (int iy = 0; iy < t->grid.size_y; ++iy)
    for (int ix = 0; ix < t->grid.size_x; ++ix)
      owned_cells[OwnerZone(spec, t->grid.CenterOf(ix, iy)) + 1] += 1.0;
  for (const auto& z : zones) {
    if (z.rocks->coverage <= 0.0) continue;
    RockPlacementRequest req;
    req.min_m = z.min_m.cwiseMax(Eigen::Vector2d::Zero());
    req.max_m = z.max_m.cwiseMin(Eigen::Vector2d(spec.size_x_m, spec.size_y_m));
    req.target_area_m2 = z.rocks->coverage * owned_cells[z.index + 1] * res * res;
    req.allowed = [&, zi = z.index](const Eigen::Vector2d& p, double r) {
      if (p.x() - r < 0 || p.y() - r < 0 || p.x() + r > spec.size_x_m || p.y() + r > spec.size_y_m)
        return false;
      if (OwnerZone(spec, p) != zi) return false;
      if ((p - start).norm() < spec.clear_radius_m + r ||
          (p - spec.goal_m).norm() < spec.clear_radius_m + r)
        return false;
      for (const auto& pit : t->pits)
        if ((p - pit.center_m).norm() < 0.5 * pit.diameter_m + r) return false;
      for (const auto& c : t->cracks)
        for (std::size_t s = 0; s + 1 < c.polyline_m.size(); ++s)
          if (DistanceToSegment(p, c.polyline_m[s], c.polyline_m[s + 1]) < 0.5 * c.width_m + r)
            return false;
      return true;
    };
    std::mt19937_64 rng = StreamFor(spec.seed, "rocks", z.index);
    auto rocks = PlaceRocks(*z.rocks, req, t->rocks, rng);
    for (auto& rock : rocks) {
      rock.zone = z.index;
      t->rocks.push_back(std::move(rock));
    }
  }
  for (std::size_t i = 0; i < t->rocks.size(); ++i) t->rocks[i].id = static_cast<int>(i);
}

// the ground colour: regolith with large dusty patches and fine mottling, steep ground and
// the floors of pits and cracks towards darker exposed rock
void PaintAlbedo(const SceneSpec& spec, TerrainModel* t) {
  const auto& g = t->grid;
  NoiseSpec patches{4, 2.0, 0.5, 1.0 / 25.0, 1.0};
  NoiseSpec mottle{3, 2.2, 0.5, 1.0 / 1.5, 1.0};
  const FbmNoise patch_noise(patches, Mix64(spec.seed ^ 0xA1BED0ull));
  const FbmNoise mottle_noise(mottle, Mix64(spec.seed ^ 0x3077137Eull));
  const auto& a = spec.appearance;
  t->albedo_rgb.assign(static_cast<std::size_t>(g.num_cells()) * 3, 0);
  const double res = g.resolution_m;
  for (int iy = 0; iy < g.size_y; ++iy)
    for (int ix = 0; ix < g.size_x; ++ix) {
      const Eigen::Vector2d p = g.CenterOf(ix, iy);
      const int xm = std::max(ix - 1, 0), xp = std::min(ix + 1, g.size_x - 1);
      const int ym = std::max(iy - 1, 0), yp = std::min(iy + 1, g.size_y - 1);
      const double gx =
          (t->height_m[g.Index(xp, iy)] - t->height_m[g.Index(xm, iy)]) / ((xp - xm) * res + 1e-12);
      const double gy =
          (t->height_m[g.Index(ix, yp)] - t->height_m[g.Index(ix, ym)]) / ((yp - ym) * res + 1e-12);
      const double slope = std::atan(std::hypot(gx, gy));
      const double rockiness = SmoothStep((slope - 0.35) / 0.4);
      const double tone =
          1.0 + a.variation * (0.8 * patch_noise(p.x(), p.y()) + 0.5 * mottle_noise(p.x(), p.y()));
      for (int ch = 0; ch < 3; ++ch) {
        const double lin =
            tone * ((1.0 - rockiness) * a.ground_rgb[ch] + rockiness * a.rock_rgb[ch]);
        const double srgb = std::pow(std::clamp(lin, 0.0, 1.0), 1.0 / 2.2);
        t->albedo_rgb[3 * g.Index(ix, iy) + ch] =
            static_cast<std::uint8_t>(std::lround(255.0 * srgb));
      }
    }
}

}  // namespace

void QuantizeHeights(TerrainModel* t) {
  float lo = std::numeric_limits<float>::infinity(), hi = -lo;
  for (const float h : t->height_m) {
    lo = std::min(lo, h);
    hi = std::max(hi, h);
  }
  if (t->height_m.empty()) lo = hi = 0.0f;
  t->height_offset_m = lo;
  t->height_scale_m_per_count = hi > lo ? (static_cast<double>(hi) - lo) / 65535.0 : 1e-6;
  for (float& h : t->height_m) {
    const double count = std::round((h - t->height_offset_m) / t->height_scale_m_per_count);
    h = static_cast<float>(t->height_offset_m +
                           std::clamp(count, 0.0, 65535.0) * t->height_scale_m_per_count);
  }
}

TerrainModel GenerateTerrain(const SceneSpec& spec, const BaseHeights* base) {
  TerrainModel t;
  t.spec = spec;
  t.grid = {spec.resolution_m, spec.raster_size_x(), spec.raster_size_y()};
  const auto zones = Zones(spec);

  // relief, then the DEM under it
  GenerateRelief(spec, zones, &t);
  if (base) {
    ROVER_DEMAND(base->grid.size_x == t.grid.size_x && base->grid.size_y == t.grid.size_y);
    for (int i = 0; i < t.grid.num_cells(); ++i) t.height_m[i] += base->height_m[i];
    t.elevation_offset_m = base->elevation_offset_m;
  }

  // ground-truth class per cell: the owning zone's
  t.ground_class.resize(t.grid.num_cells());
  for (int iy = 0; iy < t.grid.size_y; ++iy)
    for (int ix = 0; ix < t.grid.size_x; ++ix) {
      const int owner = OwnerZone(spec, t.grid.CenterOf(ix, iy));
      t.ground_class[t.grid.Index(ix, iy)] =
          static_cast<std::uint8_t>(owner < 0 ? spec.ground_class : spec.zones[owner].ground_class);
    }

  // negative features, quantisation, then rocks draped on the final ground
  PlaceNegativeFeatures(spec, zones, &t);
  CarveNegativeFeatures(&t);
  QuantizeHeights(&t);
  PlaceAllRocks(spec, zones, &t);
  for (auto& rock : t.rocks)
    rock.center_W.z() = std::round(t.HeightAt(rock.center_W.head<2>()) * 1e4) / 1e4;
  PaintAlbedo(spec, &t);
  return t;
}

}  // namespace rover::sim
