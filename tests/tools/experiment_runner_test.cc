// The closed loop on small scenes: outcomes come out of the simulation, never scripted.
#include "tools/experiment_runner.h"

#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "nav/io/json_archive.h"

namespace fs = std::filesystem;
using namespace rover;

namespace {

fs::path TempDir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("rover_run_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

// a 30 m × 14 m level plain; `rocks` adds a field of large rocks across the straight route
std::string Scene(bool wall_of_rocks) {
  std::string s = R"({"name": "runner-test", "size_x_m": 36, "size_y_m": 14, "resolution_m": 0.1,
    "seed": 5, "terrain": {"height_variation_m": 0.05},
    "start": {"x_m": 3, "y_m": 7, "yaw_rad": 0}, "goal_m": [31, 7], "waypoints_m": [[17, 7]],
    "clear_radius_m": 3)";
  if (wall_of_rocks)
    s +=
        R"(, "zones": [{"name": "boulders", "ground_class": "rocky", "min_m": [14, 0], "max_m": [20, 14],
      "rocks": {"coverage": 0.25, "min_diameter_m": 1.2, "max_diameter_m": 1.6, "min_gap_m": 0.05}}])";
  return s + "}";
}

}  // namespace

TEST_CASE("the efficient mode drives a level plain to the goal and records the run") {
  const fs::path dir = TempDir("flat");
  std::ofstream(dir / "scene.json") << Scene(false);
  tools::RunRequest req;
  req.scene = (dir / "scene.json").string();
  req.mode = "efficient";
  req.out_dir = (dir / "run").string();
  const tools::RunMetrics m = tools::RunTraverse(req);
  CHECK(m.success);
  CHECK(m.outcome == "success");
  CHECK(m.hazards == 0);
  // 28 m at up to 2 m/s: at least 14 s, and no dawdling
  CHECK(m.time_s > 14.0);
  CHECK(m.time_s < 30.0);
  CHECK(m.distance_m == doctest::Approx(m.route_length_m).epsilon(0.1));
  CHECK(m.efficient.time_s == doctest::Approx(m.time_s).epsilon(0.01));
  CHECK(m.safe.time_s == 0.0);
  CHECK(m.energy_wh > 0.0);
  for (const char* f : {"metrics.json", "config.json", "trajectory.csv", "events.jsonl", "map.png"})
    CHECK(fs::exists(dir / "run" / f));
  const auto back =
      nav::io::LoadJsonFile<tools::RunMetrics>((dir / "run" / "metrics.json").string());
  CHECK(back.time_s == m.time_s);
  fs::remove_all(dir);
}

TEST_CASE("the efficient mode, blind, strikes a field of boulders across its route") {
  const fs::path dir = TempDir("rocks");
  std::ofstream(dir / "scene.json") << Scene(true);
  tools::RunRequest req;
  req.scene = (dir / "scene.json").string();
  req.mode = "efficient";
  req.out_dir = (dir / "efficient").string();
  const tools::RunMetrics blind = tools::RunTraverse(req);
  CHECK_FALSE(blind.success);
  CHECK(blind.outcome == "hazard");
  CHECK(blind.rock_strikes >= 1);
  CHECK(fs::exists(dir / "efficient" / "metrics.json"));  // a failed run is still a complete record
  fs::remove_all(dir);
}

TEST_CASE("bad run requests are rejected before anything is written") {
  const fs::path dir = TempDir("bad");
  std::ofstream(dir / "scene.json") << Scene(false);
  tools::RunRequest req;
  req.scene = (dir / "scene.json").string();
  req.out_dir = (dir / "run").string();
  req.mode = "reckless";
  CHECK_THROWS_WITH_AS(tools::RunTraverse(req), doctest::Contains("--mode"), std::invalid_argument);
  req.mode = "multi";
  req.classifier = "crystal-ball";
  CHECK_THROWS_WITH_AS(tools::RunTraverse(req), doctest::Contains("--classifier"),
                       std::invalid_argument);
  req.classifier = "oracle";
  req.pose = "gps";
  CHECK_THROWS_WITH_AS(tools::RunTraverse(req), doctest::Contains("--pose: expected truth or"),
                       std::invalid_argument);
  req.pose = "estimated";
  std::ofstream(dir / "config.json") << R"({"runner": {"control_rate_hz": 0}})";
  req.config_path = (dir / "config.json").string();
  CHECK_THROWS_WITH_AS(tools::RunTraverse(req),
                       doctest::Contains("runner.control_rate_hz: must be in [1, 100]"),
                       std::invalid_argument);
  CHECK_FALSE(fs::exists(dir / "run"));
  fs::remove_all(dir);
}

