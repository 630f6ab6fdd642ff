// End-to-end: `rover terrain import | stats | preview` through the real binary, on the real Gale
// crater DEM and on a small generated scene (temp dirs only, a private scene cache).
#include <doctest/doctest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/tools/cli_sandbox.h"
#include "tools/dem_io.h"
#include "tools/image_io.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const std::string kGale = std::string(ROVER_REAL_DATA_DIR) + "/gale_crater_1m_dem.tif";

using Run = rover::test::CliRun;

// a fresh temp directory with its own scene cache, removed at the end of the test
struct Sandbox : rover::test::CliSandbox {
  explicit Sandbox(const std::string& name) : CliSandbox("rover_terrain_cli_", name) {}
};

// pixels within `tol` of an RGB colour
int CountColour(const rover::tools::Image8& img, std::array<int, 3> rgb, int tol) {
  int n = 0;
  for (std::size_t i = 0; i + 2 < img.data.size(); i += 3) {
    bool near = true;
    for (int k = 0; k < 3; ++k) near = near && std::abs(img.data[i + k] - rgb[k]) <= tol;
    n += near ? 1 : 0;
  }
  return n;
}

// a small scene with a zone, rocks and every kind of hazard
const char* kScene = R"({"name": "cli-stats", "size_x_m": 40, "size_y_m": 20, "seed": 3,
  "terrain": {"height_variation_m": 0.4},
  "rocks": {"coverage": 0.01},
  "zones": [{"name": "boulders", "ground_class": "rocky", "min_m": [20, 0], "max_m": [40, 20],
             "rocks": {"coverage": 0.06}, "terrain": {"height_variation_m": 1.0},
             "hazards": {"pit_count": 2, "crack_count": 1}, "craters": {"count": 1}}],
  "zone_blend_m": 4,
  "start": {"x_m": 3, "y_m": 10, "yaw_rad": 0}, "goal_m": [37, 10],
  "waypoints_m": [[20, 14]], "survey_poses": [{"x_m": 10, "y_m": 5, "yaw_rad": 1.0}],
  "clear_radius_m": 2})";

}  // namespace

TEST_CASE("rover terrain import writes a scene on the Gale DEM that stats measures correctly") {
  const Sandbox box("import");
  const Run imp = box.Rover("terrain import '" + kGale + "' --out '" + box / "gale.json" +
                            "' --crop 30,40,60,40 --resolution 0.25");
  REQUIRE_MESSAGE(imp.exit_code == 0, imp.err);
  CHECK(imp.out.find("GTiff 348 x 337 posts at 1 m") != std::string::npos);

  // the scene file: the crop's size, the DEM by absolute path, start and goal along x inside
  const json scene = json::parse(Sandbox::Slurp(box / "gale.json"));
  CHECK(scene["size_x_m"].get<double>() == doctest::Approx(60.0));
  CHECK(scene["size_y_m"].get<double>() == doctest::Approx(40.0));
  CHECK(scene["resolution_m"].get<double>() == doctest::Approx(0.25));
  const std::string dem_path = scene["base_dem"]["path"].get<std::string>();
  CHECK(fs::path(dem_path).is_absolute());
  CHECK(fs::equivalent(dem_path, kGale));
  CHECK(scene["base_dem"]["crop_m"] == json::array({30.0, 40.0, 60.0, 40.0}));
  const double sx = scene["start"]["x_m"], sy = scene["start"]["y_m"];
  const double gx = scene["goal_m"][0], gy = scene["goal_m"][1];
  CHECK(sx > 0.0);
  CHECK(gx < 60.0);
  CHECK(gx - sx > 40.0);  // along the longer (x) axis
  CHECK(sy == doctest::Approx(20.0));
  CHECK(gy == doctest::Approx(20.0));

  // stats on the scene: the relief equals the DEM crop's, read here directly (16-bit heights)
  const Run stats = box.Rover("terrain stats '" + box / "gale.json" + "' --json");
  REQUIRE_MESSAGE(stats.exit_code == 0, stats.err);
  const json s = json::parse(stats.out);
  rover::sim::SceneSpec spec;
  spec.size_x_m = 60;
  spec.size_y_m = 40;
  spec.resolution_m = 0.25;
  rover::sim::BaseDemSpec dem;
  dem.path = kGale;
  dem.crop_m = {30, 40, 60, 40};
  const rover::sim::BaseHeights base = rover::tools::LoadBaseDem(dem, spec);
  const auto [lo, hi] = std::minmax_element(base.height_m.begin(), base.height_m.end());
  CHECK(s["overall"]["cells"].get<int>() == 240 * 160);
  CHECK(s["overall"]["height"]["range_m"].get<double>() ==
        doctest::Approx(*hi - *lo).epsilon(0.002));
  CHECK(s["overall"]["slope"]["max_deg"].get<double>() > 5.0);
  CHECK(s["overall"]["rock_count"].get<int>() == 0);
}

