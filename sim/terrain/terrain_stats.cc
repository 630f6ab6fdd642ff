#include "sim/terrain/terrain_stats.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "sim/demand.h"

namespace rover::sim {
namespace {

constexpr double kSlopeBinDeg = 0.01;
constexpr int kSlopeBins = static_cast<int>(90.0 / kSlopeBinDeg) + 1;

// the zone index of every cell of row iy (−1 background); later zones paint over earlier ones
void MembershipRow(const SceneSpec& spec, const RasterGeometry& grid, int iy, int* row) {
  std::fill(row, row + grid.size_x, -1);
  const double y = (iy + 0.5) * grid.resolution_m;
  for (int z = 0; z < static_cast<int>(spec.zones.size()); ++z) {
    const ZoneSpec& zone = spec.zones[z];
    if (y < zone.min_m.y() || y >= zone.max_m.y()) continue;
    // centres x = (ix + 0.5)·res in [min, max): the cells near that range, tested exactly
    const double lo = std::floor(zone.min_m.x() / grid.resolution_m - 0.5);
    const double hi = std::ceil(zone.max_m.x() / grid.resolution_m - 0.5);
    const int ix0 = static_cast<int>(std::clamp(lo, 0.0, 1.0 * grid.size_x));
    const int ix1 = static_cast<int>(std::clamp(hi, 0.0, grid.size_x - 1.0));
    for (int ix = ix0; ix <= ix1; ++ix) {
      const double x = (ix + 0.5) * grid.resolution_m;
      if (x >= zone.min_m.x() && x < zone.max_m.x()) row[ix] = z;
    }
  }
}

// clears core[ix] for the cells of row iy within half_blend of a border that shapes their
// region: zone z's border matters to cells whose membership is ≤ z (z itself or earlier/background)
void CoreRow(const SceneSpec& spec, const RasterGeometry& grid, int iy, const int* membership,
             std::uint8_t* core) {
  std::fill(core, core + grid.size_x, 1);
  const double h = 0.5 * spec.zone_blend_m;
  const double res = grid.resolution_m;
  const double y = (iy + 0.5) * res;
  for (int z = 0; z < static_cast<int>(spec.zones.size()); ++z) {
    const ZoneSpec& zone = spec.zones[z];
    if (y < zone.min_m.y() - h || y > zone.max_m.y() + h) continue;
    const int lo = std::max(0, static_cast<int>(std::floor((zone.min_m.x() - h) / res - 0.5)));
    const int hi =
        std::min(grid.size_x - 1, static_cast<int>(std::ceil((zone.max_m.x() + h) / res - 0.5)));
    for (int ix = lo; ix <= hi; ++ix) {
      if (membership[ix] > z) continue;  // a later zone covers this cell: z's border is gone
      const double x = (ix + 0.5) * res;
      const bool inside =
          x >= zone.min_m.x() && x < zone.max_m.x() && y >= zone.min_m.y() && y < zone.max_m.y();
      double distance;
      if (inside) {
        distance = std::min(
            {x - zone.min_m.x(), zone.max_m.x() - x, y - zone.min_m.y(), zone.max_m.y() - y});
      } else {
        const double dx = std::max({zone.min_m.x() - x, 0.0, x - zone.max_m.x()});
        const double dy = std::max({zone.min_m.y() - y, 0.0, y - zone.max_m.y()});
        distance = std::hypot(dx, dy);
      }
      if (distance <= h) core[ix] = 0;
    }
  }
}

// running measurements of one region
struct Accumulator {
  int cells{0};
  int core_cells{0};
  int rock_cells{0};
  double min_m{std::numeric_limits<double>::infinity()};
  double max_m{-std::numeric_limits<double>::infinity()};
  double core_min_m{std::numeric_limits<double>::infinity()};
  double core_max_m{-std::numeric_limits<double>::infinity()};
  double slope_sum_deg{0.0};
  double slope_max_deg{0.0};
  std::vector<int> slope_histogram = std::vector<int>(kSlopeBins, 0);
  int rocks{0}, craters{0}, pits{0}, cracks{0};

