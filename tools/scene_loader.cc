#include "tools/scene_loader.h"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "nav/io/json_archive.h"
#include "sim/terrain/terrain_generator.h"
#include "tools/atomic_file.h"
#include "tools/dem_io.h"
#include "tools/terrain_files.h"

namespace rover::tools {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// bump when the generator's output changes for the same spec, so stale caches are not reused
constexpr const char* kGeneratorVersion = "terrain-generator-1";

std::uint64_t Fnv1a(const std::string& bytes, std::uint64_t h = 1469598103934665603ull) {
  for (const unsigned char c : bytes) h = (h ^ c) * 1099511628211ull;
  return h;
}

std::string ReadFileBytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// a scene argument that names a preset rather than a file
bool LooksLikePresetName(const std::string& s) {
  return !s.empty() && s.find('/') == std::string::npos && s.find(".json") == std::string::npos;
}

fs::path ScenePath(const std::string& scene) {
  if (LooksLikePresetName(scene) && !fs::exists(scene)) {
    const fs::path preset = AssetsDir() / "scenes" / (scene + ".json");
    if (!fs::exists(preset)) {
      std::string names;
      std::error_code ec;
      std::vector<std::string> all;
      for (const auto& e : fs::directory_iterator(AssetsDir() / "scenes", ec))
        if (e.path().extension() == ".json") all.push_back(e.path().stem().string());
      std::sort(all.begin(), all.end());
      for (const auto& n : all) names += (names.empty() ? "" : ", ") + n;
      throw std::invalid_argument(scene + ": no such scene file or preset (presets: " + names +
                                  ")");
    }
    return preset;
  }
  return fs::path(scene);
}

}  // namespace

fs::path AssetsDir() {
  if (const char* env = std::getenv("ROVER_ASSETS_DIR"); env && *env) return fs::path(env);
  return fs::path(ROVER_DEFAULT_ASSETS_DIR);
}

fs::path SceneCacheDir() {
  if (const char* env = std::getenv("ROVER_CACHE_DIR"); env && *env) return fs::path(env);
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"); xdg && *xdg)
    return fs::path(xdg) / "rovernav" / "scenes";
  if (const char* home = std::getenv("HOME"); home && *home)
    return fs::path(home) / ".cache" / "rovernav" / "scenes";
  return fs::temp_directory_path() / "rovernav-cache" / "scenes";
}

sim::SceneSpec LoadSceneSpec(const std::string& scene) {
  const fs::path path = ScenePath(scene);
  if (fs::is_directory(path)) {
    if (!IsTerrainDir(path))
      throw std::invalid_argument(path.string() +
                                  ": not a scene JSON, a preset or a built scene directory");
    return nav::io::LoadJsonFile<sim::SceneSpec>((path / "scene.resolved.json").string());
  }
  json j = nav::io::ParseJsonFile(path.string());
  try {
    // a zone's sub-objects start from the scene's own (as written in the file)
    if (j.is_object() && j.contains("zones") && j["zones"].is_array()) {
      for (auto& zone : j["zones"]) {
        if (!zone.is_object()) continue;
        for (const char* key : {"terrain", "rocks", "craters", "hazards"}) {
          if (!j.contains(key) || !j[key].is_object()) continue;
          json merged = j[key];
          if (zone.contains(key)) {
            if (!zone[key].is_object()) continue;  // the typed reader reports the error
            merged.merge_patch(zone[key]);
          }
          zone[key] = merged;
        }
      }
    }
    sim::SceneSpec spec = nav::io::FromJson<sim::SceneSpec>(j);
    if (spec.name.empty()) spec.name = path.stem().string();
    if (spec.base_dem && fs::path(spec.base_dem->path).is_relative())
      spec.base_dem->path =
          fs::absolute(path.parent_path() / spec.base_dem->path).lexically_normal().string();
    return spec;
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path.string() + ": " + e.what());
  }
}

std::string SceneCacheKey(const sim::SceneSpec& spec) {
  std::uint64_t h = Fnv1a(kGeneratorVersion);
  h = Fnv1a(nav::io::ToJson(spec).dump(), h);
  if (spec.base_dem) h = Fnv1a(ReadFileBytes(spec.base_dem->path), h);
  std::ostringstream os;
  os << std::hex << std::setw(16) << std::setfill('0') << h;
  return os.str();
}

sim::TerrainModel GenerateSceneTerrain(const sim::SceneSpec& spec) {
  if (!spec.base_dem) return sim::GenerateTerrain(spec);
  const sim::BaseHeights base = LoadBaseDem(*spec.base_dem, spec);
  return sim::GenerateTerrain(spec, &base);
}

sim::TerrainModel LoadTerrain(const std::string& scene) {
  const fs::path as_path(scene);
  if (fs::is_directory(as_path)) {
    if (!IsTerrainDir(as_path))
      throw std::invalid_argument(
          scene + ": not a built scene directory (no scene.resolved.json/heightmap.png)");
    return ReadTerrainFiles(as_path);
  }
  const sim::SceneSpec spec = LoadSceneSpec(scene);
  const fs::path cached = SceneCacheDir() / (spec.name + "-" + SceneCacheKey(spec));
  if (IsTerrainDir(cached)) {
    try {
      return ReadTerrainFiles(cached);
    } catch (const std::exception&) {
      // a damaged cache entry is regenerated below
    }
  }
  sim::TerrainModel terrain = GenerateSceneTerrain(spec);
  // caching is best effort: an unwritable cache only costs regeneration next time
  try {
    StagedDirectory staged(cached);
    WriteTerrainFiles(terrain, staged.path());
    staged.Commit();
  } catch (const std::exception&) {
  }
  return terrain;
}

nav::GridMap TerrainToGridMap(const sim::TerrainModel& terrain) {
  const auto& g = terrain.grid;
  nav::GridMap map(Eigen::Vector2d::Zero(), g.resolution_m, g.size_x, g.size_y);
  map.AddLayer("elevation_m");
  map.AddLayer("ground_class");
  auto& h = map.layer("elevation_m");
  auto& c = map.layer("ground_class");
  for (int i = 0; i < g.num_cells(); ++i) {
    h[i] = terrain.height_m[i];
    c[i] = terrain.ground_class[i];
  }
  return map;
}

}  // namespace rover::tools
