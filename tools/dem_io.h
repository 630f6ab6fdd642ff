#pragma once
/// Reading real DEMs (GeoTIFF, PDS3 IMG, anything GDAL reads) for scenes built on them.
#include <string>

#include "sim/terrain/scene_spec.h"
#include "sim/terrain/terrain_generator.h"

namespace rover::tools {

/// Facts about a DEM file as GDAL reports them.
struct DemInfo {
  std::string path;
  std::string driver;         ///< "GTiff", "PDS", …
  int width_px{0};
  int height_px{0};
  double pixel_size_x_m{0.0};  ///< projection metres per pixel (absolute value)
  double pixel_size_y_m{0.0};
  double min_elevation_m{0.0};  ///< over valid posts
  double max_elevation_m{0.0};
  double nodata_fraction{0.0};
  std::string projection_wkt;
};

/// @throws std::runtime_error "path: GDAL cannot read this file (...)".
DemInfo ReadDemInfo(const std::string& path);

/// Reads `dem.path`, crops dem.crop_m (metres from the upper-left corner; 0 size = whole DEM),
/// resamples bicubically onto the scene raster (spec.resolution_m, size from the spec), fills
/// no-data posts from their neighbours, and subtracts the minimum (kept in elevation_offset_m).
/// Row order: the result's iy grows north (the DEM's first row is its northern edge).
/// @throws std::runtime_error naming the file for unreadable DEMs, a crop outside the DEM, or a
/// crop with no valid post.
sim::BaseHeights LoadBaseDem(const sim::BaseDemSpec& dem, const sim::SceneSpec& spec);

}  // namespace rover::tools