  void Add(double height, double slope_deg, bool is_core, bool under_rock) {
    ++cells;
    min_m = std::min(min_m, height);
    max_m = std::max(max_m, height);
    if (is_core) {
      ++core_cells;
      core_min_m = std::min(core_min_m, height);
      core_max_m = std::max(core_max_m, height);
    }
    slope_sum_deg += slope_deg;
    slope_max_deg = std::max(slope_max_deg, slope_deg);
    ++slope_histogram[std::min(kSlopeBins - 1, static_cast<int>(slope_deg / kSlopeBinDeg))];
    rock_cells += under_rock ? 1 : 0;
  }

  void Merge(const Accumulator& o) {
    cells += o.cells;
    core_cells += o.core_cells;
    rock_cells += o.rock_cells;
    min_m = std::min(min_m, o.min_m);
    max_m = std::max(max_m, o.max_m);
    core_min_m = std::min(core_min_m, o.core_min_m);
    core_max_m = std::max(core_max_m, o.core_max_m);
    slope_sum_deg += o.slope_sum_deg;
    slope_max_deg = std::max(slope_max_deg, o.slope_max_deg);
    for (int b = 0; b < kSlopeBins; ++b) slope_histogram[b] += o.slope_histogram[b];
    rocks += o.rocks;
    craters += o.craters;
    pits += o.pits;
    cracks += o.cracks;
  }

  // the 95th percentile, linear within the bin where the cumulative count reaches 95 %
  double Percentile(double q) const {
    const double target = q * cells;
    double cumulative = 0.0;
    for (int b = 0; b < kSlopeBins; ++b) {
      const double next = cumulative + slope_histogram[b];
      if (next >= target && slope_histogram[b] > 0) {
        const double f = (target - cumulative) / slope_histogram[b];
        return std::min((b + f) * kSlopeBinDeg, slope_max_deg);
      }
      cumulative = next;
    }
    return slope_max_deg;
  }

