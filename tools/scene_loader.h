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

/// The cache directory: $ROVER_CACHE_DIR, else $XDG_CACHE_HOME/rovernav/scenes, else
/// ~/.cache/rovernav/scenes.
std::filesystem::path SceneCacheDir();

/// The cache key of a spec: a hash of the generator version, the resolved spec and the DEM bytes.
std::string SceneCacheKey(const sim::SceneSpec& spec);

/// Generates a terrain from a validated spec, reading its base DEM when it has one.
sim::TerrainModel GenerateSceneTerrain(const sim::SceneSpec& spec);

/// The terrain's height raster as a nav::GridMap with layers "elevation_m" and "ground_class"
/// (the same geometry: origin (0, 0), the scene's resolution).
nav::GridMap TerrainToGridMap(const sim::TerrainModel& terrain);

}  // namespace rover::tools
