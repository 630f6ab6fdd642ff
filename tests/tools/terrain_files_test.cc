#include "tools/terrain_files.h"

#include <doctest/doctest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sim/terrain/terrain_generator.h"
#include "tools/scene_loader.h"

namespace fs = std::filesystem;
using namespace rover;

namespace {

fs::path TempDir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("rover_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

sim::SceneSpec Spec() {
  sim::SceneSpec s;
  s.name = "files";
  s.size_x_m = 30;
  s.size_y_m = 20;
  s.start = {2, 10, 0};
  s.goal_m = {28, 10};
  s.clear_radius_m = 1.5;
  s.terrain.height_variation_m = 2.0;
  s.rocks.coverage = 0.04;
  s.hazards.pit_count = 1;
  s.hazards.crack_count = 1;
  s.craters.count = 1;
  s.zones.push_back({"rough", sim::GroundClass::kRocky, {15, 0}, {30, 20}, {}, {}, {}, {}});
  return s;
}

void WriteText(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

}  // namespace

TEST_CASE("a terrain written to files reads back identical") {
  const sim::TerrainModel t = sim::GenerateTerrain(Spec());
  const fs::path dir = TempDir("roundtrip");
  tools::WriteTerrainFiles(t, dir);
  CHECK(tools::IsTerrainDir(dir));
  const sim::TerrainModel r = tools::ReadTerrainFiles(dir);
  CHECK(r.grid.size_x == t.grid.size_x);
  CHECK(r.grid.size_y == t.grid.size_y);
  CHECK(r.height_m == t.height_m);  // the 16-bit round trip is exact
  CHECK(r.ground_class == t.ground_class);
  CHECK(r.albedo_rgb == t.albedo_rgb);
  REQUIRE(r.rocks.size() == t.rocks.size());
  for (std::size_t i = 0; i < t.rocks.size(); ++i) {
    CHECK(r.rocks[i].center_W == t.rocks[i].center_W);
    CHECK(r.rocks[i].hull_R == t.rocks[i].hull_R);
    CHECK(r.rocks[i].footprint_R == t.rocks[i].footprint_R);
    CHECK(r.rocks[i].yaw_rad == t.rocks[i].yaw_rad);
  }
  CHECK(r.pits.size() == t.pits.size());
  CHECK(r.cracks.size() == t.cracks.size());
  CHECK(r.craters.size() == t.craters.size());
  CHECK(r.spec.zones.size() == 1u);
  CHECK(r.ground_class[r.grid.Index(r.grid.size_x - 1, 0)] == 1);
  fs::remove_all(dir);
}

TEST_CASE("the same spec writes byte-identical files") {
  const fs::path a = TempDir("bytes_a"), b = TempDir("bytes_b");
  tools::WriteTerrainFiles(sim::GenerateTerrain(Spec()), a);
  tools::WriteTerrainFiles(sim::GenerateTerrain(Spec()), b);
  for (const char* f : {"heightmap.png", "heightmap.json", "classes.png", "albedo.png",
                        "rocks.json", "hazards.json", "scene.resolved.json"}) {
    INFO(f);
    CHECK(Slurp(a / f) == Slurp(b / f));
  }
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST_CASE("a damaged scene directory is reported with the file's name") {
  const fs::path dir = TempDir("damaged");
  tools::WriteTerrainFiles(sim::GenerateTerrain(Spec()), dir);
  WriteText(dir / "rocks.json", "{\"rocks\": [{\"id\": 1}]}");
  CHECK_THROWS_WITH(tools::ReadTerrainFiles(dir), doctest::Contains("rocks.json"));
  fs::remove(dir / "albedo.png");
  CHECK_THROWS_WITH(tools::ReadTerrainFiles(dir), doctest::Contains("albedo.png"));
  fs::remove_all(dir);
}

TEST_CASE("scene JSON errors name the file, the field and the allowed range") {
  const fs::path dir = TempDir("json");
  auto load = [&](const std::string& text) {
    WriteText(dir / "s.json", text);
    return tools::LoadSceneSpec((dir / "s.json").string());
  };
  CHECK_THROWS_WITH_AS(load(R"({"size_x_m": 60, "octaves": 3})"),
                       doctest::Contains("s.json: octaves: unknown key"), std::invalid_argument);
  CHECK_THROWS_WITH_AS(
      load(R"({"terrain": {"octaves": "three"}})"),
      doctest::Contains("s.json: terrain.octaves: expected an integer, got string"),
      std::invalid_argument);
  CHECK_THROWS_WITH_AS(load(R"({"rocks": {"coverage": 0.9}})"),
                       doctest::Contains("s.json: rocks.coverage: must be in [0, 0.3], got 0.9"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(load(R"({"ground_class": "muddy"})"),
                       doctest::Contains("ground_class: expected one of flat, rocky, challenging"),
                       std::invalid_argument);
  CHECK_THROWS_WITH(load("{not json"), doctest::Contains("s.json: not valid JSON"));
  CHECK_THROWS_WITH(tools::LoadSceneSpec((dir / "missing.json").string()),
                    doctest::Contains("missing.json: cannot be read"));
  CHECK_THROWS_WITH(tools::LoadSceneSpec("no-such-preset"),
                    doctest::Contains("no such scene file or preset"));
  fs::remove_all(dir);
}

TEST_CASE("zone sub-objects start from the scene's values") {
  const fs::path dir = TempDir("zones");
  WriteText(dir / "z.json", R"({
    "terrain": {"octaves": 5, "height_variation_m": 0.5},
    "zones": [{"name": "z", "ground_class": "rocky", "min_m": [10, 0], "max_m": [40, 60],
               "terrain": {"height_variation_m": 2.0}}]})");
  const sim::SceneSpec s = tools::LoadSceneSpec((dir / "z.json").string());
  REQUIRE(s.zones.size() == 1u);
  CHECK(s.zones[0].terrain.octaves == 5);
  CHECK(s.zones[0].terrain.height_variation_m == 2.0);
  CHECK(s.name == "z");
  fs::remove_all(dir);
}

TEST_CASE("every preset loads and validates") {
  int n = 0;
  for (const auto& e : fs::directory_iterator(tools::AssetsDir() / "scenes")) {
    if (e.path().extension() != ".json") continue;
    INFO(e.path().string());
    CHECK_NOTHROW(tools::LoadSceneSpec(e.path().string()));
    ++n;
  }
  CHECK(n >= 16);
}

TEST_CASE("a preset is generated once and then read from the cache") {
  const fs::path cache = TempDir("cache");
  ::setenv("ROVER_CACHE_DIR", cache.c_str(), 1);
  const auto spec = tools::LoadSceneSpec("flat-1");
  const sim::TerrainModel a = tools::LoadTerrain("flat-1");
  const fs::path entry = cache / ("flat-1-" + tools::SceneCacheKey(spec));
  CHECK(tools::IsTerrainDir(entry));
  const sim::TerrainModel b = tools::LoadTerrain("flat-1");
  CHECK(a.height_m == b.height_m);
  CHECK(a.rocks.size() == b.rocks.size());
  ::unsetenv("ROVER_CACHE_DIR");
  fs::remove_all(cache);
}