  RegionStats Finish(double cell_area_m2, bool with_core) const {
    RegionStats s;
    s.cells = cells;
    s.area_m2 = cells * cell_area_m2;
    s.core_cells = with_core ? core_cells : 0;
    if (cells > 0) {
      s.height = {min_m, max_m, max_m - min_m};
      s.slope = {slope_sum_deg / cells, Percentile(0.95), slope_max_deg};
      s.rock_coverage = static_cast<double>(rock_cells) / cells;
    }
    if (with_core && core_cells > 0)
      s.core_height = HeightRange{core_min_m, core_max_m, core_max_m - core_min_m};
    s.rock_count = rocks;
    s.crater_count = craters;
    s.pit_count = pits;
    s.crack_count = cracks;
    return s;
  }
};

// region slot of a point: zone index + 1 (0 = background); −1 outside the raster. The same rule
// as MembershipRow, for the centre of the cell holding p.
int RegionOf(const SceneSpec& spec, const RasterGeometry& grid, const Eigen::Vector2d& p) {
  const auto cell = grid.CellOf(p);
  if (!cell) return -1;
  const Eigen::Vector2d c((cell->x() + 0.5) * grid.resolution_m,
                          (cell->y() + 0.5) * grid.resolution_m);
  for (int z = static_cast<int>(spec.zones.size()) - 1; z >= 0; --z) {
    const ZoneSpec& zone = spec.zones[z];
    if (c.x() >= zone.min_m.x() && c.x() < zone.max_m.x() && c.y() >= zone.min_m.y() &&
        c.y() < zone.max_m.y())
      return z + 1;
  }
  return 0;
}

}  // namespace

std::vector<int> ZoneMembership(const SceneSpec& spec, const RasterGeometry& grid) {
  std::vector<int> out(static_cast<std::size_t>(grid.num_cells()));
  for (int iy = 0; iy < grid.size_y; ++iy)
    MembershipRow(spec, grid, iy, &out[static_cast<std::size_t>(iy) * grid.size_x]);
  return out;
}

std::vector<std::uint8_t> RockFootprintMask(const std::vector<Rock>& rocks,
                                            const RasterGeometry& grid) {
  std::vector<std::uint8_t> mask(static_cast<std::size_t>(grid.num_cells()), 0);
  const double res = grid.resolution_m;
  std::vector<Eigen::Vector2d> poly;
  for (const Rock& rock : rocks) {
    if (rock.footprint_R.size() < 3) continue;
    // footprint in the world frame
    const Eigen::Rotation2Dd R_WR(rock.yaw_rad);
    const Eigen::Vector2d c = rock.center_W.head<2>();
    poly.clear();
    double ymin = std::numeric_limits<double>::infinity(), ymax = -ymin;
    for (const auto& f : rock.footprint_R) {
      poly.push_back(c + R_WR * f);
      ymin = std::min(ymin, poly.back().y());
      ymax = std::max(ymax, poly.back().y());
    }
    // rows whose centre line crosses the polygon; per row the polygon's x-interval there
    const int iy0 = std::max(0, static_cast<int>(std::ceil(ymin / res - 0.5)));
    const int iy1 = std::min(grid.size_y - 1, static_cast<int>(std::floor(ymax / res - 0.5)));
    for (int iy = iy0; iy <= iy1; ++iy) {
      const double y = (iy + 0.5) * res;
      double xl = std::numeric_limits<double>::infinity(), xr = -xl;
      for (std::size_t i = 0; i < poly.size(); ++i) {
        const Eigen::Vector2d& a = poly[i];
        const Eigen::Vector2d& b = poly[(i + 1) % poly.size()];
        if ((a.y() - y) * (b.y() - y) > 0.0) continue;  // edge entirely above or below
        if (a.y() == b.y()) {
          xl = std::min({xl, a.x(), b.x()});
          xr = std::max({xr, a.x(), b.x()});
          continue;
        }
        const double x = a.x() + (y - a.y()) / (b.y() - a.y()) * (b.x() - a.x());
        xl = std::min(xl, x);
        xr = std::max(xr, x);
      }
      if (!(xl <= xr)) continue;
      const int ix0 = std::max(0, static_cast<int>(std::ceil(xl / res - 0.5)));
      const int ix1 = std::min(grid.size_x - 1, static_cast<int>(std::floor(xr / res - 0.5)));
      std::uint8_t* row = &mask[static_cast<std::size_t>(iy) * grid.size_x];
      for (int ix = ix0; ix <= ix1; ++ix) row[ix] = 1;
    }
  }
  return mask;
}

TerrainStats MeasureTerrain(const TerrainModel& terrain) {
  const SceneSpec& spec = terrain.spec;
  const RasterGeometry& grid = terrain.grid;
  ROVER_DEMAND(terrain.height_m.size() == static_cast<std::size_t>(grid.num_cells()));
  const int nx = grid.size_x, ny = grid.size_y;
  const int num_zones = static_cast<int>(spec.zones.size());
  const double res = grid.resolution_m;
  const std::vector<std::uint8_t> rock_mask = RockFootprintMask(terrain.rocks, grid);

  // slot 0 = background, slot z + 1 = zone z
  std::vector<Accumulator> acc(num_zones + 1);
  std::vector<int> membership(nx);
  std::vector<std::uint8_t> core(nx);
  constexpr double kDegPerRad = 180.0 / M_PI;
  for (int iy = 0; iy < ny; ++iy) {
    MembershipRow(spec, grid, iy, membership.data());
    CoreRow(spec, grid, iy, membership.data(), core.data());
    // central differences; one-sided on the raster border
    const int ym = std::max(iy - 1, 0), yp = std::min(iy + 1, ny - 1);
    const double inv_dy = 1.0 / ((yp - ym) * res);
    const float* row = &terrain.height_m[static_cast<std::size_t>(iy) * nx];
    const float* row_m = &terrain.height_m[static_cast<std::size_t>(ym) * nx];
    const float* row_p = &terrain.height_m[static_cast<std::size_t>(yp) * nx];
    const std::uint8_t* rocks = &rock_mask[static_cast<std::size_t>(iy) * nx];
    for (int ix = 0; ix < nx; ++ix) {
      const int xm = std::max(ix - 1, 0), xp = std::min(ix + 1, nx - 1);
      const double gx = (xp > xm) ? (row[xp] - row[xm]) / ((xp - xm) * res) : 0.0;
      const double gy = (yp > ym) ? (row_p[ix] - row_m[ix]) * inv_dy : 0.0;
      const double slope_deg = std::atan(std::hypot(gx, gy)) * kDegPerRad;
      acc[membership[ix] + 1].Add(row[ix], slope_deg, core[ix] != 0, rocks[ix] != 0);
    }
  }

  // rocks and hazards, attributed by the cell under their centre
  Accumulator outside;  // centres off the raster: counted overall only
  auto count = [&](const Eigen::Vector2d& p, int Accumulator::*field) {
    const int slot = RegionOf(spec, grid, p);
    (slot < 0 ? outside : acc[slot]).*field += 1;
  };
  for (const Rock& r : terrain.rocks) count(r.center_W.head<2>(), &Accumulator::rocks);
  for (const Crater& c : terrain.craters) count(c.center_m, &Accumulator::craters);
  for (const Pit& p : terrain.pits) count(p.center_m, &Accumulator::pits);
  for (const Crack& c : terrain.cracks) {
    if (c.polyline_m.empty()) {
      outside.cracks += 1;
      continue;
    }
    // midpoint along the polyline's length
    double length = 0.0;
    for (std::size_t i = 1; i < c.polyline_m.size(); ++i)
      length += (c.polyline_m[i] - c.polyline_m[i - 1]).norm();
    Eigen::Vector2d mid = c.polyline_m.front();
    double walked = 0.0;
    for (std::size_t i = 1; i < c.polyline_m.size(); ++i) {
      const double seg = (c.polyline_m[i] - c.polyline_m[i - 1]).norm();
      if (walked + seg >= 0.5 * length && seg > 0.0) {
        mid = c.polyline_m[i - 1] +
              (0.5 * length - walked) / seg * (c.polyline_m[i] - c.polyline_m[i - 1]);
        break;
      }
      walked += seg;
    }
    count(mid, &Accumulator::cracks);
  }

  // finish: per region, then the whole scene as the merge of all
  TerrainStats stats;
  stats.scene = spec.name;
  stats.size_x_m = spec.size_x_m;
  stats.size_y_m = spec.size_y_m;
  stats.resolution_m = res;
  const double cell_area = res * res;
  stats.background = acc[0].Finish(cell_area, true);
  stats.background.name = "background";
  stats.background.zone = -1;
  stats.background.ground_class = ToString(spec.ground_class);
  stats.background.requested_rock_coverage = spec.rocks.coverage;
  stats.background.requested_height_variation_m = spec.terrain.height_variation_m;
  Accumulator all = outside;
  all.Merge(acc[0]);
  for (int z = 0; z < num_zones; ++z) {
    RegionStats s = acc[z + 1].Finish(cell_area, true);
    s.name = spec.zones[z].name;
    s.zone = z;
    s.ground_class = ToString(spec.zones[z].ground_class);
    s.requested_rock_coverage = spec.zones[z].rocks.coverage;
    s.requested_height_variation_m = spec.zones[z].terrain.height_variation_m;
    stats.zones.push_back(std::move(s));
    all.Merge(acc[z + 1]);
  }
  stats.overall = all.Finish(cell_area, false);
  stats.overall.name = "overall";
  stats.overall.zone = -2;
  stats.overall.ground_class = num_zones > 0 ? "mixed" : ToString(spec.ground_class);
  if (num_zones == 0) {
    // without zones the whole scene is the background and asked for the same
    stats.overall.requested_rock_coverage = stats.background.requested_rock_coverage;
    stats.overall.requested_height_variation_m = stats.background.requested_height_variation_m;
  }
  return stats;
}

}  // namespace rover::sim