TEST_CASE("rover terrain import refuses bad input with exit 2 and writes nothing") {
  const Sandbox box("import_bad");
  std::ofstream(box / "not_a_dem.tif") << "hello\n";
  struct Case {
    std::string args;
    std::string message;
  };
  const std::string out = " --out '" + box / "s.json" + "'";
  const Case cases[] = {
      {"'" + box / "missing.tif" + "'" + out, "missing.tif: no such file"},
      {"'" + box / "not_a_dem.tif" + "'" + out, "not_a_dem.tif: GDAL cannot read this file ("},
      {"'" + kGale + "'" + out + " --crop 300,0,100,50", "--crop: [300, 0, 100, 50] is not inside"},
      {"'" + kGale + "'" + out + " --crop 1,2,3", "--crop"},
      {"'" + kGale + "'" + out + " --resolution abc", "--resolution: expected a number"},
      {"'" + kGale + "'" + out + " --resolution 10", "--resolution: must be in [0.02, 5], got 10"},
      {"'" + kGale + "'" + out + " --rock-coverage 0.5", "--rock-coverage: must be in [0, 0.3]"},
      {"'" + kGale + "'" + out + " --class steep", "--class: expected flat, rocky or challenging"},
      {"'" + kGale + "' --out '" + box / "s.txt" + "'", "must end in .json"},
      {"'" + kGale + "'", "--out is required"},
  };
  for (const Case& c : cases) {
    INFO(c.args);
    const Run r = box.Rover("terrain import " + c.args);
    CHECK(r.exit_code == 2);
    CHECK_MESSAGE(r.err.find(c.message) != std::string::npos, r.err);
    CHECK_FALSE(fs::exists(box / "s.json"));
    CHECK_FALSE(fs::exists(box / "s.txt"));
  }
}

TEST_CASE("rover terrain import reads the PDS3 IMG to the same scene heights as the GeoTIFF") {
  const Sandbox box("import_pds");
  const std::string pds = std::string(ROVER_REAL_DATA_DIR) + "/gale_crater_1m_dem_pds3.IMG";
  const Run a = box.Rover("terrain import '" + pds + "' --out '" + box / "pds.json" +
                          "' --crop 100,100,40,30 --resolution 0.5");
  REQUIRE_MESSAGE(a.exit_code == 0, a.err);
  CHECK(a.out.find("PDS 348 x 337 posts at 1 m") != std::string::npos);
  const Run b = box.Rover("terrain import '" + kGale + "' --out '" + box / "tif.json" +
                          "' --crop 100,100,40,30 --resolution 0.5");
  REQUIRE_MESSAGE(b.exit_code == 0, b.err);
  const Run sa = box.Rover("terrain stats '" + box / "pds.json" + "' --json");
  const Run sb = box.Rover("terrain stats '" + box / "tif.json" + "' --json");
  REQUIRE(sa.exit_code == 0);
  REQUIRE(sb.exit_code == 0);
  const json ja = json::parse(sa.out), jb = json::parse(sb.out);
  CHECK(ja["overall"]["height"] == jb["overall"]["height"]);
  CHECK(ja["overall"]["slope"] == jb["overall"]["slope"]);
}

