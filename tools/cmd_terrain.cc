// `rover terrain build|preview|stats|import`: terrain authoring.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "tools/atomic_file.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/scene_loader.h"
#include "tools/terrain_commands.h"
#include "tools/terrain_files.h"

namespace rover::tools {
namespace {

constexpr const char* kTerrainUsage = R"(usage: rover terrain <subcommand> [options]

Terrain authoring. A SCENE is a preset name (assets/scenes/<name>.json), a scene JSON file, or a
directory written by 'rover terrain build'.

subcommands:
  build SCENE --out DIR            generate the scene's rasters, rocks and hazards into DIR
  preview SCENE|DIR --out FILE.png hillshade overview with rocks, hazards, zones and the route
  stats SCENE|DIR [--json]         measured relief, slopes, rock coverage and hazards per zone
  import DEM --out SCENE.json      a scene on a real DEM (GeoTIFF or PDS3 IMG, through GDAL)

examples:
  rover terrain build mixed --out out/mixed
  rover terrain preview out/mixed --out out/mixed.png
  rover terrain stats rocky-2 --json
  rover terrain import ../shared/data/real/gale_crater_1m_dem.tif --out gale.json --crop 20,20,300,300
)";

constexpr const char* kBuildUsage = R"(usage: rover terrain build SCENE --out DIR

Generates a scene deterministically and writes (same spec -> byte-identical files):
  heightmap.png + heightmap.json   16-bit heights and their encoding (metres per count, offset)
  classes.png                      ground-truth class per cell: 0 flat, 1 rocky, 2 challenging
  albedo.png                       ground colour for the camera
  rocks.json, hazards.json         rocks (centre, size, yaw, convex hull), craters, pits, cracks
  scene.resolved.json              the full specification with every default written out
DIR is written atomically: it appears complete or not at all.

example:
  rover terrain build rocky-2 --out out/rocky-2
)";

struct TerrainSubcommand {
  const char* name;
  CommandFn run;
};

// the subcommands of `rover terrain`
const std::vector<TerrainSubcommand>& TerrainSubcommands() {
  static const std::vector<TerrainSubcommand> subs = {
      {"build", RunTerrainBuild},
      {"preview", RunTerrainPreview},
      {"stats", RunTerrainStats},
      {"import", RunTerrainImport},
  };
  return subs;
}

}  // namespace

int RunTerrainBuild(const std::vector<std::string>& args) {
  const ParsedArgs a = ParseArgs(args, {{"--out"}});
  if (a.help()) {
    std::printf("%s", kBuildUsage);
    return kExitOk;
  }
  if (a.positional().size() != 1) throw UsageError("expected one SCENE argument");
  const std::string out = a.Require("--out");
  const auto t0 = std::chrono::steady_clock::now();
  const sim::TerrainModel terrain = LoadTerrain(a.positional()[0]);
  StagedDirectory staged(out);
  WriteTerrainFiles(terrain, staged.path());
  staged.Commit();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "%s: %d x %d cells at %.3g m, %zu rocks, %zu craters, %zu pits, %zu cracks (%.1f s)\n  -> "
      "%s\n",
      terrain.spec.name.c_str(), terrain.grid.size_x, terrain.grid.size_y,
      terrain.grid.resolution_m, terrain.rocks.size(), terrain.craters.size(), terrain.pits.size(),
      terrain.cracks.size(), seconds, out.c_str());
  return kExitOk;
}

int RunTerrain(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::printf("%s", kTerrainUsage);
    return args.empty() ? kExitUsage : kExitOk;
  }
  for (const auto& s : TerrainSubcommands())
    if (args[0] == s.name) return s.run(std::vector<std::string>(args.begin() + 1, args.end()));
  throw UsageError("unknown subcommand '" + args[0] + "' (build, preview, stats, import)");
}

}  // namespace rover::tools
