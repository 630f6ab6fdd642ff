#include "sim/terrain/scene_spec.h"

#include <cmath>
#include <string>

#include "sim/validate.h"

namespace rover::sim {

void NoiseSpec::Validate() const {
  CheckRange("octaves", octaves, 1, 16);
  CheckRange("lacunarity", lacunarity, 1.0, 4.0);
  CheckRange("persistence", persistence, 0.05, 1.0);
  CheckRange("base_frequency_per_m", base_frequency_per_m, 1e-4, 10.0);
  CheckRange("height_variation_m", height_variation_m, 0.0, 100.0);
}

void RockSpec::Validate() const {
  CheckRange("coverage", coverage, 0.0, 0.3);
  if (law_k) CheckRange("law_k", *law_k, 0.005, 0.5);
  CheckRange("min_diameter_m", min_diameter_m, 0.05, 5.0);
  CheckRange("max_diameter_m", max_diameter_m, min_diameter_m, 10.0);
  CheckRange("min_height_ratio", min_height_ratio, 0.05, 1.5);
  CheckRange("max_height_ratio", max_height_ratio, min_height_ratio, 1.5);
  CheckRange("burial_fraction", burial_fraction, 0.05, 0.9);
  CheckRange("irregularity", irregularity, 0.0, 0.5);
  CheckRange("min_gap_m", min_gap_m, 0.0, 5.0);
}

void CraterSpec::Validate() const {
  CheckRange("count", count, 0, 10000);
  CheckRange("min_diameter_m", min_diameter_m, 0.5, 500.0);
  CheckRange("max_diameter_m", max_diameter_m, min_diameter_m, 500.0);
  CheckRange("size_exponent", size_exponent, 0.5, 4.0);
  CheckRange("depth_to_diameter", depth_to_diameter, 0.0, 0.3);
  CheckRange("rim_height_to_diameter", rim_height_to_diameter, 0.0, 0.1);
}

void HazardSpec::Validate() const {
  CheckRange("pit_count", pit_count, 0, 10000);
  CheckRange("pit_min_diameter_m", pit_min_diameter_m, 0.2, 20.0);
  CheckRange("pit_max_diameter_m", pit_max_diameter_m, pit_min_diameter_m, 20.0);
  CheckRange("pit_min_depth_m", pit_min_depth_m, 0.05, 10.0);
  CheckRange("pit_max_depth_m", pit_max_depth_m, pit_min_depth_m, 10.0);
  CheckRange("crack_count", crack_count, 0, 10000);
  CheckRange("crack_min_length_m", crack_min_length_m, 0.5, 200.0);
  CheckRange("crack_max_length_m", crack_max_length_m, crack_min_length_m, 200.0);
  CheckRange("crack_width_m", crack_width_m, 0.05, 5.0);
  CheckRange("crack_depth_m", crack_depth_m, 0.05, 10.0);
}

void ZoneSpec::Validate() const {
  CheckThat(!name.empty(), "name", "must not be empty");
  CheckThat(min_m.allFinite() && max_m.allFinite(), "min_m", "corners must be finite");
  CheckThat(max_m.x() > min_m.x() && max_m.y() > min_m.y(), "max_m",
            "must lie above and right of min_m (got min_m [" + std::to_string(min_m.x()) + ", " +
                std::to_string(min_m.y()) + "], max_m [" + std::to_string(max_m.x()) + ", " +
                std::to_string(max_m.y()) + "])");
  ValidateNested("terrain", terrain);
  ValidateNested("rocks", rocks);
  ValidateNested("craters", craters);
  ValidateNested("hazards", hazards);
}

void BaseDemSpec::Validate() const {
  CheckThat(!path.empty(), "path", "must name a GeoTIFF or PDS3 IMG file");
  for (int i = 0; i < 4; ++i) CheckRange("crop_m[" + std::to_string(i) + "]", crop_m[i], 0.0, 1e7);
  CheckThat((crop_m[2] > 0) == (crop_m[3] > 0), "crop_m",
            "W and H must both be positive, or both 0 for the whole DEM");
}

void AppearanceSpec::Validate() const {
  for (int i = 0; i < 3; ++i) {
    CheckRange("ground_rgb[" + std::to_string(i) + "]", ground_rgb[i], 0.0, 1.0);
    CheckRange("rock_rgb[" + std::to_string(i) + "]", rock_rgb[i], 0.0, 1.0);
  }
  CheckRange("variation", variation, 0.0, 0.5);
}

int SceneSpec::raster_size_x() const {
  return static_cast<int>(std::lround(size_x_m / resolution_m));
}
int SceneSpec::raster_size_y() const {
  return static_cast<int>(std::lround(size_y_m / resolution_m));
}

void SceneSpec::Validate() const {
  CheckRange("size_x_m", size_x_m, 2.0, 5000.0);
  CheckRange("size_y_m", size_y_m, 2.0, 5000.0);
  CheckRange("resolution_m", resolution_m, 0.02, 5.0);
  CheckThat(static_cast<double>(raster_size_x()) * raster_size_y() <= 4e8, "resolution_m",
            "the raster would exceed 400 M cells (" + std::to_string(raster_size_x()) + " x " +
                std::to_string(raster_size_y()) + "); use a coarser resolution");
  CheckThat(raster_size_x() >= 8 && raster_size_y() >= 8, "resolution_m",
            "the raster must be at least 8 x 8 cells");
  CheckRange("gravity_mps2", gravity_mps2, 0.1, 30.0);
  ValidateNested("terrain", terrain);
  ValidateNested("rocks", rocks);
  ValidateNested("craters", craters);
  ValidateNested("hazards", hazards);
  CheckRange("zone_blend_m", zone_blend_m, 0.0, 100.0);
  for (std::size_t i = 0; i < zones.size(); ++i)
    ValidateNested("zones[" + std::to_string(i) + "]", zones[i]);
  if (base_dem) ValidateNested("base_dem", *base_dem);
  ValidateNested("appearance", appearance);
  auto inside = [&](const std::string& field, double x, double y) {
    CheckRange(field + ".x", x, 0.0, size_x_m);
    CheckRange(field + ".y", y, 0.0, size_y_m);
  };
  inside("start", start.x_m, start.y_m);
  CheckThat(std::isfinite(start.yaw_rad), "start.yaw_rad", "must be finite");
  inside("goal_m", goal_m.x(), goal_m.y());
  for (std::size_t i = 0; i < waypoints_m.size(); ++i)
    inside("waypoints_m[" + std::to_string(i) + "]", waypoints_m[i].x(), waypoints_m[i].y());
  for (std::size_t i = 0; i < survey_poses.size(); ++i)
    inside("survey_poses[" + std::to_string(i) + "]", survey_poses[i].x_m, survey_poses[i].y_m);
  CheckRange("clear_radius_m", clear_radius_m, 0.0, 100.0);
}

}  // namespace rover::sim
