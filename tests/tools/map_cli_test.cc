// End-to-end: `rover map` through the real binary on a small generated scene. Each --kind writes
// a PNG, the grid's values with resolution and origin (JSON and CSV), the geometric classifier's
// metrics and the resolved configuration; bad input exits 2 naming the flag and writes nothing.
// Also the wiring of the rover model's limits into the obstacle map (tools/perception_setup.h).
#include <doctest/doctest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>

#include "sim/rover_model.h"
#include "tools/image_io.h"
#include "tools/perception_setup.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Run {
  int exit_code;
  std::string out;
  std::string err;
};

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// one directory per test binary run, shared by the cases (the scene is generated once)
const fs::path& Dir() {
  static const fs::path p = [] {
    const fs::path d = fs::temp_directory_path() / ("rover_map_cli_" + std::to_string(::getpid()));
    fs::remove_all(d);
    fs::create_directories(d);
    // a 30 m square of gentle relief with a field of rocks up to 0.8 m east of the centre
    std::ofstream(d / "scene.json") << R"({"name": "map-cli-test", "size_x_m": 30, "size_y_m": 30,
      "resolution_m": 0.1, "seed": 11, "terrain": {"height_variation_m": 0.1},
      "start": {"x_m": 3, "y_m": 15, "yaw_rad": 0}, "goal_m": [27, 15], "clear_radius_m": 2,
      "zones": [{"name": "rocks", "ground_class": "rocky", "min_m": [18, 8], "max_m": [24, 22],
                 "rocks": {"coverage": 0.12, "min_diameter_m": 0.8, "max_diameter_m": 1.4}}]})";
    return d;
  }();
  return p;
}

Run Rover(const std::string& args) {
  const fs::path err = Dir() / "stderr.txt";
  const std::string cmd = "env ROVER_CACHE_DIR=" + (Dir() / "cache").string() + " " +
                          std::string(ROVER_BIN) + " " + args + " 2>" + err.string();
  Run r{-1, "", ""};
  FILE* pipe = ::popen(cmd.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) r.out += buf.data();
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = Slurp(err);
  return r;
}

std::string Scene() { return (Dir() / "scene.json").string(); }

// every value of a layer (null → NaN)
std::vector<double> Values(const json& map, const std::string& layer) {
  std::vector<double> v;
  for (const auto& row : map["layers"][layer])
    for (const auto& x : row) v.push_back(x.is_null() ? std::nan("") : x.get<double>());
  return v;
}

// map.png, map.json, map.csv, classifier.json and config.json of a run, checked for shape
json CheckOutputs(const fs::path& out, double resolution_m, int cells, const std::string& layer) {
  for (const char* f : {"map.png", "map.json", "map.csv", "classifier.json", "config.json"})
    REQUIRE(fs::exists(out / f));
  const rover::tools::Image8 png = rover::tools::ReadImage((out / "map.png").string());
  CHECK(png.width == cells * (400 / cells));
  CHECK(png.height == png.width);
  const json map = json::parse(Slurp(out / "map.json"));
  CHECK(map["resolution_m"].get<double>() == doctest::Approx(resolution_m));
  CHECK(map["size_x"].get<int>() == cells);
  CHECK(map["size_y"].get<int>() == cells);
  CHECK(map["main_layer"] == layer);
  CHECK(map["layers"][layer].size() == static_cast<std::size_t>(cells));
  CHECK(map["layers"][layer][0].size() == static_cast<std::size_t>(cells));
  // the rover (15, 15) in the central cell: origin = 15 − cells/2 · resolution (± one cell)
  const double half = 0.5 * cells * resolution_m;
  CHECK(std::abs(map["origin_W"][0].get<double>() - (15.0 - half)) <= resolution_m + 1e-9);
  CHECK(std::abs(map["origin_W"][1].get<double>() - (15.0 - half)) <= resolution_m + 1e-9);
  // the CSV: a header and one line per cell
  std::istringstream csv(Slurp(out / "map.csv"));
  std::string line;
  std::getline(csv, line);
  CHECK(line.rfind("ix,iy,x_m,y_m,", 0) == 0);
  CHECK(line.find(layer) != std::string::npos);
  int lines = 0;
  while (std::getline(csv, line)) ++lines;
  CHECK(lines == cells * cells);
  // the classifier's Table I metrics over the 5 m circle
  const json c = json::parse(Slurp(out / "classifier.json"));
  for (const char* m : {"rock_cells", "mean_slope_deg", "slope_variance_deg2", "known_cells"})
    CHECK(c["metrics"].contains(m));
  CHECK(c["metrics"]["region_cells"].get<int>() > 7000);  // π · 50² ≈ 7854 cells at 0.1 m
  CHECK((c.contains("terrain") || c.contains("error")));
  return map;
}

}  // namespace

