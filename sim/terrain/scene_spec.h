#pragma once
/// The scene specification: the single source of a terrain (assets/scenes/<name>.json). Every
/// raster, rock and hazard is generated from it deterministically (sim/terrain/terrain_generator.h).
///
/// Frame: the scene frame is the world frame W (ENU). The scene covers [0, size_x_m] ×
/// [0, size_y_m]; heights are metres above an arbitrary datum (a DEM's absolute elevation is
/// TerrainModel::elevation_offset_m + height).
///
/// Each struct lists its fields once in Serialize (JSON binding in tools/ through
/// nav/io/json_archive.h) and checks them in Validate(), which throws std::invalid_argument
/// "field: must be in [lo, hi], got v".
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace rover::sim {

/// Ground-truth terrain class of a zone. Raster values (classes.png): 0 flat, 1 rocky,
/// 2 challenging. (nav::TerrainClass has the same values; sim/ may not include nav/.)
enum class GroundClass { kFlat = 0, kRocky = 1, kChallenging = 2 };
inline constexpr std::array<std::pair<GroundClass, const char*>, 3> kGroundClassNames{{
    {GroundClass::kFlat, "flat"},
    {GroundClass::kRocky, "rocky"},
    {GroundClass::kChallenging, "challenging"},
}};
inline constexpr const auto& EnumNames(GroundClass) { return kGroundClassNames; }
inline const char* ToString(GroundClass c) { return kGroundClassNames[static_cast<int>(c)].second; }

/// Perlin fBm relief. The noise is normalised over its zone and mapped to
/// [0, height_variation_m], as the paper maps grey values 0–255 to a height range.
struct NoiseSpec {
  int octaves{3};                    ///< number of fBm octaves, 1..16
  double lacunarity{2.0};            ///< frequency ratio between octaves, 1..4 (the paper uses 1–2)
  double persistence{0.5};           ///< amplitude ratio between octaves, 0.05..1
  double base_frequency_per_m{1.0 / 35.0};  ///< frequency of the first octave (1/wavelength), 1/m
  double height_variation_m{0.2};    ///< peak-to-peak relief of the zone, 0..100 m

  template <class A>
  void Serialize(A* a) {
    a->Visit("octaves", &octaves);
    a->Visit("lacunarity", &lacunarity);
    a->Visit("persistence", &persistence);
    a->Visit("base_frequency_per_m", &base_frequency_per_m);
    a->Visit("height_variation_m", &height_variation_m);
  }
  void Validate() const;
};

/// Rocks: a Golombek–Rapp size–frequency law, F_k(D) = k·exp(−q(k)·D), q(k) = 1.79 + 0.152/k,
/// where F_k(D) is the cumulative fractional area covered by rocks of diameter ≥ D. Diameters
/// are drawn from the law clipped to [min_diameter_m, max_diameter_m] and rocks are placed (no
/// overlap, largest first) until their footprints cover `coverage` of the zone's ground.
struct RockSpec {
  double coverage{0.0};           ///< fraction of ground area covered by rock footprints, 0..0.3
  std::optional<double> law_k;    ///< k of the law; null = use `coverage` (typical Mars sites 0.02–0.2)
  double min_diameter_m{0.15};    ///< smallest footprint diameter placed, 0.05..5 m
  double max_diameter_m{2.0};     ///< largest footprint diameter placed, up to 10 m
  double min_height_ratio{0.35};  ///< visible height / diameter, lower bound, 0.05..1.5
  double max_height_ratio{0.65};  ///< visible height / diameter, upper bound
  double burial_fraction{0.3};    ///< fraction of each rock's total height below ground, 0.05..0.9
  double irregularity{0.25};      ///< radial shape perturbation, 0 (ellipsoid) .. 0.5
  double min_gap_m{0.05};         ///< minimum clear gap between two rock footprints

  template <class A>
  void Serialize(A* a) {
    a->Visit("coverage", &coverage);
    a->Visit("law_k", &law_k);
    a->Visit("min_diameter_m", &min_diameter_m);
    a->Visit("max_diameter_m", &max_diameter_m);
    a->Visit("min_height_ratio", &min_height_ratio);
    a->Visit("max_height_ratio", &max_height_ratio);
    a->Visit("burial_fraction", &burial_fraction);
    a->Visit("irregularity", &irregularity);
    a->Visit("min_gap_m", &min_gap_m);
  }
  void Validate() const;
};

/// Craters with a bowl profile and a raised rim; diameters from a cumulative power law
/// N(≥D) ∝ D^−size_exponent clipped to [min_diameter_m, max_diameter_m].
struct CraterSpec {
  int count{0};                       ///< number of craters in the zone, 0..10000
  double min_diameter_m{3.0};         ///< 0.5..500 m
  double max_diameter_m{12.0};
  double size_exponent{2.0};          ///< b of N(≥D) ∝ D^−b, 0.5..4
  double depth_to_diameter{0.12};     ///< bowl depth / diameter, 0..0.3 (fresh simple craters ~0.2)
  double rim_height_to_diameter{0.03};  ///< rim height / diameter, 0..0.1

  template <class A>
  void Serialize(A* a) {
    a->Visit("count", &count);
    a->Visit("min_diameter_m", &min_diameter_m);
    a->Visit("max_diameter_m", &max_diameter_m);
    a->Visit("size_exponent", &size_exponent);
    a->Visit("depth_to_diameter", &depth_to_diameter);
    a->Visit("rim_height_to_diameter", &rim_height_to_diameter);
  }
  void Validate() const;
};

/// Negative hazards: pits (round, steep-walled) and cracks (narrow trenches along a polyline).
struct HazardSpec {
  int pit_count{0};                 ///< 0..10000
  double pit_min_diameter_m{0.8};   ///< 0.2..20 m
  double pit_max_diameter_m{2.0};
  double pit_min_depth_m{0.3};      ///< 0.05..10 m
  double pit_max_depth_m{0.8};
  int crack_count{0};               ///< 0..10000
  double crack_min_length_m{3.0};   ///< 0.5..200 m
  double crack_max_length_m{8.0};
  double crack_width_m{0.4};        ///< 0.05..5 m
  double crack_depth_m{0.5};        ///< 0.05..10 m

  template <class A>
  void Serialize(A* a) {
    a->Visit("pit_count", &pit_count);
    a->Visit("pit_min_diameter_m", &pit_min_diameter_m);
    a->Visit("pit_max_diameter_m", &pit_max_diameter_m);
    a->Visit("pit_min_depth_m", &pit_min_depth_m);
    a->Visit("pit_max_depth_m", &pit_max_depth_m);
    a->Visit("crack_count", &crack_count);
    a->Visit("crack_min_length_m", &crack_min_length_m);
    a->Visit("crack_max_length_m", &crack_max_length_m);
    a->Visit("crack_width_m", &crack_width_m);
    a->Visit("crack_depth_m", &crack_depth_m);
  }
  void Validate() const;
};

/// A rectangular region with its own relief, rocks and hazards and a ground-truth class. Zones
/// blend into their surroundings over the scene's zone_blend_m. In JSON a zone's "terrain",
/// "rocks", "craters" and "hazards" objects start from the scene's own values (keys given
/// override them).
struct ZoneSpec {
  std::string name;
  GroundClass ground_class{GroundClass::kFlat};
  Eigen::Vector2d min_m{0.0, 0.0};   ///< lower-left corner in the scene frame
  Eigen::Vector2d max_m{0.0, 0.0};   ///< upper-right corner
  NoiseSpec terrain;
  RockSpec rocks;
  CraterSpec craters;
  HazardSpec hazards;

  template <class A>
  void Serialize(A* a) {
    a->Visit("name", &name);
    a->Visit("ground_class", &ground_class);
    a->Visit("min_m", &min_m);
    a->Visit("max_m", &max_m);
    a->Visit("terrain", &terrain);
    a->Visit("rocks", &rocks);
    a->Visit("craters", &craters);
    a->Visit("hazards", &hazards);
  }
  void Validate() const;
};

/// A real DEM under the scene: read through GDAL (tools/), cropped, resampled (bicubic) to the
/// scene raster; noise detail and rocks are added on top.
struct BaseDemSpec {
  std::string path;                   ///< GeoTIFF or PDS3 IMG; relative paths are relative to the scene file
  std::array<double, 4> crop_m{0, 0, 0, 0};  ///< X0, Y0, W, H in metres from the DEM's upper-left corner; W = H = 0: whole DEM

  template <class A>
  void Serialize(A* a) {
    a->Visit("path", &path);
    a->Visit("crop_m", &crop_m);
  }
  void Validate() const;
};

/// Ground and rock colours for the albedo texture the camera renders (linear RGB, 0..1).
struct AppearanceSpec {
  Eigen::Vector3d ground_rgb{0.62, 0.42, 0.28};  ///< Mars regolith, butterscotch
  Eigen::Vector3d rock_rgb{0.36, 0.28, 0.23};    ///< darker basaltic rock
  double variation{0.12};                        ///< relative albedo variation, 0..0.5

  template <class A>
  void Serialize(A* a) {
    a->Visit("ground_rgb", &ground_rgb);
    a->Visit("rock_rgb", &rock_rgb);
    a->Visit("variation", &variation);
  }
  void Validate() const;
};

/// A pose on the scene: position (m) and heading (rad, about +z from +x).
struct Pose2Spec {
  double x_m{0.0};
  double y_m{0.0};
  double yaw_rad{0.0};

  template <class A>
  void Serialize(A* a) {
    a->Visit("x_m", &x_m);
    a->Visit("y_m", &y_m);
    a->Visit("yaw_rad", &yaw_rad);
  }
};

struct SceneSpec {
  std::string name;
  std::string description;
  double size_x_m{60.0};          ///< extent east, 2..5000 m
  double size_y_m{60.0};          ///< extent north, 2..5000 m
  double resolution_m{0.1};       ///< raster cell size, 0.02..5 m
  std::uint64_t seed{1};          ///< every random draw of the generator derives from it
  double gravity_mps2{3.71};      ///< Mars; the Moon is 1.62; 0.1..30
  GroundClass ground_class{GroundClass::kFlat};  ///< class of ground outside every zone
  NoiseSpec terrain;
  RockSpec rocks;
  CraterSpec craters;
  HazardSpec hazards;
  std::vector<ZoneSpec> zones;
  double zone_blend_m{8.0};       ///< width of the smooth blend at zone borders, 0..100 m
  std::optional<BaseDemSpec> base_dem;
  AppearanceSpec appearance;
  Pose2Spec start{5.0, 30.0, 0.0};
  Eigen::Vector2d goal_m{55.0, 30.0};
  std::vector<Eigen::Vector2d> waypoints_m;  ///< optional manual waypoints, in order, before the goal
  std::vector<Pose2Spec> survey_poses;       ///< rover positions for classification experiments
  double clear_radius_m{4.0};     ///< no rock or hazard within this distance of start and goal

  template <class A>
  void Serialize(A* a) {
    a->Visit("name", &name);
    a->Visit("description", &description);
    a->Visit("size_x_m", &size_x_m);
    a->Visit("size_y_m", &size_y_m);
    a->Visit("resolution_m", &resolution_m);
    a->Visit("seed", &seed);
    a->Visit("gravity_mps2", &gravity_mps2);
    a->Visit("ground_class", &ground_class);
    a->Visit("terrain", &terrain);
    a->Visit("rocks", &rocks);
    a->Visit("craters", &craters);
    a->Visit("hazards", &hazards);
    a->Visit("zones", &zones);
    a->Visit("zone_blend_m", &zone_blend_m);
    a->Visit("base_dem", &base_dem);
    a->Visit("appearance", &appearance);
    a->Visit("start", &start);
    a->Visit("goal_m", &goal_m);
    a->Visit("waypoints_m", &waypoints_m);
    a->Visit("survey_poses", &survey_poses);
    a->Visit("clear_radius_m", &clear_radius_m);
  }
  /// Checks every field and the cross-field rules (start, goal, waypoints and zones inside the
  /// scene; raster no larger than 400 M cells).
  void Validate() const;
  int raster_size_x() const;
  int raster_size_y() const;
};

}  // namespace rover::sim