TEST_CASE("--save-plans writes what the planner saw at each replan, named in the events") {
  const fs::path dir = TempDir("plans");
  std::ofstream(dir / "scene.json") << Scene(true);
  tools::RunRequest req;
  req.scene = (dir / "scene.json").string();
  req.mode = "safe";
  req.save_plans = true;
  req.pose = "truth";
  req.out_dir = (dir / "run").string();
  const tools::RunMetrics m = tools::RunTraverse(req);
  CHECK(m.replans >= 1);
  std::ifstream events(dir / "run" / "events.jsonl");
  int replans = 0, images = 0;
  for (std::string line; std::getline(events, line);) {
    const auto e = nlohmann::json::parse(line);
    if (e["kind"] != "replan") continue;
    ++replans;
    if (e.contains("plan_image") && fs::exists(dir / "run" / e["plan_image"].get<std::string>()))
      ++images;
  }
  CHECK(replans == m.replans);
  CHECK(images == replans);
  const auto config = nlohmann::json::parse(std::ifstream(dir / "run" / "config.json"));
  CHECK(config["pose"] == "truth");
  // a safe mode alone (it cannot escalate) recovers on its own: the resolved configuration says so
  CHECK(config["nav"]["manager"]["allow_escalation"] == false);
  CHECK(config["nav"]["safe"]["seeded_start"] == "after_refusal");
  CHECK(config["nav"]["safe"]["retreat_m"].get<double>() > 0.0);
  CHECK(config["nav"]["safe"]["trap_radius_m"].get<double>() > 0.0);
  fs::remove_all(dir);
}

// `mode` over the plain rolling in 5 m swells, with the pose fixes and with `off_config`
// (which turns them off): {fixed, odometry}
static std::pair<tools::RunMetrics, tools::RunMetrics> RunWithAndWithoutFixes(
    const std::string& name, const std::string& mode, const std::string& off_config) {
  const fs::path dir = TempDir(name);
  std::string scene = Scene(false);
  const std::string flat = R"("height_variation_m": 0.05)";
  scene.replace(scene.find(flat), flat.size(),
                R"("height_variation_m": 0.5, "base_frequency_per_m": 0.2, "octaves": 4)");
  std::ofstream(dir / "scene.json") << scene;
  std::ofstream(dir / "off.json") << off_config;
  tools::RunRequest req;
  req.scene = (dir / "scene.json").string();
  req.mode = mode;
  req.out_dir = (dir / "fixes").string();
  const tools::RunMetrics fixed = tools::RunTraverse(req);
  req.config_path = (dir / "off.json").string();
  req.out_dir = (dir / "odometry").string();
  const tools::RunMetrics odometry = tools::RunTraverse(req);
  fs::remove_all(dir);
  return {fixed, odometry};
}

TEST_CASE("the conservative mode corrects its pose from its own map and ends nearer the truth") {
  const auto [fixed, odometry] = RunWithAndWithoutFixes(
      "fixes", "conservative", R"({"registration": {"enabled": false}})");
  CHECK(fixed.success);
  CHECK(odometry.success);
  CHECK(odometry.pose_fixes == 0);
  // a scan every 2 s from the second on, nearly all taken
  CHECK(fixed.pose_fixes >= 0.8 * (fixed.time_s / 2.0 - 1.0));
  // every scan constrains x and y on the swells: the fixed estimate stays within centimetres
  // (3.5 cm), odometry alone drifts by decimetres (25 cm, slip on the slopes)
  CHECK(fixed.pose_error_max_m < 0.25 * odometry.pose_error_max_m);
}

TEST_CASE("the safe mode corrects its pose from its lidar scans and ends nearer the truth") {
  const auto [fixed, odometry] =
      RunWithAndWithoutFixes("lidar_fixes", "safe", R"({"registration": {"lidar": false}})");
  CHECK(fixed.success);
  CHECK(odometry.success);
  CHECK(odometry.pose_fixes == 0);
  CHECK(fixed.pose_fixes >= 0.8 * (fixed.time_s - 2.0));  // a scan a second
  // 6.9 cm against 26 cm over 28 m (4.6 cm when the edge test took the patches' raw height
  // span, which refused the ground of every slope over 20 degrees: perception/scan_registration.h)
  CHECK(fixed.pose_error_max_m < 0.3 * odometry.pose_error_max_m);
}
