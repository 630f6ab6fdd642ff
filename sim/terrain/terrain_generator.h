#pragma once
/// Deterministic terrain generation: SceneSpec (+ an optional real DEM) → TerrainModel.
/// The same spec and DEM give the same model, bit for bit (every random draw derives from
/// spec.seed through per-purpose streams; no global state, no threads).
#include <vector>

#include "sim/terrain/scene_spec.h"
#include "sim/terrain/terrain_model.h"

namespace rover::sim {

/// A DEM already cropped and resampled onto the scene raster (tools/dem_io.h makes it):
/// heights in metres relative to elevation_offset_m, no NaN left (no-data filled).
struct BaseHeights {
  RasterGeometry grid;
  std::vector<float> height_m;
  double elevation_offset_m{0.0};  ///< absolute elevation of height 0 (the DEM's datum)
};

/// Generates the terrain. With `base`, the DEM is the relief and the spec's noise is added on top
/// as detail (its height_variation_m is then the detail amplitude).
/// @pre spec.Validate() passed; base (when given) matches the spec's raster size (demanded).
TerrainModel GenerateTerrain(const SceneSpec& spec, const BaseHeights* base = nullptr);

}  // namespace rover::sim

namespace rover::sim {
/// Rounds heights to the 16-bit encoding (offset = min, scale = range / 65535) and records it in
/// the model; GenerateTerrain() calls it, so a model read back from heightmap.png is identical.
void QuantizeHeights(TerrainModel* terrain);
}  // namespace rover::sim
