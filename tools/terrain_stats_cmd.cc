// `rover terrain stats SCENE|DIR [--json]`: measured relief, slopes, rocks and hazards per zone.
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "nav/io/json_archive.h"
#include "sim/terrain/terrain_stats.h"
#include "tools/cli.h"
#include "tools/scene_loader.h"
#include "tools/terrain_commands.h"

namespace rover::tools {
namespace {

constexpr const char* kUsage = R"(usage: rover terrain stats SCENE|DIR [--json]

Measures a terrain, overall, for the background and for each zone: height range (and the range
of the zone's core, without the blend band of zone_blend_m / 2 at its borders), slope
distribution (mean, 95th percentile, max; degrees, from central differences of the height
raster), rock count and measured coverage (cells whose centre is under a rock footprint) beside
the requested coverage, craters, pits and cracks. A cell belongs to the last zone whose rectangle
holds its centre. SCENE is a preset name, a scene JSON or a directory written by
'rover terrain build'.

options:
  --json   print the figures as JSON instead of a table

examples:
  rover terrain stats mixed
  rover terrain stats out/rocky-2 --json > rocky-2.stats.json
)";

std::string Optional(const std::optional<double>& v, const char* format) {
  if (!v) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, format, *v);
  return buf;
}

void PrintRow(const sim::RegionStats& r) {
  char core[32] = "-";
  if (r.core_height) std::snprintf(core, sizeof core, "%.3f", r.core_height->range_m);
  std::printf(
      "%-16s %-11s %10.1f %9.3f %9.3f %8.3f %8s %6.2f %6.2f %6.2f %7d %7.4f %7s %5d %5d %5d\n",
      r.name.substr(0, 16).c_str(), r.ground_class.c_str(), r.area_m2, r.height.min_m,
      r.height.max_m, r.height.range_m, core, r.slope.mean_deg, r.slope.p95_deg, r.slope.max_deg,
      r.rock_count, r.rock_coverage, Optional(r.requested_rock_coverage, "%.4f").c_str(),
      r.crater_count, r.pit_count, r.crack_count);
}

}  // namespace

int RunTerrainStats(const std::vector<std::string>& args) {
  const ParsedArgs a = ParseArgs(args, {{"--json", false}});
  if (a.help()) {
    std::printf("%s", kUsage);
    return kExitOk;
  }
  if (a.positional().size() != 1) throw UsageError("expected one SCENE or DIR argument");
  const auto t0 = std::chrono::steady_clock::now();
  const sim::TerrainModel terrain = LoadTerrain(a.positional()[0]);
  const sim::TerrainStats stats = sim::MeasureTerrain(terrain);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  if (a.Has("--json")) {
    std::printf("%s\n", nav::io::ToJson(stats).dump(2).c_str());
    return kExitOk;
  }
  std::printf("%s: %.4g x %.4g m at %.3g m (%d x %d cells), %zu zones%s  [%.1f s]\n",
              stats.scene.c_str(), stats.size_x_m, stats.size_y_m, stats.resolution_m,
              terrain.grid.size_x, terrain.grid.size_y, stats.zones.size(),
              terrain.spec.base_dem ? ", on a DEM" : "", seconds);
  std::printf("%-16s %-11s %10s %9s %9s %8s %8s %6s %6s %6s %7s %7s %7s %5s %5s %5s\n", "region",
              "class", "area_m2", "h_min_m", "h_max_m", "range_m", "core_m", "s_mean", "s_p95",
              "s_max", "rocks", "cover", "cov_req", "crat", "pits", "crack");
  PrintRow(stats.overall);
  if (!stats.zones.empty()) {
    if (stats.background.cells > 0) PrintRow(stats.background);
    for (const auto& z : stats.zones) PrintRow(z);
  }
  std::printf(
      "heights in m above the scene datum (elevation %.2f m); core_m: height range without the "
      "blend band; slopes in degrees\n",
      terrain.elevation_offset_m);
  return kExitOk;
}

}  // namespace rover::tools
