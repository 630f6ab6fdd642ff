// End-to-end: `rover drive` and `rover scan` through the real binary on a small flat scene
// (temp dirs only, a private scene cache).
#include <doctest/doctest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "tests/tools/cli_sandbox.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Run = rover::test::CliRun;

// a fresh temp directory with its own scene cache, removed at the end of the test
struct Sandbox : rover::test::CliSandbox {
  explicit Sandbox(const std::string& name) : CliSandbox("rover_drive_scan_cli_", name) {}
};

std::vector<std::string> Split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, sep)) out.push_back(item);
  return out;
}

// a level 30 m × 20 m scene without rocks: every expected value is geometry
const char* kFlatScene = R"({"name": "cli-flat", "size_x_m": 30, "size_y_m": 20, "seed": 2,
  "terrain": {"height_variation_m": 0.0}, "rocks": {"coverage": 0.0},
  "start": {"x_m": 5, "y_m": 10, "yaw_rad": 0}, "goal_m": [25, 10], "clear_radius_m": 2})";

// the columns `rover drive --help` documents, in order
std::vector<std::string> TrajectoryColumns() {
  std::vector<std::string> c = {"t_s",
                                "x_m",
                                "y_m",
                                "z_m",
                                "roll_rad",
                                "pitch_rad",
                                "yaw_rad",
                                "est_x_m",
                                "est_y_m",
                                "est_z_m",
                                "est_yaw_rad",
                                "v_mps",
                                "yaw_rate_radps",
                                "cmd_v_mps",
                                "cmd_yaw_rate_radps"};
  for (int i = 0; i < 6; ++i) c.push_back("slip_" + std::to_string(i));
  c.push_back("power_w");
  c.push_back("energy_wh");
  return c;
}

}  // namespace

