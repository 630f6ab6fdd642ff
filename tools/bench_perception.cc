// `rover bench perception`: update times of the safe mode's obstacle map (fast path and OctoMap's
// naive insertPointCloud on the same cloud) and of the conservative mode's elevation map and
// costmap at the default sensor sizes, on a generated scene; with --table1, the geometric
// classifier on the paper's twelve Table I presets beside the paper's figures.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "nav/io/json_archive.h"
#include "perception/elevation_map.h"
#include "perception/geometric_classifier.h"
#include "perception/octomap/obstacle_mapper.h"
#include "perception/traversability_cost.h"
#include "sim/world.h"
#include "tools/atomic_file.h"
#include "tools/benches.h"
#include "tools/cli.h"
#include "tools/perception_setup.h"
#include "tools/scene_loader.h"

namespace rover::tools {

namespace {

using Clock = std::chrono::steady_clock;

double Ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

struct Timing {
  double median_ms{0}, mean_ms{0}, max_ms{0};
  int n{0};
};

Timing Summarise(std::vector<double> ms) {
  Timing t;
  t.n = static_cast<int>(ms.size());
  if (ms.empty()) return t;
  for (double m : ms) t.mean_ms += m / ms.size();
  t.max_ms = *std::max_element(ms.begin(), ms.end());
  std::sort(ms.begin(), ms.end());
  t.median_ms = ms[ms.size() / 2];
  return t;
}

nlohmann::json ToJson(const Timing& t) {
  return {{"median_ms", t.median_ms}, {"mean_ms", t.mean_ms}, {"max_ms", t.max_ms}, {"n", t.n}};
}

void PrintRow(const char* what, const Timing& t, const char* target) {
  std::printf("  %-44s %9.2f %9.2f %9.2f  %s\n", what, t.median_ms, t.mean_ms, t.max_ms, target);
}

// the paper's Table I (geometry-based method): avg rock grid number, slope, slope variance,
// accuracy, per group
struct PaperRow {
  const char* scene;
  double rock_cells, slope_deg, slope_variance, accuracy;
};
constexpr PaperRow kPaperTable1[] = {
    {"flat-1", 0, 0.308, 0.214, 1.0},
    {"flat-2", 0, 0.346, 0.2, 1.0},
    {"flat-3", 0, 3.148, 2.466, 1.0},
    {"flat-4", 0, 6.924, 15.8, 1.0},
    {"rocky-1", 125, 4.152, 52.512, 0.6},
    {"rocky-2", 393.8, 3.714, 138.624, 1.0},
    {"rocky-3", 401, 6.394, 138.244, 1.0},
    {"rocky-4", 698.8, 7.778, 236.166, 1.0},
    {"challenging-1", 835.4, 31.702, 276.424, 0.8},
    {"challenging-2", 344.6, 20.514, 235.796, 0.6},
    {"challenging-3", 414.2, 29.314, 313.148, 1.0},
    {"challenging-4", 183.2, 38.942, 268.054, 1.0},
};

struct Table1Options {
  int depth_turns{4};
  bool lidar{true};
  std::string classifier_path;
};

// The elevation map a rover standing at `pose` builds from one lidar scan and `depth_turns`
// depth frames turning in place (what the classifier sees at a survey stop).
nav::GridMap SenseElevation(const sim::TerrainModel& terrain, const sim::RoverModel& model,
                            const sim::Pose2Spec& pose, const Table1Options& opt,
                            std::uint64_t seed, Eigen::Vector2d* p_WR) {
  const sim::World world(terrain, model, sim::WorldParams{}, pose);
  const Eigen::Isometry3d X_WR = world.state().X_WR;
  std::mt19937_64 rng(seed);
  perception::ElevationMap map({});
  map.MoveTo(X_WR.translation().head<2>());
  if (opt.lidar)
    for (const auto& c : ScanAtPose(world, model, X_WR, RangeSensor::kLidar, 1, 1, rng))
      map.Update(c.points_L, c.X_WL);
  if (opt.depth_turns > 0)
    for (const auto& c :
         ScanAtPose(world, model, X_WR, RangeSensor::kDepth, opt.depth_turns, 1, rng))
      map.Update(c.points_L, c.X_WL);
  *p_WR = X_WR.translation().head<2>();
  return map.ToGridMap();
}

nlohmann::json RunTable1(const Table1Options& opt) {
  const sim::RoverModel model;
  const perception::GeometricClassifierParams params =
      LoadGeometricClassifierParams(opt.classifier_path);
  nlohmann::json rows = nlohmann::json::array();
  std::printf("\nTable I, geometric classifier (this run | paper):\n");
  std::printf("  %-14s %-11s %17s %17s %19s %13s\n", "group", "truth", "rock cells", "slope deg",
              "slope var deg2", "accuracy");
  int total = 0, correct_total = 0;
  for (const auto& paper : kPaperTable1) {
    const sim::TerrainModel terrain = LoadTerrain(paper.scene);
    std::vector<sim::Pose2Spec> poses = terrain.spec.survey_poses;
    if (poses.empty()) poses.push_back(terrain.spec.start);
    double rock = 0, slope = 0, variance = 0;
    int correct = 0, answered = 0;
    nlohmann::json per_pose = nlohmann::json::array();
    std::string truth_name;
    for (std::size_t k = 0; k < poses.size(); ++k) {
      Eigen::Vector2d p_WR;
      const nav::GridMap elevation = SenseElevation(terrain, model, poses[k], opt, 100 + k, &p_WR);
      const auto c = perception::ClassifyGeometric(elevation, p_WR, params);
      const auto truth = terrain.ClassAt({poses[k].x_m, poses[k].y_m});
      truth_name = truth ? sim::ToString(*truth) : "none";
      rock += c.metrics.rock_cells;
      slope += c.metrics.mean_slope_deg;
      variance += c.metrics.slope_variance_deg2;
      std::string answer = "no answer";
      if (perception::Ok(c.result)) {
        ++answered;
        const auto terrain_class = std::get<perception::TerrainAssessment>(c.result).terrain;
        answer = nav::ToString(terrain_class);
        correct += truth && static_cast<int>(*truth) == static_cast<int>(terrain_class);
      }
      per_pose.push_back({{"pose", {poses[k].x_m, poses[k].y_m, poses[k].yaw_rad}},
                          {"truth", truth_name},
                          {"answer", answer},
                          {"metrics", nav::io::ToJson(c.metrics)}});
    }
    const double n = static_cast<double>(poses.size());
    total += static_cast<int>(poses.size());
    correct_total += correct;
    std::printf("  %-14s %-11s %7.1f | %7.1f %7.2f | %7.2f %8.1f | %8.1f %5.0f%% | %3.0f%%\n",
                paper.scene, truth_name.c_str(), rock / n, paper.rock_cells, slope / n,
                paper.slope_deg, variance / n, paper.slope_variance, 100.0 * correct / n,
                100.0 * paper.accuracy);
    rows.push_back({{"scene", paper.scene},
                    {"positions", poses.size()},
                    {"answered", answered},
                    {"accuracy", correct / n},
                    {"avg_rock_cells", rock / n},
                    {"avg_slope_deg", slope / n},
                    {"avg_slope_variance_deg2", variance / n},
                    {"paper",
                     {{"avg_rock_cells", paper.rock_cells},
                      {"avg_slope_deg", paper.slope_deg},
                      {"avg_slope_variance_deg2", paper.slope_variance},
                      {"accuracy", paper.accuracy}}},
                    {"poses", per_pose}});
  }
  std::printf("  overall accuracy %.1f%% (%d of %d); paper (geometry) 91.7%%\n",
              100.0 * correct_total / std::max(1, total), correct_total, total);
  return {{"groups", rows},
          {"overall_accuracy", double(correct_total) / std::max(1, total)},
          {"classifier", nav::io::ToJson(params)},
          {"sensors", {{"lidar", opt.lidar}, {"depth_turns", opt.depth_turns}}}};
}

// calibration ---------------------------------------------------------------------------------

struct CalibrationOptions {
  int scenes_per_recipe{2};  // generated scenes per Table I recipe
  int poses_per_scene{5};
  std::uint64_t seed{7001};  // base seed of the generated scenes and their poses
  std::string out;           // thresholds file written (default: the asset)
};

struct CalibrationSample {
  nav::TerrainClass truth;
  nav::GridMap elevation;
  Eigen::Vector2d p_WR;
  std::string scene;
};

int ClassIndex(nav::TerrainClass c) { return static_cast<int>(c); }

// correct answers per class of the decision rule on the metrics
std::array<int, 3> CorrectPerClass(const std::vector<perception::GeometricMetrics>& metrics,
                                   const std::vector<CalibrationSample>& samples,
                                   const perception::GeometricClassifierParams& p) {
  std::array<int, 3> correct{0, 0, 0};
  for (std::size_t i = 0; i < samples.size(); ++i)
    correct[ClassIndex(samples[i].truth)] +=
        perception::AssessGeometricMetrics(metrics[i], p).terrain == samples[i].truth;
  return correct;
}

// balanced accuracy: the mean over the classes of the fraction answered right
double Balanced(const std::array<int, 3>& correct, const std::array<int, 3>& count) {
  double sum = 0.0;
  int classes = 0;
  for (int c = 0; c < 3; ++c)
    if (count[c] > 0) sum += static_cast<double>(correct[c]) / count[c], ++classes;
  return classes > 0 ? sum / classes : 0.0;
}

// candidate thresholds: midpoints between consecutive distinct sorted values (and one beyond)
std::vector<double> Midpoints(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  v.erase(std::unique(v.begin(), v.end()), v.end());
  std::vector<double> out;
  for (std::size_t i = 0; i + 1 < v.size(); ++i) out.push_back(0.5 * (v[i] + v[i + 1]));
  if (!v.empty()) out.push_back(v.back() + 1.0);
  return out;
}

// The index of the middle of the longest run of best-scoring candidates (sorted candidates):
// the threshold farthest from the samples on either side among the equally good ones.
std::size_t MiddleOfBest(const std::vector<double>& score) {
  const double best = *std::max_element(score.begin(), score.end());
  std::size_t best_start = 0, best_len = 0;
  for (std::size_t i = 0; i < score.size();) {
    if (score[i] < best - 1e-12) {
      ++i;
      continue;
    }
    std::size_t j = i;
    while (j < score.size() && score[j] >= best - 1e-12) ++j;
    if (j - i > best_len) best_start = i, best_len = j - i;
    i = j;
  }
  return best_start + (best_len - 1) / 2;
}

// Scenes drawn from the Table I recipes (each preset's generator parameters) with seeds and
// survey poses of their own: the same population as the presets, disjoint samples.
std::vector<CalibrationSample> CalibrationScenes(const CalibrationOptions& opt,
                                                 const Table1Options& sensing) {
  const sim::RoverModel model;
  std::vector<std::uint64_t> preset_seeds;
  std::vector<sim::SceneSpec> recipes;
  for (const auto& paper : kPaperTable1) {
    recipes.push_back(LoadSceneSpec(paper.scene));
    preset_seeds.push_back(recipes.back().seed);
  }
  std::vector<CalibrationSample> samples;
  std::printf("calibration scenes (%d per Table I recipe, %d poses each):\n", opt.scenes_per_recipe,
              opt.poses_per_scene);
  for (std::size_t r = 0; r < recipes.size(); ++r) {
    for (int k = 0; k < opt.scenes_per_recipe; ++k) {
      sim::SceneSpec spec = recipes[r];
      spec.seed = opt.seed + 1000 * r + k;
      if (std::find(preset_seeds.begin(), preset_seeds.end(), spec.seed) != preset_seeds.end())
        throw UsageError("--calibrate-seed: " + std::to_string(spec.seed) +
                         " is a Table I preset's seed; calibration scenes must differ");
      spec.name = "calibration-" + std::string(kPaperTable1[r].scene) + "-" + std::to_string(k);
      // survey poses of its own: uniform in the interior, 20 m in view, ≥ 10 m apart
      std::mt19937_64 rng(spec.seed * 0x9E3779B97F4A7C15ull + 1);
      std::uniform_real_distribution<double> ux(15.0, spec.size_x_m - 15.0),
          uy(15.0, spec.size_y_m - 15.0), yaw(-std::numbers::pi, std::numbers::pi);
      spec.survey_poses.clear();
      for (int tries = 0;
           static_cast<int>(spec.survey_poses.size()) < opt.poses_per_scene && tries < 10000;
           ++tries) {
        const sim::Pose2Spec p{ux(rng), uy(rng), yaw(rng)};
        bool apart = true;
        for (const auto& q : spec.survey_poses)
          apart = apart && std::hypot(p.x_m - q.x_m, p.y_m - q.y_m) >= 10.0;
        if (apart) spec.survey_poses.push_back(p);
      }
      spec.Validate();
      const sim::TerrainModel terrain = GenerateSceneTerrain(spec);
      for (std::size_t i = 0; i < spec.survey_poses.size(); ++i) {
        const auto& pose = spec.survey_poses[i];
        const auto truth = terrain.ClassAt({pose.x_m, pose.y_m});
        if (!truth) continue;
        CalibrationSample s;
        s.truth = static_cast<nav::TerrainClass>(static_cast<int>(*truth));
        s.elevation = SenseElevation(terrain, model, pose, sensing, spec.seed + 17 * i, &s.p_WR);
        s.scene = spec.name;
        samples.push_back(std::move(s));
      }
      std::printf("  %-28s seed %llu, %zu poses\n", spec.name.c_str(),
                  static_cast<unsigned long long>(spec.seed), spec.survey_poses.size());
    }
  }
  return samples;
}

// Fits the thresholds of the decision rule to the samples, in two stages: challenging vs the
// rest from the slope metrics (mean slope threshold, optionally the variance rule), then rocky
// vs flat from the rock grid number among the rest, over a grid of the rock-cell definition
// (window and standard-deviation threshold). Each threshold is the middle of the widest range
// that maximises the balanced accuracy.
nlohmann::json Calibrate(const CalibrationOptions& opt, const Table1Options& sensing) {
  const std::vector<CalibrationSample> samples = CalibrationScenes(opt, sensing);
  if (samples.empty()) throw std::runtime_error("calibration: no samples");
  std::array<int, 3> count{0, 0, 0};
  for (const auto& s : samples) ++count[ClassIndex(s.truth)];
  perception::GeometricClassifierParams best =
      LoadGeometricClassifierParams(sensing.classifier_path);

  // stage 1: the slope metrics do not depend on the rock-cell definition
  std::vector<perception::GeometricMetrics> metrics;
  for (const auto& s : samples)
    metrics.push_back(perception::ClassifyGeometric(s.elevation, s.p_WR, best).metrics);
  const auto challenging_score = [&](const perception::GeometricClassifierParams& p) {
    // balanced accuracy of "challenging or not"
    int tp = 0, tn = 0, pos = 0, neg = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const bool truth = samples[i].truth == nav::TerrainClass::kChallenging;
      const bool said = perception::AssessGeometricMetrics(metrics[i], p).terrain ==
                        nav::TerrainClass::kChallenging;
      pos += truth, neg += !truth;
      tp += truth && said, tn += !truth && !said;
    }
    return 0.5 * (pos ? double(tp) / pos : 1.0) + 0.5 * (neg ? double(tn) / neg : 1.0);
  };
  std::vector<double> slopes, variances;
  for (const auto& m : metrics)
    slopes.push_back(m.mean_slope_deg), variances.push_back(m.slope_variance_deg2);
  const std::vector<double> slope_cand = Midpoints(slopes), var_cand = Midpoints(variances);
  // slope rule alone
  perception::GeometricClassifierParams p = best;
  p.challenging_slope_variance_deg2 = 1e9;
  p.challenging_min_slope_deg = 0.0;
  std::vector<double> score;
  for (double t : slope_cand) {
    p.challenging_slope_deg = t;
    score.push_back(challenging_score(p));
  }
  p.challenging_slope_deg = slope_cand[MiddleOfBest(score)];
  double stage1 = challenging_score(p);
  // the variance rule (with a minimum slope) on top, kept only when it answers more right
  for (double t_min : {0.0, 2.0, 4.0, 6.0, 8.0}) {
    perception::GeometricClassifierParams q = p;
    q.challenging_min_slope_deg = t_min;
    std::vector<double> vs;
    for (double t : var_cand) {
      q.challenging_slope_variance_deg2 = t;
      vs.push_back(challenging_score(q));
    }
    const std::size_t k = MiddleOfBest(vs);
    if (vs[k] > stage1 + 1e-9) {
      stage1 = vs[k];
      p.challenging_min_slope_deg = t_min;
      p.challenging_slope_variance_deg2 = var_cand[k];
    }
  }
  best = p;

