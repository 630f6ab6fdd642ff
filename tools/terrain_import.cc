// `rover terrain import DEM --out SCENE.json`: a scene on a real DEM (GeoTIFF, PDS3 IMG, ...).
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "nav/io/json_archive.h"
#include "sim/terrain/scene_spec.h"
#include "tools/atomic_file.h"
#include "tools/cli.h"
#include "tools/dem_io.h"
#include "tools/terrain_commands.h"

namespace rover::tools {
namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage = R"(usage: rover terrain import DEM --out SCENE.json [options]

Writes a scene JSON whose relief is a real DEM (GeoTIFF, PDS3 IMG or anything else GDAL reads,
in projection metres; NoData posts are filled from their neighbours). The DEM is cropped,
resampled bicubically to the scene raster when the scene is built, optionally with fine noise
detail and rocks on top. The scene's origin is the crop's south-west corner, north up; start and
goal lie along the longer axis. The DEM is named by its absolute path.

options:
  --out SCENE.json       the scene file to write (atomically)
  --crop X0,Y0,W,H       metres from the DEM's upper-left corner (default: the whole DEM)
  --resolution M         scene raster cell size, 0.02..5 m (default 0.1)
  --detail-m H           peak-to-peak amplitude of fBm noise added on top, 0..100 m (default 0)
  --detail-wavelength-m L  wavelength of the detail's first octave, 0.2..1000 m (default 2)
  --rock-coverage C      fraction of the ground covered by rocks, 0..0.3 (default 0)
  --class CLASS          ground-truth class of the ground: flat, rocky, challenging (default flat)
  --gravity G            m/s^2, 0.1..30 (default 3.71, Mars; the Moon is 1.62)
  --name NAME            scene name (default: the output file's stem)
  --seed N               random seed of the detail and the rocks (default 1)

examples:
  rover terrain import ../shared/data/real/gale_crater_1m_dem.tif --out gale.json \
      --crop 20,20,300,300 --rock-coverage 0.03 --detail-m 0.05
  rover terrain import ../shared/data/real/moon_shoemaker_5m_dem.tif --out moon.json \
      --crop 300,300,400,200 --gravity 1.62
)";

std::string Num(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

double Ranged(const ParsedArgs& a, const std::string& flag, double fallback, double lo, double hi) {
  const double v = a.GetDouble(flag, fallback);
  if (!(v >= lo && v <= hi))
    throw UsageError(flag + ": must be in [" + Num(lo) + ", " + Num(hi) + "], got " + Num(v));
  return v;
}

}  // namespace

int RunTerrainImport(const std::vector<std::string>& args) {
  const ParsedArgs a = ParseArgs(args, {{"--out"},
                                        {"--crop"},
                                        {"--resolution"},
                                        {"--detail-m"},
                                        {"--detail-wavelength-m"},
                                        {"--rock-coverage"},
                                        {"--class"},
                                        {"--gravity"},
                                        {"--name"},
                                        {"--seed"}});
  if (a.help()) {
    std::printf("%s", kUsage);
    return kExitOk;
  }
  if (a.positional().size() != 1) throw UsageError("expected one DEM argument");
  const std::string dem_path = a.positional()[0];
  const std::string out = a.Require("--out");
  if (fs::path(out).extension() != ".json")
    throw UsageError("--out: " + out + ": the scene file must end in .json");

  // flags, each checked against its range before anything is read
  const double resolution = Ranged(a, "--resolution", 0.1, 0.02, 5.0);
  const double detail_m = Ranged(a, "--detail-m", 0.0, 0.0, 100.0);
  const double wavelength_m = Ranged(a, "--detail-wavelength-m", 2.0, 0.2, 1000.0);
  const double coverage = Ranged(a, "--rock-coverage", 0.0, 0.0, 0.3);
  const double gravity = Ranged(a, "--gravity", 3.71, 0.1, 30.0);
  const int seed = a.GetInt("--seed", 1);
  if (seed < 0) throw UsageError("--seed: must be >= 0, got " + std::to_string(seed));
  sim::GroundClass ground_class = sim::GroundClass::kFlat;
  if (const auto c = a.Get("--class")) {
    bool known = false;
    for (const auto& [value, name] : sim::kGroundClassNames) {
      if (*c != name) continue;
      ground_class = value;
      known = true;
    }
    if (!known) throw UsageError("--class: expected flat, rocky or challenging, got '" + *c + "'");
  }

  // the DEM and the crop
  const auto t0 = std::chrono::steady_clock::now();
  const DemInfo info = ReadDemInfo(dem_path);
  const double extent_x = info.width_px * info.pixel_size_x_m;
  const double extent_y = info.height_px * info.pixel_size_y_m;
  std::array<double, 4> crop{0.0, 0.0, extent_x, extent_y};
  if (const auto c = a.GetNumbers("--crop", 4)) {
    crop = {(*c)[0], (*c)[1], (*c)[2], (*c)[3]};
    const double tol = 1e-6 * std::max(extent_x, extent_y);
    if (crop[0] < 0 || crop[1] < 0 || !(crop[2] > 0) || !(crop[3] > 0) ||
        crop[0] + crop[2] > extent_x + tol || crop[1] + crop[3] > extent_y + tol)
      throw UsageError("--crop: [" + Num(crop[0]) + ", " + Num(crop[1]) + ", " + Num(crop[2]) +
                       ", " + Num(crop[3]) + "] is not inside " + dem_path + " (" + Num(extent_x) +
                       " x " + Num(extent_y) + " m); allowed: X0, Y0 >= 0, W, H > 0, X0 + W <= " +
                       Num(extent_x) + ", Y0 + H <= " + Num(extent_y));
  }

  // the scene: its size is the crop's, whole cells only (never beyond the crop)
  sim::SceneSpec spec;
  spec.name = a.GetOr("--name", fs::path(out).stem().string());
  spec.resolution_m = resolution;
  spec.size_x_m = std::floor(crop[2] / resolution + 1e-9) * resolution;
  spec.size_y_m = std::floor(crop[3] / resolution + 1e-9) * resolution;
  spec.seed = static_cast<std::uint64_t>(seed);
  spec.gravity_mps2 = gravity;
  spec.ground_class = ground_class;
  spec.description = "Imported from " + fs::path(dem_path).filename().string() + " (" +
                     info.driver + ", " + std::to_string(info.width_px) + " x " +
                     std::to_string(info.height_px) + " posts at " + Num(info.pixel_size_x_m) +
                     " m), crop [" + Num(crop[0]) + ", " + Num(crop[1]) + ", " + Num(crop[2]) +
                     ", " + Num(crop[3]) + "] m from its upper-left corner";
  spec.terrain.height_variation_m = detail_m;
  spec.terrain.base_frequency_per_m = 1.0 / wavelength_m;
  spec.terrain.octaves = 3;
  spec.rocks.coverage = coverage;
  sim::BaseDemSpec base;
  base.path = fs::absolute(dem_path).lexically_normal().string();
  base.crop_m = crop;
  spec.base_dem = base;

  // start and goal along the longer axis, clear of the edges
  const bool along_x = spec.size_x_m >= spec.size_y_m;
  const double length = along_x ? spec.size_x_m : spec.size_y_m;
  const double margin = std::min(std::max(spec.clear_radius_m + 1.0, 0.05 * length), 0.25 * length);
  if (along_x) {
    spec.start = {margin, 0.5 * spec.size_y_m, 0.0};
    spec.goal_m = {spec.size_x_m - margin, 0.5 * spec.size_y_m};
  } else {
    spec.start = {0.5 * spec.size_x_m, margin, M_PI / 2};
    spec.goal_m = {0.5 * spec.size_x_m, spec.size_y_m - margin};
  }
  try {
    spec.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(out + ": " + e.what());
  }

  // read the crop now, so that a DEM without data there fails here and not at build time
  const sim::BaseHeights heights = LoadBaseDem(base, spec);
  const auto [lo, hi] = std::minmax_element(heights.height_m.begin(), heights.height_m.end());

  WriteFileAtomic(out, nav::io::ToJson(spec).dump(2) + "\n");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf(
      "%s: %s %d x %d posts at %g m, elevations %.2f .. %.2f m, %.2f %% NoData\n"
      "scene %s: %g x %g m at %g m (%d x %d cells), crop elevations %.2f .. %.2f m (relief %.2f "
      "m), detail %g m, rock coverage %g  [%.1f s]\n  -> %s\n",
      dem_path.c_str(), info.driver.c_str(), info.width_px, info.height_px, info.pixel_size_x_m,
      info.min_elevation_m, info.max_elevation_m, 100.0 * info.nodata_fraction, spec.name.c_str(),
      spec.size_x_m, spec.size_y_m, spec.resolution_m, spec.raster_size_x(), spec.raster_size_y(),
      heights.elevation_offset_m + *lo, heights.elevation_offset_m + *hi, *hi - *lo, detail_m,
      coverage, seconds, out.c_str());
  return kExitOk;
}

}  // namespace rover::tools