TEST_CASE("rover map --kind obstacle writes the two-level occupancy grid with its truth check") {
  const fs::path out = Dir() / "obstacle";
  const Run r = Rover("map " + Scene() + " --pose 15,15,0 --kind obstacle --out " + out.string());
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.find("occupancy map 40x40 at 0.50 m") != std::string::npos);
  const json map = CheckOutputs(out, 0.5, 40, "occupancy");
  // the rover (where it stands, config X_WR_translation) in the central cell (20, 20)
  const json config0 = json::parse(Slurp(out / "config.json"));
  for (int k : {0, 1}) {
    const double p = config0["X_WR_translation"][k].get<double>();
    CHECK(map["origin_W"][k].get<double>() == doctest::Approx((std::floor(p / 0.5) - 20) * 0.5));
  }
  for (const char* l : {"ground_m", "rise_m", "sink_m"}) CHECK(map["layers"].contains(l));
  const json config = json::parse(Slurp(out / "config.json"));
  // the default rover: climbable step 0.33 m (flagged from 0.85 of it), belly 0.6 m, wheel
  // radius 0.4 m
  CHECK(config["obstacle_map"]["hazard_height_m"].get<double>() ==
        doctest::Approx(rover::tools::kStepDetectionFraction * 0.33));
  CHECK(config["obstacle_map"]["body_clearance_m"].get<double>() == doctest::Approx(0.6));
  CHECK(config["obstacle_map"]["hazard_depth_m"].get<double>() == doctest::Approx(0.4));
  const int step = config["obstacle_map"]["step_occupancy"].get<int>();
  std::set<double> seen;
  int known = 0, marked = 0;
  for (double v : Values(map, "occupancy")) {
    seen.insert(v);
    known += v != -1.0;
    marked += v > 0.0;
  }
  for (double v : seen) CHECK((v == -1.0 || v == 0.0 || v == step || v == 100.0));
  CHECK(known > 800);
  CHECK(marked > 0);  // the rock field 3..9 m east
  // level ground 5 m west of the rover (the rocks are east): known and free
  const auto& rows = map["layers"]["occupancy"];
  CHECK(rows[20][10].get<double>() == 0.0);
  const json truth = json::parse(Slurp(out / "truth.json"));
  CHECK(truth["known_cells"].get<int>() == known);
  CHECK(truth["occupied_cells"].get<int>() == marked);
  CHECK(truth["hazard_height_m"].get<double>() == doctest::Approx(0.33));
  CHECK(truth["tall_rocks_within_10m"].get<int>() > 0);
  CHECK(truth["recall"].get<double>() >= 0.9);
}

TEST_CASE("rover map --kind elevation and --kind cost write 0.1 m grids with classifier metrics") {
  {
    const fs::path out = Dir() / "elevation";
    const Run r =
        Rover("map " + Scene() + " --pose 15,15,0 --kind elevation --out " + out.string());
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const json map = CheckOutputs(out, 0.1, 200, "elevation_m");
    CHECK_FALSE(fs::exists(out / "truth.json"));
    // many heights known, all within the scene's relief and rocks
    int known = 0;
    for (double z : Values(map, "elevation_m"))
      if (std::isfinite(z)) {
        ++known;
        CHECK(std::abs(z) < 2.0);
      }
    CHECK(known > 1000);
    const json config = json::parse(Slurp(out / "config.json"));
    CHECK(config["sensor"] == "depth");
    CHECK(config["turns"].get<int>() == 4);
  }
  {
    const fs::path out = Dir() / "cost";
    const Run r = Rover("map " + Scene() + " --pose 15,15,0 --kind cost --sensor lidar --out " +
                        out.string());
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    const json map = CheckOutputs(out, 0.1, 200, "cost");
    int known = 0;
    for (double v : Values(map, "cost")) {
      CHECK(((v >= 0.0 && v <= 100.0) || v == -1.0));
      known += v >= 0.0;
    }
    CHECK(known > 1000);
    CHECK(json::parse(Slurp(out / "config.json"))["sensor"] == "lidar");
  }
}

TEST_CASE("rover map rejects a pose off the map and bad --kind or --sensor with exit 2") {
  const std::string base = "map " + Scene() + " ";
  struct Case {
    std::string args, flag;
  };
  for (const Case& c : {Case{"--pose 45,15,0 --kind obstacle", "--pose"},
                        Case{"--pose 15,-1,0 --kind elevation", "--pose"},
                        Case{"--pose 15,15 --kind obstacle", "--pose"},
                        Case{"--pose 15,15,0 --kind height", "--kind"},
                        Case{"--pose 15,15,0 --kind obstacle --sensor sonar", "--sensor"},
                        Case{"--pose 15,15,0 --kind cost --turns 0", "--turns"},
                        Case{"--pose 15,15,0 --kind obstacle --approach -1", "--approach"}}) {
    const fs::path out = Dir() / "bad";
    const Run r = Rover(base + c.args + " --out " + out.string());
    INFO(c.args, ": ", r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("rover map") != std::string::npos);
    CHECK(r.err.find(c.flag) != std::string::npos);
    CHECK_FALSE(fs::exists(out));
  }
  // no --out
  const Run r = Rover(base + "--pose 15,15,0 --kind obstacle");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("--out") != std::string::npos);
  // --help: usage with an example, exit 0
  const Run h = Rover("map --help");
  CHECK(h.exit_code == 0);
  CHECK(h.out.find("example") != std::string::npos);
  CHECK(h.out.find("rover map rocky-2") != std::string::npos);
}

TEST_CASE("ObstacleMapParamsFromModel takes the step, the wheel radius and the belly clearance") {
  rover::sim::RoverModel model;
  model.suspension.max_step_m = 0.3;
  model.wheels.radius_m = 0.35;
  model.chassis.ground_clearance_m = 0.55;
  rover::perception::ObstacleMapParams base;
  base.step_occupancy = 70;
  const auto p = rover::tools::ObstacleMapParamsFromModel(model, base);
  CHECK(p.hazard_height_m == doctest::Approx(rover::tools::kStepDetectionFraction * 0.3));
  CHECK(p.hazard_depth_m == doctest::Approx(0.35));
  CHECK(p.body_clearance_m == doctest::Approx(0.55));
  CHECK(p.step_occupancy == 70);  // the rest from base
  // a belly no higher than the climbable step cannot describe two levels
  model.chassis.ground_clearance_m = 0.2;
  CHECK_THROWS_WITH_AS(rover::tools::ObstacleMapParamsFromModel(model),
                       doctest::Contains("body_clearance_m"), std::invalid_argument);
}