  // stage 2: rocky vs flat over the rock-cell definitions
  double best_score = -1.0;
  for (double window : {0.3, 0.5}) {
    for (double std_m : {0.03, 0.04, 0.05, 0.06, 0.08, 0.1, 0.12, 0.15}) {
      perception::GeometricClassifierParams q = best;
      q.std_window_m = window;
      q.rock_std_threshold_m = std_m;
      std::vector<perception::GeometricMetrics> m2;
      std::vector<double> rock_cells;
      for (const auto& s : samples) {
        m2.push_back(perception::ClassifyGeometric(s.elevation, s.p_WR, q).metrics);
        rock_cells.push_back(m2.back().rock_cells);
      }
      const std::vector<double> cand = Midpoints(rock_cells);
      std::vector<double> sc;
      for (double t : cand) {
        q.rocky_rock_cells = t;
        sc.push_back(Balanced(CorrectPerClass(m2, samples, q), count));
      }
      const std::size_t k = MiddleOfBest(sc);
      if (sc[k] > best_score + 1e-9) {
        best_score = sc[k];
        best = q;
        best.rocky_rock_cells = std::round(cand[k]);
        metrics = m2;
      }
    }
  }
  best.Validate();

  // report and write
  const std::array<int, 3> correct = CorrectPerClass(metrics, samples, best);
  std::printf(
      "calibrated on %zu poses: flat %d/%d, rocky %d/%d, challenging %d/%d (balanced %.1f%%)\n",
      samples.size(), correct[0], count[0], correct[1], count[1], correct[2], count[2],
      100.0 * Balanced(correct, count));
  std::printf(
      "  rock cells: std > %.3f m in %.1f m windows, rocky from %.0f cells; challenging from "
      "%.2f deg mean slope",
      best.rock_std_threshold_m, best.std_window_m, best.rocky_rock_cells,
      best.challenging_slope_deg);
  if (best.challenging_slope_variance_deg2 < 1e9)
    std::printf(" or %.1f deg2 slope variance with >= %.1f deg",
                best.challenging_slope_variance_deg2, best.challenging_min_slope_deg);
  std::printf("\n");
  const std::string out = opt.out.empty()
                              ? (AssetsDir() / "perception" / "geometric_classifier.json").string()
                              : opt.out;
  WriteFileAtomic(out, nav::io::ToJson(best).dump(2) + "\n");
  std::printf("  wrote %s\n", out.c_str());
  nlohmann::json per_sample = nlohmann::json::array();
  for (std::size_t i = 0; i < samples.size(); ++i)
    per_sample.push_back({{"scene", samples[i].scene},
                          {"p_WR", {samples[i].p_WR.x(), samples[i].p_WR.y()}},
                          {"truth", nav::ToString(samples[i].truth)},
                          {"metrics", nav::io::ToJson(metrics[i])}});
  return {{"samples", per_sample},
          {"correct", {{"flat", correct[0]}, {"rocky", correct[1]}, {"challenging", correct[2]}}},
          {"count", {{"flat", count[0]}, {"rocky", count[1]}, {"challenging", count[2]}}},
          {"balanced_accuracy", Balanced(correct, count)},
          {"params", nav::io::ToJson(best)},
          {"written", out}};
}

}  // namespace

