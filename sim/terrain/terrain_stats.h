#pragma once
/// Measurements of a generated terrain, overall and per zone: what `rover terrain stats` prints
/// and what the generator's acceptance figures (coverage within ±15 %, relief within ±5 %) are
/// checked against. Pure functions of a TerrainModel: everything is measured on the rasters and
/// the rock/hazard lists, nothing is copied from the spec except the requested values shown
/// beside the measured ones.
///
/// Zone membership: a cell belongs to the last zone (in SceneSpec::zones order) whose rectangle
/// [min_m, max_m) holds its centre, else to the scene background. The "core" of a region is its
/// cells farther than zone_blend_m / 2 from every zone border that shapes it (its own rectangle's
/// border and those of later zones; for the background, every zone's), i.e. without the blend
/// band.
///
/// Slopes: central differences of the height raster (one-sided at the raster border),
/// slope = atan(|∇h|), in degrees. The 95th percentile comes from a 0.01° histogram (exact to
/// that bin width).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "sim/terrain/scene_spec.h"
#include "sim/terrain/terrain_model.h"

namespace rover::sim {

/// Heights measured over a set of cells. All zero when the set is empty.
struct HeightRange {
  double min_m{0.0};
  double max_m{0.0};
  double range_m{0.0};  ///< max − min

  template <class A>
  void Serialize(A* a) {
    a->Visit("min_m", &min_m);
    a->Visit("max_m", &max_m);
    a->Visit("range_m", &range_m);
  }
};

/// Slope distribution over a set of cells, degrees. All zero when the set is empty.
struct SlopeStats {
  double mean_deg{0.0};
  double p95_deg{0.0};  ///< 95 % of the cells are at most this steep (±0.01°)
  double max_deg{0.0};

  template <class A>
  void Serialize(A* a) {
    a->Visit("mean_deg", &mean_deg);
    a->Visit("p95_deg", &p95_deg);
    a->Visit("max_deg", &max_deg);
  }
};

/// One region: a zone, the background or the whole scene.
struct RegionStats {
  std::string name;          ///< zone name; "background" or "overall" for the other two
  int zone{-1};              ///< index into SceneSpec::zones; −1 background; −2 overall
  std::string ground_class;  ///< "flat" | "rocky" | "challenging"; "mixed" for overall
  int cells{0};              ///< raster cells in the region
  double area_m2{0.0};
  HeightRange height;
  std::optional<HeightRange> core_height;  ///< without the blend band; null: no core cells/overall
  int core_cells{0};
  SlopeStats slope;
  int rock_count{0};          ///< rocks whose centre lies in the region
  double rock_coverage{0.0};  ///< fraction of the region's cells whose centre is under a rock
  int crater_count{0};        ///< by centre
  int pit_count{0};           ///< by centre
  int crack_count{0};         ///< by the midpoint of the crack's polyline
  /// What the spec asked for, for comparison (null for overall when the scene has zones).
  std::optional<double> requested_rock_coverage;
  std::optional<double> requested_height_variation_m;

  template <class A>
  void Serialize(A* a) {
    a->Visit("name", &name);
    a->Visit("zone", &zone);
    a->Visit("ground_class", &ground_class);
    a->Visit("cells", &cells);
    a->Visit("area_m2", &area_m2);
    a->Visit("height", &height);
    a->Visit("core_height", &core_height);
    a->Visit("core_cells", &core_cells);
    a->Visit("slope", &slope);
    a->Visit("rock_count", &rock_count);
    a->Visit("rock_coverage", &rock_coverage);
    a->Visit("crater_count", &crater_count);
    a->Visit("pit_count", &pit_count);
    a->Visit("crack_count", &crack_count);
    a->Visit("requested_rock_coverage", &requested_rock_coverage);
    a->Visit("requested_height_variation_m", &requested_height_variation_m);
  }
};

struct TerrainStats {
  std::string scene;  ///< spec.name
  double size_x_m{0.0};
  double size_y_m{0.0};
  double resolution_m{0.0};
  RegionStats overall;
  RegionStats background;
  std::vector<RegionStats> zones;  ///< one per SceneSpec::zones entry, same order

  template <class A>
  void Serialize(A* a) {
    a->Visit("scene", &scene);
    a->Visit("size_x_m", &size_x_m);
    a->Visit("size_y_m", &size_y_m);
    a->Visit("resolution_m", &resolution_m);
    a->Visit("overall", &overall);
    a->Visit("background", &background);
    a->Visit("zones", &zones);
  }
};

/// Zone index of every cell (see the header comment): −1 background. Row-major as the model's
/// rasters.
std::vector<int> ZoneMembership(const SceneSpec& spec, const RasterGeometry& grid);

/// 1 for every cell whose centre lies inside some rock's footprint polygon (footprint_R rotated
/// by yaw_rad about center_W), else 0. Scan-converted per rock over its bounding rows only.
std::vector<std::uint8_t> RockFootprintMask(const std::vector<Rock>& rocks,
                                            const RasterGeometry& grid);

/// Measures the terrain. @pre terrain.height_m has grid.num_cells() samples (demanded).
TerrainStats MeasureTerrain(const TerrainModel& terrain);

}  // namespace rover::sim
