#pragma once
/// The files of a built scene (`rover terrain build SCENE --out DIR`), all north-up images:
///   heightmap.png       16-bit grey; height_m = offset_m + count × metres_per_count
///   heightmap.json      metres_per_count, offset_m, resolution_m, origin_m, size,
///   elevation_offset_m classes.png         8-bit grey, ground-truth class per cell: 0 flat, 1
///   rocky, 2 challenging albedo.png          8-bit sRGB ground colour for the renderer (rocks not
///   painted in) rocks.json          per rock: id, centre, diameter, height, buried depth, yaw,
///   zone, hull
///                       vertices and footprint polygon in the rock frame
///   hazards.json        craters, pits, cracks
///   scene.resolved.json the full specification, every default written out
/// Image row 0 is the northern edge (y = size_y_m); raster row iy = size_y − 1 − image row.
#include <filesystem>

#include "sim/terrain/terrain_model.h"

namespace rover::tools {

/// Writes the files into `dir` (which must exist). Same terrain → byte-identical files.
void WriteTerrainFiles(const sim::TerrainModel& terrain, const std::filesystem::path& dir);

/// Reads what WriteTerrainFiles() wrote; the result equals the terrain that was written.
/// @throws std::runtime_error naming the file and what is wrong with it.
sim::TerrainModel ReadTerrainFiles(const std::filesystem::path& dir);

/// True when `dir` looks like a built scene (holds scene.resolved.json and heightmap.png).
bool IsTerrainDir(const std::filesystem::path& dir);

}  // namespace rover::tools