TEST_CASE("rover drive writes trajectory.csv with the documented columns and events.jsonl") {
  const Sandbox box("drive");
  box.Write("flat.json", kFlatScene);
  const Run r =
      box.Rover("drive '" + box / "flat.json" +
                "' --cmd '0.5,0;0.5,0.1@3' --duration 6 --rate-hz 10 --out '" + box / "run" + "'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.err);
  const std::vector<std::string> lines = Split(Sandbox::Slurp(box / "run/trajectory.csv"), '\n');
  REQUIRE(lines.size() >= 2);
  CHECK(Split(lines[0], ',') == TrajectoryColumns());
  // one row at t = 0 and one per 0.1 s up to 6 s
  CHECK(lines.size() == 61 + 1);
  double prev_t = -1.0, prev_x = -1e9;
  for (std::size_t i = 1; i < lines.size(); ++i) {
    const std::vector<std::string> f = Split(lines[i], ',');
    REQUIRE(f.size() == TrajectoryColumns().size());
    const double t = std::stod(f[0]), x = std::stod(f[1]);
    CHECK(t == doctest::Approx(0.1 * (i - 1)).epsilon(1e-6));
    CHECK(t > prev_t);
    CHECK(x >= prev_x - 1e-3);  // driving forward
    prev_t = t;
    prev_x = x;
  }
  // the command schedule is in the rows: 0.5 m/s throughout, the yaw rate from 3 s on
  const std::vector<std::string> last = Split(lines.back(), ',');
  CHECK(std::stod(last[13]) == doctest::Approx(0.5));
  CHECK(std::stod(last[14]) == doctest::Approx(0.1));
  CHECK(std::stod(Split(lines[20], ',')[14]) == doctest::Approx(0.0));
  // moved about 0.5 m/s × (6 s − the 1 s ramp) and turned left
  CHECK(std::stod(last[1]) - 5.0 == doctest::Approx(2.75).epsilon(0.1));
  CHECK(std::stod(last[6]) > 0.05);
  // events: one JSON object per line (a flat scene without rocks raises none)
  const std::string events = Sandbox::Slurp(box / "run/events.jsonl");
  CHECK(fs::exists(box / "run/events.jsonl"));
  for (const auto& line : Split(events, '\n'))
    if (!line.empty()) CHECK(json::parse(line).contains("kind"));
  CHECK(events.empty());
  const json summary = json::parse(Sandbox::Slurp(box / "run/drive.json"));
  CHECK(summary["status"] == "ok");
  CHECK(summary["hazards"].get<int>() == 0);
  CHECK(fs::exists(box / "run/rover.resolved.json"));
  CHECK(fs::exists(box / "run/sim.resolved.json"));
}

TEST_CASE("rover drive writes a hazard to events.jsonl with time, place, kind and magnitude") {
  const Sandbox box("drive_edge");
  box.Write("flat.json", kFlatScene);
  // 2 m/s east from x = 20 m: off the scene's 30 m edge after about 7 s
  const Run r =
      box.Rover("drive '" + box / "flat.json" +
                "' --cmd '2,0' --duration 10 --start 20,10,0 --out '" + box / "run" + "'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.err);
  const std::vector<std::string> lines = Split(Sandbox::Slurp(box / "run/events.jsonl"), '\n');
  REQUIRE(!lines.empty());
  const json e = json::parse(lines[0]);
  CHECK(e["type"] == "hazard");
  CHECK(e["kind"] == "out_of_map");
  CHECK(e["object"] == "rover");
  REQUIRE(e["p_W"].size() == 3);
  CHECK(e["p_W"][0].get<double>() > 30.0);
  CHECK(e["p_W"][0].get<double>() - 30.0 == doctest::Approx(e["magnitude"].get<double>()));
  CHECK(e["t_s"].get<double>() == doctest::Approx(7.0).epsilon(0.15));
  const json summary = json::parse(Sandbox::Slurp(box / "run/drive.json"));
  CHECK(summary["hazards"].get<int>() == static_cast<int>(lines.size()));
}

TEST_CASE("rover drive refuses a bad rover configuration with exit 2 naming file and field") {
  const Sandbox box("drive_bad");
  box.Write("flat.json", kFlatScene);
  box.Write("bad_radius.json", R"({"wheels": {"radius_m": -1}})");
  box.Write("bad_key.json", R"({"suspension": {"stifness_npm": 4000}})");
  for (const auto& [file, field] : {std::pair{std::string("bad_radius.json"), "radius_m"},
                                    std::pair{std::string("bad_key.json"), "stifness_npm"}}) {
    CAPTURE(file);
    const Run r = box.Rover("drive '" + box / "flat.json" + "' --rover '" + box / file +
                            "' --cmd 0.5,0 --duration 2 --out '" + box / "run" + "'");
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("rover drive") != std::string::npos);
    CHECK(r.err.find(file) != std::string::npos);
    CHECK(r.err.find(field) != std::string::npos);
    CHECK_FALSE(fs::exists(box / "run"));  // nothing half-written
  }
}

TEST_CASE("A physics blow-up ends rover drive with a clear error and keeps the data so far") {
  const Sandbox box("drive_blowup");
  box.Write("flat.json", kFlatScene);
  // valid values, but c·dt/m ≫ 2 at 240 Hz (a 1 kg rover on 1e6 N·s/m dampers): the explicit
  // suspension damper diverges for real within a few steps
  box.Write("stiff.json", R"({"chassis": {"mass_kg": 1},
    "suspension": {"damping_nspm": 1000000, "max_force_n": 10000000}})");
  const Run r = box.Rover("drive '" + box / "flat.json" + "' --rover '" + box / "stiff.json" +
                          "' --cmd 0.5,0 --duration 5 --rate-hz 1000 --out '" + box / "run" + "'");
  CHECK(r.exit_code == 1);
  CHECK(r.err.find("physics blew up") != std::string::npos);
  CHECK(r.err.find("t = ") != std::string::npos);
  const json summary = json::parse(Sandbox::Slurp(box / "run/drive.json"));
  CHECK(summary["status"] == "physics_blowup");
  CHECK(summary["error"].get<std::string>().find("step") != std::string::npos);
  const double t_end = summary["t_s"].get<double>();
  CHECK(t_end < 5.0);
  // the rows up to the blow-up are kept, all finite
  const std::vector<std::string> lines = Split(Sandbox::Slurp(box / "run/trajectory.csv"), '\n');
  REQUIRE(lines.size() >= 3);
  CHECK(Split(lines[0], ',') == TrajectoryColumns());
  const double t_last = std::stod(Split(lines.back(), ',')[0]);
  CHECK(t_last <= t_end + 1e-9);
  CHECK(t_last >= t_end - 2.0 / 240 - 1e-9);  // every step's row up to the last good one
  for (std::size_t i = 1; i < lines.size(); ++i)
    for (const auto& f : Split(lines[i], ',')) CHECK(std::isfinite(std::stod(f)));
  CHECK(fs::exists(box / "run/events.jsonl"));
}

