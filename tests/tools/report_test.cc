#include "tools/report.h"

#include <doctest/doctest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "nav/io/json_archive.h"
#include "tools/image_io.h"
#include "tools/plots.h"

namespace rover::tools {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  TempDir() {
    static int counter = 0;
    path = fs::temp_directory_path() /
           ("rover-report-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
};

void WriteText(const fs::path& p, const std::string& s) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << s;
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

RunMetrics Run(const std::string& scene, const std::string& mode, std::uint64_t seed, bool success,
               double time_s, double distance_m, double energy_wh, int hazards) {
  RunMetrics m;
  m.scene = scene;
  m.mode = mode;
  m.classifier = mode == "multi" ? "image" : "none";
  m.seed = seed;
  m.success = success;
  m.outcome = success ? "success" : "hazard";
  m.failure_reason = success ? "" : "rock strike";
  m.time_s = time_s;
  m.distance_m = distance_m;
  m.energy_wh = energy_wh;
  m.hazards = hazards;
  return m;
}

// a trajectory.csv with the full column set; rows (t, x, mode, true class)
std::string TrajectoryCsv(
    const std::vector<std::tuple<double, double, std::string, std::string>>& rows) {
  std::string s;
  for (std::size_t i = 0; i < kTrajectoryColumns.size(); ++i) {
    if (i) s += ',';
    s += kTrajectoryColumns[i];
  }
  s += "\n";
  for (const auto& [t, x, mode, cls] : rows) {
    std::ostringstream o;
    // t x y z yaw roll pitch est_x est_y est_yaw speed cmd_v cmd_w mode class true_class power
    // energy goal_distance est_roll est_pitch
    o << t << "," << x << ",0.5,0,0,0,0," << x << ",0.5,0,0.4,0.4,0," << mode << "," << cls << ","
      << cls << "," << 100 + t << "," << t / 36 << "," << 50 - x << ",0,0\n";
    s += o.str();
  }
  return s;
}

void WriteRun(const fs::path& dir, const RunMetrics& m, const std::string& trajectory = "") {
  WriteText(dir / "metrics.json", nav::io::ToJson(m).dump(2));
  if (!trajectory.empty()) WriteText(dir / "trajectory.csv", trajectory);
}

// flat: efficient ×2 (both succeed), conservative ×2 (one fails); mixed: multi ×2 and
// conservative ×2 with mode splits
void WriteFixture(const fs::path& root) {
  WriteRun(
      root / "flat/efficient/seed-1", Run("flat", "efficient", 1, true, 100, 50, 10, 0),
      TrajectoryCsv(
          {{0, 0, "efficient", "flat"}, {1, 1, "efficient", "flat"}, {2, 2, "efficient", "flat"}}));
  RunMetrics drifted = Run("flat", "efficient", 2, true, 120, 52, 14, 1);
  drifted.final_goal_distance_m = 1.25;
  drifted.pose_error_final_m = 0.5;
  drifted.pose_error_max_m = 0.75;
  WriteRun(root / "flat/efficient/seed-2", drifted);
  WriteRun(root / "flat/conservative/seed-1", Run("flat", "conservative", 1, true, 400, 50, 30, 0));
  WriteRun(root / "flat/conservative/seed-2", Run("flat", "conservative", 2, false, 50, 8, 20, 2));

  RunMetrics a = Run("mixed", "multi", 1, true, 300, 100, 40, 0);
  a.efficient = {100, 50, 10};
  a.safe = {80, 30, 12};
  a.conservative = {120, 20, 18};
  a.efficient_exposure = {40, 8, 2};
  a.safe_exposure = {5, 20, 5};
  a.conservative_exposure = {0, 5, 15};
  a.mode_switches = 4;
  a.classifier_calls = 10;
  a.classifier_latency_mean_s = 2.0;
  a.classifications_scored = 8;
  a.classifications_correct = 6;
  RunMetrics b = Run("mixed", "multi", 2, true, 340, 104, 44, 0);
  b.efficient = {120, 54, 12};
  b.safe = {100, 30, 14};
  b.conservative = {120, 20, 18};
  b.efficient_exposure = {44, 8, 2};
  b.safe_exposure = {5, 20, 5};
  b.conservative_exposure = {0, 5, 15};
  b.mode_switches = 6;
  b.classifier_calls = 30;
  b.classifier_latency_mean_s = 4.0;
  b.classifications_scored = 12;
  b.classifications_correct = 12;
  RunMetrics c1 = Run("mixed", "conservative", 1, true, 600, 100, 80, 0);
  c1.conservative = {600, 100, 80};
  RunMetrics c2 = Run("mixed", "conservative", 2, true, 640, 100, 84, 0);
  c2.conservative = {640, 100, 84};
  // stints of seed 1: E 0-2 s, S 2-4 s, E 4-5 s, C 5-6 s (ends at the last row)
  WriteRun(root / "mixed/multi-image/seed-1", a,
           TrajectoryCsv({{0, 0, "efficient", "flat"},
                          {1, 1, "efficient", "flat"},
                          {2, 2, "safe", "rocky"},
                          {3, 3, "safe", "rocky"},
                          {4, 4, "efficient", "flat"},
                          {5, 5, "conservative", "challenging"},
                          {6, 6, "conservative", "challenging"}}));
  WriteRun(root / "mixed/multi-image/seed-2", b);
  WriteRun(root / "mixed/conservative/seed-1", c1);
  WriteRun(root / "mixed/conservative/seed-2", c2);
}

const Table2Row& Row2(const Report& r, const std::string& scene, const std::string& group) {
  for (const auto& row : r.table2) {
    if (row.scene == scene && row.group == group) return row;
  }
  FAIL("no Table II row " << scene << " " << group);
  return r.table2.front();
}

}  // namespace

TEST_CASE("FindRuns merges run directories, skipping duplicates, half runs and staging dirs") {
  TempDir tmp;
  WriteFixture(tmp.path / "host1");
  // host2 holds a copy of one run, a half run and a staging directory
  WriteRun(tmp.path / "host2/flat/efficient/seed-1",
           Run("flat", "efficient", 1, true, 100, 50, 10, 0));
  WriteText(tmp.path / "host2/flat/safe/seed-1/trajectory.csv", "t_s\n");
  WriteRun(tmp.path / "host2/flat/safe/.seed-3.staging-123",
           Run("flat", "safe", 3, true, 1, 1, 1, 0));
  std::vector<std::string> warnings;
  const auto runs = FindRuns({tmp.path / "host1", tmp.path / "host2"}, &warnings);
  CHECK(runs.size() == 8u);
  REQUIRE(warnings.size() == 1u);
  CHECK(warnings[0].find("the same run as") != std::string::npos);
  CHECK_THROWS_WITH_AS(FindRuns({tmp.path / "nowhere"}), doctest::Contains("not a directory"),
                       std::runtime_error);
}

TEST_CASE("Table II gives success rates, means over successful runs and ratios to conservative") {
  TempDir tmp;
  WriteFixture(tmp.path);
  const Report r = BuildReport(FindRuns({tmp.path}));
  REQUIRE(r.table2.size() == 4u);
  // sorted by scene, then mode rank
  CHECK(r.table2[0].scene == "flat");
  CHECK(r.table2[0].group == "efficient");
  CHECK(r.table2[1].group == "conservative");
  CHECK(r.table2[2].scene == "mixed");
  CHECK(r.table2[2].group == "conservative");
  CHECK(r.table2[3].group == "multi-image");

  const Table2Row& e = Row2(r, "flat", "efficient");
  CHECK(e.runs == 2);
  CHECK(e.success_rate == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(e.mean_time_s == doctest::Approx(110.0).epsilon(1e-12));
  CHECK(e.mean_energy_wh == doctest::Approx(12.0).epsilon(1e-12));
  CHECK(e.mean_distance_m == doctest::Approx(51.0).epsilon(1e-12));
  CHECK(e.hazards == 1);
  CHECK(e.runs_with_hazards == 1);
  CHECK(e.time_ratio_to_conservative == doctest::Approx(110.0 / 400.0).epsilon(1e-12));
  const Table2Row& c = Row2(r, "flat", "conservative");
  CHECK(c.successes == 1);
  CHECK(c.success_rate == doctest::Approx(0.5).epsilon(1e-12));
  CHECK(c.mean_time_s == doctest::Approx(400.0).epsilon(1e-12));    // the failed run left out
  CHECK(c.mean_energy_wh == doctest::Approx(25.0).epsilon(1e-12));  // every run
  CHECK(c.hazards == 2);
  CHECK(c.time_ratio_to_conservative == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(Row2(r, "mixed", "multi-image").time_ratio_to_conservative ==
        doctest::Approx(320.0 / 620.0).epsilon(1e-12));
}

TEST_CASE("Table III compares multi-mode with the conservative baseline per mode and in total") {
  TempDir tmp;
  WriteFixture(tmp.path);
  const Report r = BuildReport(FindRuns({tmp.path}));
  REQUIRE(r.table3.size() == 1u);
  const Table3Row& t = r.table3[0];
  CHECK(t.scene == "mixed");
  CHECK(t.group == "multi-image");
  CHECK(t.runs == 2);
  CHECK(t.baseline_runs == 2);
  CHECK(t.multi.efficient.time_s == doctest::Approx(110.0).epsilon(1e-12));
  CHECK(t.multi.efficient.distance_m == doctest::Approx(52.0).epsilon(1e-12));
  CHECK(t.multi.safe.energy_wh == doctest::Approx(13.0).epsilon(1e-12));
  CHECK(t.multi.conservative.time_s == doctest::Approx(120.0).epsilon(1e-12));
  CHECK(t.multi.total.time_s == doctest::Approx(320.0).epsilon(1e-12));
  CHECK(t.multi.total.distance_m == doctest::Approx(102.0).epsilon(1e-12));
  CHECK(t.multi.total.energy_wh == doctest::Approx(42.0).epsilon(1e-12));
  CHECK(t.baseline.conservative.time_s == doctest::Approx(620.0).epsilon(1e-12));
  CHECK(t.baseline.efficient.time_s == doctest::Approx(0.0));
  CHECK(t.time_ratio == doctest::Approx(320.0 / 620.0).epsilon(1e-12));
  CHECK(t.distance_ratio == doctest::Approx(1.02).epsilon(1e-12));
  CHECK(t.energy_ratio == doctest::Approx(42.0 / 82.0).epsilon(1e-12));
  CHECK(t.success_rate == doctest::Approx(1.0));
  CHECK(t.hazards == 0);
  // time on each true ground class, from seed 1's trajectory (the only multi run with one):
  // flat rows 0-1, 1-2 and 4-5, rocky 2-3 and 3-4, challenging 5-6; the baseline has none
  CHECK(t.time_on_class_s[0] == doctest::Approx(3.0));
  CHECK(t.time_on_class_s[1] == doctest::Approx(2.0));
  CHECK(t.time_on_class_s[2] == doctest::Approx(1.0));
  CHECK(std::isnan(t.baseline_time_on_class_s[0]));
}

TEST_CASE("Table III's floor: the ground each run drove at its modes' set speeds") {
  TempDir tmp;
  const std::string speeds =
      R"({"nav": {"efficient": {"speed_mps": 2.0}, "safe": {"speed_mps": 0.8},)"
      R"( "conservative": {"speed_mps": 0.5}}})";
  // multi: 45 m flat, 33 m rocky, 22 m challenging (seed 1); 49, 33, 22 (seed 2)
  RunMetrics a = Run("x", "multi", 1, true, 300, 100, 40, 0);
  a.efficient_exposure = {40, 8, 2};
  a.safe_exposure = {5, 20, 5};
  a.conservative_exposure = {0, 5, 15};
  RunMetrics b = a;
  b.seed = 2;
  b.efficient_exposure.flat_m = 44;
  // conservative: 100 m and 104 m; a third run without a config.json has no floor
  RunMetrics c1 = Run("x", "conservative", 1, true, 600, 100, 80, 0);
  c1.conservative_exposure = {50, 30, 20};
  RunMetrics c2 = c1;
  c2.seed = 2;
  c2.conservative_exposure.flat_m = 54;
  RunMetrics c3 = c1;
  c3.seed = 3;
  WriteRun(tmp.path / "a", a);
  WriteRun(tmp.path / "b", b);
  WriteRun(tmp.path / "c1", c1);
  WriteRun(tmp.path / "c2", c2);
  WriteRun(tmp.path / "c3", c3);
  for (const char* d : {"a", "b", "c1", "c2"}) WriteText(tmp.path / d / "config.json", speeds);
  const std::vector<RunRecord> runs = FindRuns({tmp.path});
  REQUIRE(runs.size() == 5u);
  CHECK(FloorTime(runs[0]) == doctest::Approx(45 / 2.0 + 33 / 0.8 + 22 / 0.5));
  CHECK(std::isnan(FloorTime(runs[4])));  // c3: no speeds
  const Report r = BuildReport(runs);
  REQUIRE(r.table3.size() == 1u);
  const Table3Row& t = r.table3[0];
  CHECK(t.floor_time_s == doctest::Approx((107.75 + 109.75) / 2));
  CHECK(t.baseline_floor_time_s == doctest::Approx((200.0 + 208.0) / 2));
  CHECK(t.floor_time_ratio == doctest::Approx(108.75 / 204.0));
  CHECK(Table3Csv(r).find(",floor_time_ratio\n") != std::string::npos);
  CHECK(ReportMarkdown(r, {}).find("time ratio 0.533") != std::string::npos);
}

TEST_CASE("Mode-switch metrics: switches, dwell, stints, exposure and pooled accuracy") {
  TempDir tmp;
  WriteFixture(tmp.path);
  const Report r = BuildReport(FindRuns({tmp.path}));
  const ModeRow* m = nullptr;
  for (const auto& row : r.modes) {
    if (row.scene == "mixed" && row.group == "multi-image") m = &row;
  }
  REQUIRE(m != nullptr);
  CHECK(m->mean_switches == doctest::Approx(5.0).epsilon(1e-12));
  CHECK(m->dwell_s[0] == doctest::Approx(110.0).epsilon(1e-12));
  CHECK(m->dwell_s[1] == doctest::Approx(90.0).epsilon(1e-12));
  CHECK(m->dwell_s[2] == doctest::Approx(120.0).epsilon(1e-12));
  // seed 1's trajectory only (seed 2 has none): E stints 2 s and 1 s, S 2 s, C 1 s
  CHECK(m->mean_stint_s[0] == doctest::Approx(1.5).epsilon(1e-12));
  CHECK(m->mean_stint_s[1] == doctest::Approx(2.0).epsilon(1e-12));
  CHECK(m->mean_stint_s[2] == doctest::Approx(1.0).epsilon(1e-12));
  CHECK(m->exposure_m[0][0] == doctest::Approx(42.0).epsilon(1e-12));
  CHECK(m->exposure_m[0][1] == doctest::Approx(8.0).epsilon(1e-12));
  CHECK(m->exposure_m[1][1] == doctest::Approx(20.0).epsilon(1e-12));
  CHECK(m->exposure_m[2][2] == doctest::Approx(15.0).epsilon(1e-12));
  CHECK(m->classifications_scored == 20);
  CHECK(m->classifier_accuracy == doctest::Approx(18.0 / 20.0).epsilon(1e-12));  // pooled
  CHECK(m->classifier_latency_mean_s ==
        doctest::Approx((10 * 2.0 + 30 * 4.0) / 40.0).epsilon(1e-12));
  // single-mode runs without classifications have no accuracy
  for (const auto& row : r.modes) {
    if (row.group == "efficient") CHECK(std::isnan(row.classifier_accuracy));
  }
}

TEST_CASE("ModeStints measures contiguous stretches from row to row") {
  Trajectory tr;
  tr.t_s = {0, 0.1, 0.2, 0.3, 0.4, 0.5};
  tr.mode = {-1, 0, 0, 2, 2, 0};
  const auto st = ModeStints(tr);
  CHECK(st[0].second == 2);
  CHECK(st[0].first == doctest::Approx(0.2).epsilon(1e-12));  // 0.1-0.3, 0.5-0.5
  CHECK(st[1].second == 0);
  CHECK(st[2].second == 1);
  CHECK(st[2].first == doctest::Approx(0.2).epsilon(1e-12));
}

TEST_CASE("A malformed trajectory.csv is reported with its line and column") {
  TempDir tmp;
  std::string csv = TrajectoryCsv({{0, 0, "safe", "flat"}, {1, 1, "safe", "flat"}});
  csv.replace(csv.rfind("\n1,1,"), 5, "\n1,x,");
  WriteText(tmp.path / "trajectory.csv", csv);
  CHECK_THROWS_WITH_AS(ReadTrajectoryCsv(tmp.path / "trajectory.csv"),
                       doctest::Contains("line 3: x_m: not a number: 'x'"), std::runtime_error);
  WriteText(tmp.path / "t2.csv", "t_s,x_m\n0,0\n");
  CHECK_THROWS_WITH_AS(ReadTrajectoryCsv(tmp.path / "t2.csv"), doctest::Contains("no column 'y_m'"),
                       std::runtime_error);
}

TEST_CASE("A trajectory.csv written before the estimated-attitude columns still reads") {
  TempDir tmp;
  // the 19 columns of earlier runs: columns are found by name, so run directories from before
  // est_roll_rad and est_pitch_rad were added still report
  std::string header;
  for (std::size_t i = 0; i + 2 < kTrajectoryColumns.size(); ++i)
    header += std::string(i ? "," : "") + kTrajectoryColumns[i];
  REQUIRE(std::string(kTrajectoryColumns[kTrajectoryColumns.size() - 2]) == "est_roll_rad");
  WriteText(tmp.path / "trajectory.csv",
            header + "\n0,1,0.5,0,0,0,0,1,0.5,0,0.4,0.4,0,safe,rocky,rocky,100,0,49\n" +
                "0.1,1.04,0.5,0,0,0,0,1.04,0.5,0,0.4,0.4,0,safe,rocky,rocky,101,0.01,48.96\n");
  const Trajectory tr = ReadTrajectoryCsv(tmp.path / "trajectory.csv");
  REQUIRE(tr.t_s.size() == 2u);
  CHECK(tr.x_m[1] == doctest::Approx(1.04));
  CHECK(tr.power_w[1] == doctest::Approx(101.0));
}

TEST_CASE("WriteReport writes Markdown, CSV and PNG plots") {
  TempDir tmp;
  WriteFixture(tmp.path / "runs");
  const Report r = BuildReport(FindRuns({tmp.path / "runs"}));
  const fs::path out = tmp.path / "report";
  const auto plots = WriteReport(r, out);
  // trajectories of the two runs that have one, a time series per group that has one, bars
  // per scene
  CHECK(plots.size() == 2u + 2u + 2u);
  for (const auto& p : plots) {
    CAPTURE(p);
    const Image8 img = ReadImage((out / p).string());
    CHECK(img.width > 100);
    CHECK(img.height > 100);
  }
  const std::string t2 = ReadText(out / "table2.csv");
  CHECK(t2.find("flat,efficient,2,2,1,110,12,51,1,1,0.275\n") != std::string::npos);
  CHECK(t2.find("flat,conservative,2,1,0.5,400,25,29,2,1,1\n") != std::string::npos);
  const std::string t3 = ReadText(out / "table3.csv");
  CHECK(t3.find("baseline_hazards,time_on_flat_s,time_on_rocky_s,time_on_challenging_s,"
                "baseline_time_on_flat_s,baseline_time_on_rocky_s,"
                "baseline_time_on_challenging_s,floor_time_s,baseline_floor_time_s,"
                "floor_time_ratio\n") != std::string::npos);
  // (no config.json in the fixture: no floor)
  CHECK(t3.find("mixed,multi-image,2,total,320,102,42,620,100,82,0.516129,1.02,0.512195,1,1,0,0,3,"
                "2,1,,,,,,\n") != std::string::npos);
  const std::string md = ReadText(out / "report.md");
  CHECK(md.find("## Table II") != std::string::npos);
  CHECK(md.find("| flat | efficient | 2 | 100 % | 110.0 | 12.00 | 51.0 | 1 (1) | 0.275 |") !=
        std::string::npos);
  // each run with its hazards, switches, guard holds, skips, goal distance and pose error
  // (end / largest)
  CHECK(md.find("| 1 | 0 | 0 | 0 | 1.25 | 0.50 / 0.75 |") != std::string::npos);
  CHECK(fs::exists(out / "modes.csv"));
  // the trajectory plot colours the path by mode: efficient green pixels exist
  const Image8 traj = ReadImage((out / plots[0]).string());
  const auto green = ModeColour(0);
  int n_green = 0;
  for (std::size_t i = 0; i + 2 < traj.data.size(); i += 3) {
    n_green +=
        traj.data[i] == green[0] && traj.data[i + 1] == green[1] && traj.data[i + 2] == green[2];
  }
  CHECK(n_green > 100);
  // a second report into the same directory replaces it
  WriteReport(r, out);
  CHECK(fs::exists(out / "report.md"));
}

}  // namespace rover::tools