int BenchPerception(const std::vector<std::string>& args) {
  const ParsedArgs a = ParseArgs(args, {{"--scene"},
                                        {"--repeats"},
                                        {"--naive-repeats"},
                                        {"--table1", false},
                                        {"--table1-only", false},
                                        {"--table1-depth-turns"},
                                        {"--classifier"},
                                        {"--calibrate", false},
                                        {"--calibrate-scenes"},
                                        {"--calibrate-poses"},
                                        {"--calibrate-seed"},
                                        {"--calibrate-out"},
                                        {"--json"}});
  if (a.help()) {
    std::printf(
        "usage: rover bench perception [--scene SCENE] [--repeats R] [--naive-repeats N]\n"
        "                              [--table1 | --table1-only] [--table1-depth-turns T]\n"
        "                              [--classifier FILE] [--json FILE]\n\n"
        "Times, at the rover model's default sensors (lidar 32 x 1024, depth 320 x 240) on SCENE\n"
        "(default 'rocky', first survey pose or the start):\n"
        "  obstacle map  Insert (binned keys, clear band) + Extract, on a persistent map, per\n"
        "                lidar cloud; and OctoMap's naive insertPointCloud (free-space ray "
        "casting)\n"
        "                on the same clouds. Targets: <= 30 ms per update, >= 10x faster.\n"
        "  elevation map fuse one cloud (lidar and depth), window copy + inpainting, costmap.\n"
        "                Target: <= 10 ms per update.\n"
        "With --table1 also runs the geometric classifier on the twelve Table I presets "
        "(flat-1..4,\n"
        "rocky-1..4, challenging-1..4) at their survey poses, from one lidar scan plus T depth\n"
        "frames turning in place (default 4), and prints its metrics and accuracy per group "
        "beside\n"
        "the paper's. --table1-only skips the timings.\n\n"
        "With --calibrate (no timings) first fits the geometric classifier's thresholds on scenes\n"
        "generated from the Table I recipes (each preset's terrain and rock parameters) with\n"
        "seeds and survey poses of their own, never the presets themselves: S scenes per recipe\n"
        "(--calibrate-scenes, default 2), P poses each (--calibrate-poses, default 5), seeds\n"
        "SEED + 1000 r + k (--calibrate-seed, default 7001). The rule is fitted in two stages\n"
        "(challenging from mean slope and optionally slope variance, then rocky vs flat from\n"
        "the rock grid number over a grid of rock-cell definitions), each threshold the middle of\n"
        "the widest range of best balanced accuracy. Writes the thresholds to --calibrate-out\n"
        "(default assets/perception/geometric_classifier.json); with --table1 the Table I run\n"
        "then uses them.\n\n"
        "examples:\n  rover bench perception --repeats 20 --table1 --json perception.json\n"
        "  rover bench perception --calibrate --table1 --json calibration.json\n");
    return kExitOk;
  }
  const int repeats = a.GetInt("--repeats", 20);
  const int naive_repeats = a.GetInt("--naive-repeats", 3);
  if (repeats < 1 || repeats > 10000) throw UsageError("--repeats: must be in [1, 10000]");
  if (naive_repeats < 1 || naive_repeats > 100)
    throw UsageError("--naive-repeats: must be in [1, 100]");
  Table1Options t1;
  t1.depth_turns = a.GetInt("--table1-depth-turns", 4);
  if (t1.depth_turns < 0 || t1.depth_turns > 36)
    throw UsageError("--table1-depth-turns: must be in [0, 36]");
  t1.classifier_path = a.GetOr("--classifier", "");
  CalibrationOptions cal;
  cal.scenes_per_recipe = a.GetInt("--calibrate-scenes", cal.scenes_per_recipe);
  if (cal.scenes_per_recipe < 1 || cal.scenes_per_recipe > 50)
    throw UsageError("--calibrate-scenes: must be in [1, 50]");
  cal.poses_per_scene = a.GetInt("--calibrate-poses", cal.poses_per_scene);
  if (cal.poses_per_scene < 1 || cal.poses_per_scene > 9)
    throw UsageError("--calibrate-poses: must be in [1, 9]");
  const int cal_seed = a.GetInt("--calibrate-seed", static_cast<int>(cal.seed));
  if (cal_seed < 0) throw UsageError("--calibrate-seed: must be >= 0");
  cal.seed = static_cast<std::uint64_t>(cal_seed);
  cal.out = a.GetOr("--calibrate-out", "");
  nlohmann::json out;

  if (a.Has("--calibrate")) {
    out["calibration"] = Calibrate(cal, t1);
    t1.classifier_path = out["calibration"]["written"].get<std::string>();
  }
  if (!a.Has("--table1-only") && !a.Has("--calibrate")) {
    const std::string scene = a.GetOr("--scene", "rocky");
    const sim::TerrainModel terrain = LoadTerrain(scene);
    const sim::Pose2Spec pose =
        terrain.spec.survey_poses.empty() ? terrain.spec.start : terrain.spec.survey_poses.front();
    const sim::RoverModel model;
    const sim::World world(terrain, model, sim::WorldParams{}, pose);
    const Eigen::Isometry3d X_WR = world.state().X_WR;
    std::mt19937_64 rng(1);
    // a handful of distinct clouds (fresh noise each), reused round-robin
    const auto lidar = ScanAtPose(world, model, X_WR, RangeSensor::kLidar, 1, 5, rng);
    const auto depth = ScanAtPose(world, model, X_WR, RangeSensor::kDepth, 1, 5, rng);
    const perception::RoverLimits limits = RoverLimitsFromModel(model);
    const perception::ObstacleMapParams op = ObstacleMapParamsFromModel(model);
    const Eigen::Vector3d p_WR = X_WR.translation();

    // obstacle map: fast path on a persistent mapper
    std::vector<double> insert_ms, extract_ms, update_ms;
    perception::ObstacleMapper fast(op);
    perception::ObstacleInsertStats fast_stats;
    for (int r = 0; r < repeats; ++r) {
      const auto& c = lidar[r % lidar.size()];
      const auto t0 = Clock::now();
      fast_stats = fast.Insert(c.points_L, c.X_WL);
      const auto t1c = Clock::now();
      const nav::GridMap grid = fast.Extract(p_WR);
      const auto t2 = Clock::now();
      insert_ms.push_back(Ms(t0, t1c));
      extract_ms.push_back(Ms(t1c, t2));
      update_ms.push_back(Ms(t0, t2));
    }
    // naive insertPointCloud on the same clouds: first into an empty tree, then persistent
    std::vector<double> naive_ms, naive_update_ms;
    perception::ObstacleMapper naive(op);
    for (int r = 0; r < naive_repeats; ++r) {
      const auto& c = lidar[r % lidar.size()];
      const auto t0 = Clock::now();
      naive.InsertWithRayCasting(c.points_L, c.X_WL);
      const auto t1c = Clock::now();
      const nav::GridMap grid = naive.Extract(p_WR);
      const auto t2 = Clock::now();
      naive_ms.push_back(Ms(t0, t1c));
      naive_update_ms.push_back(Ms(t0, t2));
    }

    // elevation map and costmap
    perception::ElevationMap emap({});
    std::vector<double> fuse_lidar_ms, fuse_depth_ms, grid_ms, cost_ms, classify_ms, move_ms;
    perception::TraversabilityCostParams cp;
    cp.limits = limits;
    const perception::GeometricClassifierParams gp =
        LoadGeometricClassifierParams(t1.classifier_path);
    for (int r = 0; r < repeats; ++r) {
      const auto t0 = Clock::now();
      // a small shift every round (the rover moving 0.2 m), so MoveTo's strip clearing is timed
      emap.MoveTo(X_WR.translation().head<2>() + Eigen::Vector2d(0.2 * (r % 2), 0.0));
      const auto t1c = Clock::now();
      emap.Update(lidar[r % lidar.size()].points_L, lidar[r % lidar.size()].X_WL);
      const auto t2 = Clock::now();
      emap.Update(depth[r % depth.size()].points_L, depth[r % depth.size()].X_WL);
      const auto t3 = Clock::now();
      const nav::GridMap g = emap.ToGridMap();
      const auto t4 = Clock::now();
      const nav::GridMap cost = perception::ComputeTraversabilityCost(g, cp);
      const auto t5 = Clock::now();
      const auto cls = perception::ClassifyGeometric(g, X_WR.translation().head<2>(), gp);
      const auto t6 = Clock::now();
      move_ms.push_back(Ms(t0, t1c));
      fuse_lidar_ms.push_back(Ms(t1c, t2));
      fuse_depth_ms.push_back(Ms(t2, t3));
      grid_ms.push_back(Ms(t3, t4));
      cost_ms.push_back(Ms(t4, t5));
      classify_ms.push_back(Ms(t5, t6));
    }

    const Timing upd = Summarise(update_ms), naive_t = Summarise(naive_ms);
    const Timing ins = Summarise(insert_ms);
    std::vector<double> elev_update_ms;
    for (int r = 0; r < repeats; ++r)
      elev_update_ms.push_back(move_ms[r] + fuse_depth_ms[r] + grid_ms[r]);
    const Timing elev = Summarise(elev_update_ms);
    std::printf(
        "rover bench perception: scene %s at (%.1f, %.1f); lidar %d returns of %d rays, "
        "depth %d returns of %d rays\n",
        scene.c_str(), pose.x_m, pose.y_m, static_cast<int>(lidar[0].points_L.size()),
        lidar[0].rays, static_cast<int>(depth[0].points_L.size()), depth[0].rays);
    std::printf("  %-44s %9s %9s %9s\n", "step", "median ms", "mean ms", "max ms");
    PrintRow("obstacle: Insert (lidar cloud)", ins, "");
    PrintRow("obstacle: Extract (20 m grid at 0.5 m)", Summarise(extract_ms), "");
    PrintRow("obstacle: update = Insert + Extract", upd, "target <= 30 ms");
    PrintRow("obstacle: naive insertPointCloud", naive_t, "");
    PrintRow("obstacle: naive insertPointCloud + Extract", Summarise(naive_update_ms), "");
    PrintRow("elevation: MoveTo (0.2 m shift)", Summarise(move_ms), "");
    PrintRow("elevation: fuse lidar cloud", Summarise(fuse_lidar_ms), "");
    PrintRow("elevation: fuse depth cloud", Summarise(fuse_depth_ms), "");
    PrintRow("elevation: ToGridMap + inpainting (200x200)", Summarise(grid_ms), "");
    PrintRow("elevation: update = MoveTo + fuse depth + ToGridMap", elev, "target <= 10 ms");
    PrintRow("costmap: slope, step, roughness, cost", Summarise(cost_ms), "");
    PrintRow("geometric classifier", Summarise(classify_ms), "");
    const double speedup_insert = naive_t.median_ms / std::max(1e-9, ins.median_ms);
    const double speedup_update =
        Summarise(naive_update_ms).median_ms / std::max(1e-9, upd.median_ms);
    std::printf(
        "  naive / fast: %.1fx on the insert, %.1fx on the whole update (target >= 10x); "
        "fast tree %zu leaves, naive tree %zu leaves\n",
        speedup_insert, speedup_update, fast.num_leaves(), naive.num_leaves());
    out["scene"] = scene;
    out["lidar_returns"] = lidar[0].points_L.size();
    out["depth_returns"] = depth[0].points_L.size();
    out["obstacle"] = {{"insert", ToJson(ins)},
                       {"extract", ToJson(Summarise(extract_ms))},
                       {"update", ToJson(upd)},
                       {"naive_insert", ToJson(naive_t)},
                       {"naive_update", ToJson(Summarise(naive_update_ms))},
                       {"speedup_insert", speedup_insert},
                       {"speedup_update", speedup_update},
                       {"voxels_hit", fast_stats.voxels_hit},
                       {"voxels_cleared", fast_stats.voxels_cleared}};
    out["elevation"] = {{"move", ToJson(Summarise(move_ms))},
                        {"fuse_lidar", ToJson(Summarise(fuse_lidar_ms))},
                        {"fuse_depth", ToJson(Summarise(fuse_depth_ms))},
                        {"to_grid", ToJson(Summarise(grid_ms))},
                        {"update", ToJson(elev)},
                        {"cost", ToJson(Summarise(cost_ms))},
                        {"classify", ToJson(Summarise(classify_ms))}};
  }
  if (a.Has("--table1") || a.Has("--table1-only")) out["table1"] = RunTable1(t1);
  if (const auto path = a.Get("--json")) WriteFileAtomic(*path, out.dump(2) + "\n");
  return kExitOk;
}

}  // namespace rover::tools