TEST_CASE("rover scan writes a PLY whose points lie at the sensor's ranges on the ground") {
  const Sandbox box("scan");
  box.Write("flat.json", kFlatScene);
  for (const std::string sensor : {"lidar", "depth"}) {
    CAPTURE(sensor);
    const std::string ply = box / (sensor + ".ply");
    const Run r = box.Rover("scan '" + box / "flat.json" + "' --pose 15,10,0.5 --sensor " + sensor +
                            " --out '" + ply + "'");
    REQUIRE_MESSAGE(r.exit_code == 0, r.err);
    // the sensor origin the command prints
    double ox = 0, oy = 0, oz = 0;
    const auto at = r.out.find("sensor at (");
    REQUIRE(at != std::string::npos);
    REQUIRE(std::sscanf(r.out.c_str() + at, "sensor at (%lf, %lf, %lf)", &ox, &oy, &oz) == 3);
    const std::vector<std::string> lines = Split(Sandbox::Slurp(ply), '\n');
    REQUIRE(lines.size() > 10);
    CHECK(lines[0] == "ply");
    int declared = -1;
    std::size_t body = 0;
    for (std::size_t i = 0; i < lines.size(); ++i) {
      if (lines[i].rfind("element vertex ", 0) == 0) declared = std::stoi(lines[i].substr(15));
      if (lines[i] == "end_header") {
        body = i + 1;
        break;
      }
    }
    REQUIRE(body > 0);
    CHECK(declared == static_cast<int>(lines.size() - body));
    CHECK(declared > 1000);
    // every point: on the level ground (the scene's height, the same everywhere), at its
    // stated range from the sensor (the range noise moves the point along its ray with it)
    double ground_z = 0.0;
    int n = 0, off_ground = 0, off_range = 0;
    for (std::size_t i = body; i < lines.size(); ++i) {
      double x, y, z, range;
      REQUIRE(std::sscanf(lines[i].c_str(), "%lf %lf %lf %lf", &x, &y, &z, &range) == 4);
      const double d = std::sqrt((x - ox) * (x - ox) + (y - oy) * (y - oy) + (z - oz) * (z - oz));
      off_range += std::abs(d - range) > 2e-3;  // the printed origin is rounded to 1 mm
      if (n == 0) ground_z = z;
      off_ground += std::abs(z - ground_z) > 0.2;
      ++n;
    }
    MESSAGE(n << " points; ground at z = " << ground_z << ", sensor at z = " << oz);
    CHECK(off_range == 0);
    CHECK(off_ground == 0);
    CHECK(oz - ground_z > 1.5);  // the mast is ~1.8 m above the ground

    // in the sensor frame each point is its ray's direction × its range (4-decimal PLY)
    const Run rs = box.Rover("scan '" + box / "flat.json" + "' --pose 15,10,0.5 --sensor " +
                             sensor + " --frame sensor --out '" + ply + "'");
    REQUIRE_MESSAGE(rs.exit_code == 0, rs.err);
    const std::vector<std::string> sl = Split(Sandbox::Slurp(ply), '\n');
    REQUIRE(sl.size() == lines.size());
    int off_norm = 0;
    for (std::size_t i = body; i < sl.size(); ++i) {
      double x, y, z, range;
      REQUIRE(std::sscanf(sl[i].c_str(), "%lf %lf %lf %lf", &x, &y, &z, &range) == 4);
      off_norm += std::abs(std::sqrt(x * x + y * y + z * z) - range) > 2e-4;
      // the same seed: the same ranges as the world-frame file
      double wx, wy, wz, wrange;
      std::sscanf(lines[i].c_str(), "%lf %lf %lf %lf", &wx, &wy, &wz, &wrange);
      off_norm += range != wrange;
    }
    CHECK(off_norm == 0);
  }
}