TEST_CASE("rover terrain stats measures a built directory as it measures its scene JSON") {
  const Sandbox box("stats");
  std::ofstream(box / "scene.json") << kScene;
  const Run build =
      box.Rover("terrain build '" + box / "scene.json" + "' --out '" + box / "b" + "'");
  REQUIRE_MESSAGE(build.exit_code == 0, build.err);
  const Run from_json = box.Rover("terrain stats '" + box / "scene.json" + "' --json");
  const Run from_dir = box.Rover("terrain stats '" + box / "b" + "' --json");
  REQUIRE_MESSAGE(from_json.exit_code == 0, from_json.err);
  REQUIRE_MESSAGE(from_dir.exit_code == 0, from_dir.err);
  const json a = json::parse(from_json.out), b = json::parse(from_dir.out);
  CHECK(a == b);
  REQUIRE(a["zones"].size() == 1);
  const json& zone = a["zones"][0];
  CHECK(zone["name"] == "boulders");
  CHECK(zone["ground_class"] == "rocky");
  CHECK(zone["cells"].get<int>() == 200 * 200);
  CHECK(a["background"]["cells"].get<int>() == 200 * 200);
  // what the generator put there, measured: coverage near the request, every hazard counted
  CHECK(zone["rock_coverage"].get<double>() == doctest::Approx(0.06).epsilon(0.15));
  CHECK(zone["pit_count"].get<int>() == 2);
  CHECK(zone["crack_count"].get<int>() == 1);
  CHECK(zone["crater_count"].get<int>() == 1);
  CHECK(a["background"]["pit_count"].get<int>() == 0);
  CHECK(a["overall"]["rock_count"].get<int>() ==
        zone["rock_count"].get<int>() + a["background"]["rock_count"].get<int>());

  // the table names every region
  const Run table = box.Rover("terrain stats '" + box / "b" + "'");
  REQUIRE(table.exit_code == 0);
  for (const char* word : {"region", "overall", "background", "boulders", "rocky"})
    CHECK_MESSAGE(table.out.find(word) != std::string::npos, word);
}

TEST_CASE("rover terrain preview draws the scene, its zones and route into a PNG") {
  const Sandbox box("preview");
  std::ofstream(box / "scene.json") << kScene;
  const Run r =
      box.Rover("terrain preview '" + box / "scene.json" + "' --out '" + box / "p.png" + "'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.err);
  const rover::tools::Image8 img = rover::tools::ReadImage(box / "p.png");
  // 40 × 20 m at 0.1 m: 400 cells on the long side, drawn at the 1200 px minimum
  CHECK(img.width == 1224);
  CHECK(img.height > 600);
  CHECK(CountColour(img, {40, 220, 70}, 10) > 50);    // start
  CHECK(CountColour(img, {255, 50, 40}, 10) > 50);    // goal
  CHECK(CountColour(img, {255, 165, 30}, 10) > 200);  // the rocky zone's outline and label
  CHECK(CountColour(img, {24, 20, 18}, 4) > 500);     // rock footprints

  // from the built directory too
  const Run build =
      box.Rover("terrain build '" + box / "scene.json" + "' --out '" + box / "b" + "'");
  REQUIRE(build.exit_code == 0);
  const Run d = box.Rover("terrain preview '" + box / "b" + "' --out '" + box / "d.png" + "'");
  REQUIRE_MESSAGE(d.exit_code == 0, d.err);
  CHECK(fs::exists(box / "d.png"));
}

TEST_CASE("rover terrain preview and stats refuse bad input with exit 2 and write nothing") {
  const Sandbox box("preview_bad");
  std::ofstream(box / "scene.json") << kScene;
  const Run ext =
      box.Rover("terrain preview '" + box / "scene.json" + "' --out '" + box / "p.gif" + "'");
  CHECK(ext.exit_code == 2);
  CHECK(ext.err.find("must end in .png or .jpg") != std::string::npos);
  const Run missing =
      box.Rover("terrain preview '" + box / "none.json" + "' --out '" + box / "p.png" + "'");
  CHECK(missing.exit_code == 2);
  CHECK(missing.err.find("none.json") != std::string::npos);
  CHECK_FALSE(fs::exists(box / "p.png"));
  const Run px = box.Rover("terrain preview '" + box / "scene.json" + "' --out '" + box / "p.png" +
                           "' --max-px 50");
  CHECK(px.exit_code == 2);
  CHECK(px.err.find("--max-px: must be in [200, 8000], got 50") != std::string::npos);
  CHECK_FALSE(fs::exists(box / "p.png"));
  const Run stats = box.Rover("terrain stats '" + box / "none.json" + "'");
  CHECK(stats.exit_code == 2);
  CHECK(stats.err.find("none.json") != std::string::npos);
  const Run help = box.Rover("terrain preview --help");
  CHECK(help.exit_code == 0);
  CHECK(help.out.find("example") != std::string::npos);
}
