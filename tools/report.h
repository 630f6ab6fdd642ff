#pragma once
/// `rover report`: the paper's Tables II and III and the mode-switch metrics from run directories
/// (tools/run_metrics.h), wherever they were produced.
///
/// Grouping: runs are grouped by (scene, mode, classifier); a group's label is the mode, or
/// "multi-<classifier>" for multi-mode runs. The same (scene, mode, classifier, seed) found twice
/// (a sweep copied from two machines) counts once, the first found in path order.
#include <array>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "tools/run_metrics.h"

namespace rover::tools {

/// The per-tick columns of trajectory.csv that the report uses. Modes and classes are indices
/// 0 efficient/flat, 1 safe/rocky, 2 conservative/challenging, -1 none or unknown.
struct Trajectory {
  std::vector<double> t_s, x_m, y_m, speed_mps, power_w;
  std::vector<int> mode, true_class;
};

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// One complete run directory.
struct RunRecord {
  std::filesystem::path dir;
  RunMetrics metrics;
  Trajectory trajectory;  ///< empty when the directory has no readable trajectory.csv
  /// The modes' set speeds (efficient, safe, conservative) from the run's config.json
  /// (nav.<mode>.speed_mps); NaN when it has none.
  std::array<double, 3> mode_speed_mps{kNaN, kNaN, kNaN};
};

/// The run's floor: its time had it driven the ground it drove (RunMetrics' class exposures) at
/// its modes' set speeds throughout, with no turn, stop, slowing or acceleration; a multi-mode
/// run in the mode of each ground's class (flat efficient, rocky safe, challenging
/// conservative), a single-mode run in its mode. NaN when a speed is unknown.
double FloorTime(const RunRecord& run);

/// Reads trajectory.csv by its header names (tools/run_metrics.h kTrajectoryColumns).
/// @throws std::runtime_error "path: line N: ..." for a missing column or a malformed number.
Trajectory ReadTrajectoryCsv(const std::filesystem::path& path);

/// Every complete run (a valid metrics.json) under `roots`, searched recursively, in path order,
/// duplicates removed. Directories being staged (names starting with '.') are not entered.
/// `warnings` (may be null) receives one line per skipped duplicate or unreadable trajectory.
/// @throws std::runtime_error for a root that is not a directory.
std::vector<RunRecord> FindRuns(const std::vector<std::filesystem::path>& roots,
                                std::vector<std::string>* warnings = nullptr);

/// Table II: one row per scene and group.
struct Table2Row {
  std::string scene;
  std::string group;  ///< mode, or multi-<classifier>
  int runs{0};
  int successes{0};
  double success_rate{0.0};
  double mean_time_s{kNaN};     ///< over successful runs; NaN when none succeeded
  double mean_energy_wh{0.0};   ///< over all runs
  double mean_distance_m{0.0};  ///< over all runs
  int hazards{0};               ///< hazard events summed over the runs
  int runs_with_hazards{0};
  double time_ratio_to_conservative{kNaN};  ///< mean_time_s / conservative's on the scene
};

/// Per-mode and total time, distance, energy: means over a group's runs.
struct SplitMeans {
  ModeSplit efficient, safe, conservative, total;
};

/// Table III: a multi-mode group against the conservative baseline on one scene.
struct Table3Row {
  std::string scene;
  std::string group;  ///< multi-<classifier>
  int runs{0};
  int baseline_runs{0};     ///< conservative runs on the scene
  SplitMeans multi;         ///< means over all multi runs
  SplitMeans baseline;      ///< means over all conservative runs
  double time_ratio{kNaN};  ///< multi.total / baseline.total
  double distance_ratio{kNaN};
  double energy_ratio{kNaN};
  double success_rate{0.0};
  double baseline_success_rate{0.0};
  int hazards{0};  ///< summed over the multi runs
  int baseline_hazards{0};
  /// Mean time per run on ground of each true class (flat, rocky, challenging: trajectory.csv's
  /// true_class, the ground under the rover), whatever the mode: where the multi-mode gains.
  /// Means over the runs with a trajectory.csv; NaN when none has one.
  std::array<double, 3> time_on_class_s{0.0, 0.0, 0.0};
  std::array<double, 3> baseline_time_on_class_s{0.0, 0.0, 0.0};
  /// FloorTime means over the runs that have one (NaN when none does), and their ratio: the
  /// time ratio the scene's ground allows at the set speeds, the part of time_ratio that is
  /// the terrain's rather than the driving's.
  double floor_time_s{kNaN};
  double baseline_floor_time_s{kNaN};
  double floor_time_ratio{kNaN};
};

/// Mode-switch metrics per scene and group (means over runs unless noted).
struct ModeRow {
  std::string scene;
  std::string group;
  int runs{0};
  double mean_switches{0.0};
  /// Mean time in each mode per run, and the mean length of one stint in it (a contiguous
  /// stretch of trajectory.csv rows in that mode; NaN with no stint).
  std::array<double, 3> dwell_s{0.0, 0.0, 0.0};
  std::array<double, 3> mean_stint_s{kNaN, kNaN, kNaN};
  /// exposure_m[mode][true class]: mean distance driven in the mode on ground of the class.
  std::array<std::array<double, 3>, 3> exposure_m{};
  int classifications_scored{0};  ///< summed
  int classifications_correct{0};
  double classifier_accuracy{kNaN};  ///< correct / scored; NaN when nothing was scored
  int classifier_calls{0};           ///< summed
  int classifier_failures{0};
  double classifier_latency_mean_s{kNaN};  ///< call-weighted mean over runs
};

struct Report {
  std::vector<RunRecord> runs;
  std::vector<Table2Row> table2;
  std::vector<Table3Row> table3;
  std::vector<ModeRow> modes;
  std::vector<std::string> warnings;
};

/// The group label of a run: its mode, or "multi-<classifier>".
std::string GroupLabel(const RunMetrics& m);

/// Aggregates the runs (pure: no I/O). Rows are sorted by scene, then efficient, safe,
/// conservative, multi-*.
Report BuildReport(std::vector<RunRecord> runs);

/// Stints: mean length of a contiguous stretch per mode along a trajectory (sampled at its rows;
/// a stint's length is from its first row to the next stint's first row, or to the last row).
/// Returns {total stint time, stint count} per mode.
std::array<std::pair<double, int>, 3> ModeStints(const Trajectory& trajectory);

std::string Table2Csv(const Report& report);
std::string Table3Csv(const Report& report);
std::string ModesCsv(const Report& report);
/// report.md: the three tables, the runs, and links to the plots in `plot_files` (relative).
std::string ReportMarkdown(const Report& report, const std::vector<std::string>& plot_files);

/// Writes report.md, table2.csv, table3.csv, modes.csv and plots/*.png into `out_dir`, staged
/// and moved into place (tools/atomic_file.h). Returns the plot files written (relative).
std::vector<std::string> WriteReport(const Report& report, const std::filesystem::path& out_dir);

}  // namespace rover::tools
