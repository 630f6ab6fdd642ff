#pragma once
/// Resolving a SCENE argument to a TerrainModel. A SCENE is any of:
///  - a preset name ("mixed", "rocky-2", …): assets/scenes/<name>.json;
///  - a path to a scene JSON;
///  - a directory written by `rover terrain build` (holds scene.resolved.json and the rasters).
/// Presets and JSON scenes are generated once and cached under $ROVER_CACHE_DIR (default
/// ~/.cache/rovernav/scenes), keyed by a hash of the resolved spec (and the DEM bytes), so that
/// other commands can take a preset name without regenerating it.
#include <filesystem>
#include <string>

#include "nav/grid_map.h"
#include "sim/terrain/scene_spec.h"
#include "sim/terrain/terrain_model.h"

namespace rover::tools {

/// Where assets live: $ROVER_ASSETS_DIR, else the source tree's assets/ (compiled in).
std::filesystem::path AssetsDir();

/// Reads and validates a scene spec from a preset name or JSON path: zone sub-objects start from
/// the scene's own values; base_dem.path is made absolute relative to the scene file.
/// @throws std::invalid_argument / std::runtime_error "file: field: what is wrong".
sim::SceneSpec LoadSceneSpec(const std::string& scene);

/// The terrain for a SCENE argument (see above), from the cache when present.
/// @throws as LoadSceneSpec, and "dir: …" for a damaged build directory.
sim::TerrainModel LoadTerrain(const std::string& scene);

/// Writes a terrain's files into `dir` (which must exist): heightmap.png + heightmap.json,
/// classes.png, albedo.png, rocks.json, hazards.json, scene.resolved.json.
void WriteTerrainFiles(const sim::TerrainModel& terrain, const std::filesystem::path& dir);

/// Reads the files WriteTerrainFiles() wrote. @throws std::runtime_error naming the file.
sim::TerrainModel ReadTerrainFiles(const std::filesystem::path& dir);

/// The terrain's height raster as a nav::GridMap with layers "elevation_m" and "ground_class"
/// (the same geometry: origin (0, 0), the scene's resolution).
nav::GridMap TerrainToGridMap(const sim::TerrainModel& terrain);

}  // namespace rover::tools
