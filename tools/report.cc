#include "tools/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include "nav/io/json_archive.h"
#include "nav/mode.h"
#include "nav/terrain_class.h"
#include "tools/atomic_file.h"
#include "tools/image_io.h"
#include "tools/plots.h"

namespace rover::tools {

namespace fs = std::filesystem;

namespace {

const std::array<const char*, 3> kModeNames = {"efficient", "safe", "conservative"};
const std::array<const char*, 3> kClassNames = {"flat", "rocky", "challenging"};

int IndexOf(const std::array<const char*, 3>& names, const std::string& s) {
  for (int i = 0; i < 3; ++i) {
    if (s == names[static_cast<std::size_t>(i)]) return i;
  }
  return -1;
}

// a scene given as a path is named by its stem, as `rover sweep` names its directory
std::string SceneLabel(const std::string& scene) {
  const bool is_path = scene.find('/') != std::string::npos ||
                       (scene.size() > 5 && scene.substr(scene.size() - 5) == ".json");
  if (!is_path) return scene;
  fs::path p(scene);
  if (p.filename().empty()) p = p.parent_path();
  return p.stem().string();
}

// efficient, safe, conservative, then multi-* by name
int GroupRank(const std::string& group) {
  const int i = IndexOf(kModeNames, group);
  return i >= 0 ? i : 3;
}

bool GroupLess(const std::pair<std::string, std::string>& a,
               const std::pair<std::string, std::string>& b) {
  if (a.first != b.first) return a.first < b.first;
  if (GroupRank(a.second) != GroupRank(b.second)) return GroupRank(a.second) < GroupRank(b.second);
  return a.second < b.second;
}

const ModeSplit& Split(const RunMetrics& m, int mode) {
  return mode == 0 ? m.efficient : mode == 1 ? m.safe : m.conservative;
}
const ClassExposure& Exposure(const RunMetrics& m, int mode) {
  return mode == 0 ? m.efficient_exposure : mode == 1 ? m.safe_exposure : m.conservative_exposure;
}
double ExposureOn(const ClassExposure& e, int cls) {
  return cls == 0 ? e.flat_m : cls == 1 ? e.rocky_m : e.challenging_m;
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> fields;
  std::string f;
  for (const char c : line) {
    if (c == ',') {
      fields.push_back(f);
      f.clear();
    } else if (c != '\r') {
      f += c;
    }
  }
  fields.push_back(f);
  return fields;
}

SplitMeans MeanSplits(const std::vector<const RunRecord*>& runs) {
  SplitMeans s;
  if (runs.empty()) return s;
  const double n = static_cast<double>(runs.size());
  for (const RunRecord* r : runs) {
    const RunMetrics& m = r->metrics;
    for (auto [dst, src] : {std::pair{&s.efficient, &m.efficient}, std::pair{&s.safe, &m.safe},
                            std::pair{&s.conservative, &m.conservative}}) {
      dst->time_s += src->time_s / n;
      dst->distance_m += src->distance_m / n;
      dst->energy_wh += src->energy_wh / n;
    }
    s.total.time_s += m.time_s / n;
    s.total.distance_m += m.distance_m / n;
    s.total.energy_wh += m.energy_wh / n;
  }
  return s;
}

double Ratio(double a, double b) {
  return (std::isfinite(a) && std::isfinite(b) && b > 0.0) ? a / b : kNaN;
}

// numbers for CSV (full precision, NaN empty) and Markdown (fixed decimals, NaN "–")
std::string Csv(double v) {
  if (!std::isfinite(v)) return "";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}
std::string Md(double v, int decimals) {
  if (!std::isfinite(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, v);
  return buf;
}
std::string Pct(double v) { return std::isfinite(v) ? Md(100.0 * v, 0) + " %" : "–"; }

std::string PlotStem(const std::string& scene, const std::string& group) {
  std::string s = scene + "-" + group;
  for (char& c : s) {
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
  }
  return s;
}

}  // namespace

Trajectory ReadTrajectoryCsv(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot be read");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path.string() + ": empty (no header)");
  const std::vector<std::string> header = SplitCsvLine(line);
  const auto column = [&](const char* name) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end()) {
      throw std::runtime_error(path.string() + ": line 1: no column '" + name + "'");
    }
    return static_cast<std::size_t>(it - header.begin());
  };
  const std::size_t c_t = column("t_s"), c_x = column("x_m"), c_y = column("y_m"),
                    c_v = column("speed_mps"), c_p = column("power_w"), c_mode = column("mode"),
                    c_true = column("true_class");
  Trajectory tr;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const std::vector<std::string> f = SplitCsvLine(line);
    if (f.size() != header.size()) {
      throw std::runtime_error(path.string() + ": line " + std::to_string(line_no) + ": " +
                               std::to_string(f.size()) + " fields, the header has " +
                               std::to_string(header.size()));
    }
    const auto number = [&](std::size_t c) {
      try {
        std::size_t used = 0;
        const double v = std::stod(f[c], &used);
        if (used != f[c].size()) throw std::invalid_argument("trailing characters");
        return v;
      } catch (const std::exception&) {
        throw std::runtime_error(path.string() + ": line " + std::to_string(line_no) + ": " +
                                 header[c] + ": not a number: '" + f[c] + "'");
      }
    };
    tr.t_s.push_back(number(c_t));
    tr.x_m.push_back(number(c_x));
    tr.y_m.push_back(number(c_y));
    tr.speed_mps.push_back(number(c_v));
    tr.power_w.push_back(number(c_p));
    tr.mode.push_back(IndexOf(kModeNames, f[c_mode]));
    tr.true_class.push_back(IndexOf(kClassNames, f[c_true]));
  }
  return tr;
}

std::vector<RunRecord> FindRuns(const std::vector<fs::path>& roots,
                                std::vector<std::string>* warnings) {
  // candidate directories: every one holding a metrics.json, staging directories left out
  std::vector<fs::path> dirs;
  for (const auto& root : roots) {
    std::error_code ec;
    if (!fs::is_directory(root, ec)) {
      throw std::runtime_error(root.string() + ": not a directory");
    }
    if (fs::is_regular_file(root / "metrics.json", ec)) {
      dirs.push_back(root);
      continue;
    }
    for (auto it = fs::recursive_directory_iterator(root, ec);
         it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (ec) break;
      if (!it->is_directory(ec)) continue;
      const std::string name = it->path().filename().string();
      if (name.rfind('.', 0) == 0 || name.find(".old-") != std::string::npos) {
        it.disable_recursion_pending();
        continue;
      }
      if (fs::is_regular_file(it->path() / "metrics.json", ec)) {
        dirs.push_back(it->path());
        it.disable_recursion_pending();
      }
    }
  }
  std::sort(dirs.begin(), dirs.end());

  // load, drop duplicates of one (scene, mode, classifier, seed)
  std::vector<RunRecord> runs;
  std::map<std::string, fs::path> seen;
  for (const auto& d : dirs) {
    RunRecord r;
    r.dir = d;
    try {
      r.metrics = nav::io::LoadJsonFile<RunMetrics>((d / "metrics.json").string());
    } catch (const std::exception& e) {
      if (warnings) warnings->push_back(std::string(e.what()) + " (run left out)");
      continue;
    }
    const std::string key = SceneLabel(r.metrics.scene) + "|" + GroupLabel(r.metrics) + "|" +
                            std::to_string(r.metrics.seed);
    if (const auto it = seen.find(key); it != seen.end()) {
      if (warnings) {
        warnings->push_back(d.string() + ": the same run as " + it->second.string() +
                            " (left out)");
      }
      continue;
    }
    seen.emplace(key, d);
    if (fs::exists(d / "config.json")) {
      try {
        std::ifstream in(d / "config.json");
        const auto config = nlohmann::json::parse(in);
        for (std::size_t k = 0; k < 3; ++k) {
          const auto& v = config.at("nav").at(kModeNames[k]).at("speed_mps");
          if (v.is_number()) r.mode_speed_mps[k] = v.get<double>();
        }
      } catch (const std::exception& e) {
        if (warnings)
          warnings->push_back((d / "config.json").string() + ": " + e.what() +
                              " (no floor time)");
      }
    }
    if (fs::exists(d / "trajectory.csv")) {
      try {
        r.trajectory = ReadTrajectoryCsv(d / "trajectory.csv");
      } catch (const std::exception& e) {
        if (warnings) warnings->push_back(std::string(e.what()) + " (no trajectory plots)");
      }
    }
    runs.push_back(std::move(r));
  }
  return runs;
}

double FloorTime(const RunRecord& run) {
  const RunMetrics& m = run.metrics;
  // distance on each class of ground, whatever the mode
  std::array<double, 3> on{0.0, 0.0, 0.0};
  for (const ClassExposure* e :
       {&m.efficient_exposure, &m.safe_exposure, &m.conservative_exposure}) {
    on[0] += e->flat_m;
    on[1] += e->rocky_m;
    on[2] += e->challenging_m;
  }
  if (on[0] + on[1] + on[2] <= 0.0) return m.distance_m > 0.0 ? kNaN : 0.0;  // no exposures
  const bool multi = m.mode == "multi";
  const int single = IndexOf(kModeNames, m.mode);
  if (!multi && single < 0) return kNaN;
  double t = 0.0;
  for (std::size_t c = 0; c < 3; ++c) {
    if (on[c] <= 0.0) continue;
    // multi-mode: the mode the navigation takes on this class of ground
    const int mode = multi ? static_cast<int>(nav::ModeForClass(static_cast<nav::TerrainClass>(c)))
                           : single;
    const double v = run.mode_speed_mps[static_cast<std::size_t>(mode)];
    if (!(v > 0.0)) return kNaN;
    t += on[c] / v;
  }
  return t;
}

std::string GroupLabel(const RunMetrics& m) {
  return m.mode == "multi" ? "multi-" + m.classifier : m.mode;
}

std::array<std::pair<double, int>, 3> ModeStints(const Trajectory& tr) {
  std::array<std::pair<double, int>, 3> stints{};
  const std::size_t n = tr.t_s.size();
  std::size_t start = 0;
  while (start < n) {
    std::size_t end = start + 1;
    while (end < n && tr.mode[end] == tr.mode[start]) ++end;
    const int m = tr.mode[start];
    if (m >= 0 && m < 3) {
      const double t_end = end < n ? tr.t_s[end] : tr.t_s[n - 1];
      stints[static_cast<std::size_t>(m)].first += t_end - tr.t_s[start];
      stints[static_cast<std::size_t>(m)].second += 1;
    }
    start = end;
  }
  return stints;
}

// time on ground of each true class: each row's interval to the next counts for its class
std::array<double, 3> TimeOnClass(const Trajectory& tr) {
  std::array<double, 3> t{0.0, 0.0, 0.0};
  for (std::size_t i = 0; i + 1 < tr.t_s.size(); ++i) {
    const int c = i < tr.true_class.size() ? tr.true_class[i] : -1;
    if (c >= 0 && c < 3) t[static_cast<std::size_t>(c)] += tr.t_s[i + 1] - tr.t_s[i];
  }
  return t;
}

// the mean FloorTime over the runs that have one; NaN when none does
double MeanFloorTime(const std::vector<const RunRecord*>& runs) {
  double sum = 0.0;
  int n = 0;
  for (const RunRecord* r : runs) {
    const double t = FloorTime(*r);
    if (std::isnan(t)) continue;
    sum += t;
    ++n;
  }
  return n > 0 ? sum / n : kNaN;
}

// the mean over the runs with a trajectory; NaN when none has one
std::array<double, 3> MeanTimeOnClass(const std::vector<const RunRecord*>& runs) {
  std::array<double, 3> sum{0.0, 0.0, 0.0};
  int n = 0;
  for (const RunRecord* r : runs) {
    if (r->trajectory.t_s.size() < 2) continue;
    const auto t = TimeOnClass(r->trajectory);
    for (std::size_t c = 0; c < 3; ++c) sum[c] += t[c];
    ++n;
  }
  for (double& v : sum) v = n > 0 ? v / n : kNaN;
  return sum;
}

Report BuildReport(std::vector<RunRecord> runs) {
  Report report;
  report.runs = std::move(runs);

  // groups: (scene, label) -> runs
  std::map<std::pair<std::string, std::string>, std::vector<const RunRecord*>> groups;
  for (const auto& r : report.runs) {
    groups[{SceneLabel(r.metrics.scene), GroupLabel(r.metrics)}].push_back(&r);
  }
  std::vector<std::pair<std::string, std::string>> keys;
  for (const auto& [k, v] : groups) keys.push_back(k);
  std::sort(keys.begin(), keys.end(), GroupLess);

  // table II
  for (const auto& key : keys) {
    const auto& g = groups[key];
    Table2Row row;
    row.scene = key.first;
    row.group = key.second;
    row.runs = static_cast<int>(g.size());
    double time_sum = 0.0;
    for (const RunRecord* r : g) {
      const RunMetrics& m = r->metrics;
      if (m.success) {
        ++row.successes;
        time_sum += m.time_s;
      }
      row.mean_energy_wh += m.energy_wh / row.runs;
      row.mean_distance_m += m.distance_m / row.runs;
      row.hazards += m.hazards;
      row.runs_with_hazards += m.hazards > 0 ? 1 : 0;
    }
    row.success_rate = static_cast<double>(row.successes) / row.runs;
    if (row.successes > 0) row.mean_time_s = time_sum / row.successes;
    report.table2.push_back(row);
  }
  for (auto& row : report.table2) {
    for (const auto& base : report.table2) {
      if (base.scene == row.scene && base.group == "conservative") {
        row.time_ratio_to_conservative = Ratio(row.mean_time_s, base.mean_time_s);
      }
    }
  }

  // table III: each multi group against the scene's conservative runs
  for (const auto& key : keys) {
    if (key.second.rfind("multi", 0) != 0) continue;
    const auto base_it = groups.find({key.first, "conservative"});
    if (base_it == groups.end()) continue;
    const auto& g = groups[key];
    const auto& b = base_it->second;
    Table3Row row;
    row.scene = key.first;
    row.group = key.second;
    row.runs = static_cast<int>(g.size());
    row.baseline_runs = static_cast<int>(b.size());
    row.multi = MeanSplits(g);
    row.baseline = MeanSplits(b);
    row.time_ratio = Ratio(row.multi.total.time_s, row.baseline.total.time_s);
    row.distance_ratio = Ratio(row.multi.total.distance_m, row.baseline.total.distance_m);
    row.energy_ratio = Ratio(row.multi.total.energy_wh, row.baseline.total.energy_wh);
    int s = 0, bs = 0;
    for (const RunRecord* r : g) {
      s += r->metrics.success ? 1 : 0;
      row.hazards += r->metrics.hazards;
    }
    for (const RunRecord* r : b) {
      bs += r->metrics.success ? 1 : 0;
      row.baseline_hazards += r->metrics.hazards;
    }
    row.success_rate = static_cast<double>(s) / row.runs;
    row.baseline_success_rate = static_cast<double>(bs) / row.baseline_runs;
    row.time_on_class_s = MeanTimeOnClass(g);
    row.baseline_time_on_class_s = MeanTimeOnClass(b);
    row.floor_time_s = MeanFloorTime(g);
    row.baseline_floor_time_s = MeanFloorTime(b);
    row.floor_time_ratio = Ratio(row.floor_time_s, row.baseline_floor_time_s);
    report.table3.push_back(row);
  }

  // mode-switch metrics
  for (const auto& key : keys) {
    const auto& g = groups[key];
    ModeRow row;
    row.scene = key.first;
    row.group = key.second;
    row.runs = static_cast<int>(g.size());
    const double n = row.runs;
    std::array<double, 3> stint_time{0.0, 0.0, 0.0};
    std::array<int, 3> stint_count{0, 0, 0};
    double latency_weighted = 0.0;
    for (const RunRecord* r : g) {
      const RunMetrics& m = r->metrics;
      row.mean_switches += m.mode_switches / n;
      for (int mode = 0; mode < 3; ++mode) {
        const auto um = static_cast<std::size_t>(mode);
        row.dwell_s[um] += Split(m, mode).time_s / n;
        for (int cls = 0; cls < 3; ++cls) {
          row.exposure_m[um][static_cast<std::size_t>(cls)] +=
              ExposureOn(Exposure(m, mode), cls) / n;
        }
      }
      const auto st = ModeStints(r->trajectory);
      for (std::size_t mode = 0; mode < 3; ++mode) {
        stint_time[mode] += st[mode].first;
        stint_count[mode] += st[mode].second;
      }
      row.classifications_scored += m.classifications_scored;
      row.classifications_correct += m.classifications_correct;
      row.classifier_calls += m.classifier_calls;
      row.classifier_failures += m.classifier_failures;
      latency_weighted += m.classifier_latency_mean_s * m.classifier_calls;
    }
    for (std::size_t mode = 0; mode < 3; ++mode) {
      if (stint_count[mode] > 0) row.mean_stint_s[mode] = stint_time[mode] / stint_count[mode];
    }
    if (row.classifications_scored > 0) {
      row.classifier_accuracy =
          static_cast<double>(row.classifications_correct) / row.classifications_scored;
    }
    if (row.classifier_calls > 0) {
      row.classifier_latency_mean_s = latency_weighted / row.classifier_calls;
    }
    report.modes.push_back(row);
  }
  return report;
}

std::string Table2Csv(const Report& report) {
  std::ostringstream o;
  o << "scene,mode,runs,successes,success_rate,mean_time_s,mean_energy_wh,mean_distance_m,"
       "hazards,runs_with_hazards,time_ratio_to_conservative\n";
  for (const auto& r : report.table2) {
    o << r.scene << "," << r.group << "," << r.runs << "," << r.successes << ","
      << Csv(r.success_rate) << "," << Csv(r.mean_time_s) << "," << Csv(r.mean_energy_wh) << ","
      << Csv(r.mean_distance_m) << "," << r.hazards << "," << r.runs_with_hazards << ","
      << Csv(r.time_ratio_to_conservative) << "\n";
  }
  return o.str();
}

std::string Table3Csv(const Report& report) {
  std::ostringstream o;
  o << "scene,group,runs,mode,time_s,distance_m,energy_wh,baseline_time_s,baseline_distance_m,"
       "baseline_energy_wh,time_ratio,distance_ratio,energy_ratio,success_rate,"
       "baseline_success_rate,hazards,baseline_hazards";
  for (const char* who : {"", "baseline_"})
    for (const char* c : kClassNames) o << "," << who << "time_on_" << c << "_s";
  o << ",floor_time_s,baseline_floor_time_s,floor_time_ratio\n";
  for (const auto& r : report.table3) {
    const std::array<std::pair<const char*, std::pair<const ModeSplit*, const ModeSplit*>>, 4>
        parts = {{{"efficient", {&r.multi.efficient, &r.baseline.efficient}},
                  {"safe", {&r.multi.safe, &r.baseline.safe}},
                  {"conservative", {&r.multi.conservative, &r.baseline.conservative}},
                  {"total", {&r.multi.total, &r.baseline.total}}}};
    for (const auto& [name, ms] : parts) {
      const ModeSplit& a = *ms.first;
      const ModeSplit& b = *ms.second;
      o << r.scene << "," << r.group << "," << r.runs << "," << name << "," << Csv(a.time_s) << ","
        << Csv(a.distance_m) << "," << Csv(a.energy_wh) << "," << Csv(b.time_s) << ","
        << Csv(b.distance_m) << "," << Csv(b.energy_wh) << "," << Csv(Ratio(a.time_s, b.time_s))
        << "," << Csv(Ratio(a.distance_m, b.distance_m)) << ","
        << Csv(Ratio(a.energy_wh, b.energy_wh)) << "," << Csv(r.success_rate) << ","
        << Csv(r.baseline_success_rate) << "," << r.hazards << "," << r.baseline_hazards;
      for (const double t : r.time_on_class_s) o << "," << Csv(t);
      for (const double t : r.baseline_time_on_class_s) o << "," << Csv(t);
      o << "," << Csv(r.floor_time_s) << "," << Csv(r.baseline_floor_time_s) << ","
        << Csv(r.floor_time_ratio);
      o << "\n";
    }
  }
  return o.str();
}

std::string ModesCsv(const Report& report) {
  std::ostringstream o;
  o << "scene,group,runs,mean_switches";
  for (const char* m : kModeNames) o << ",dwell_" << m << "_s";
  for (const char* m : kModeNames) o << ",mean_stint_" << m << "_s";
  for (const char* m : kModeNames) {
    for (const char* c : kClassNames) o << ",exposure_" << m << "_" << c << "_m";
  }
  o << ",classifications_scored,classifications_correct,classifier_accuracy,classifier_calls,"
       "classifier_failures,classifier_latency_mean_s\n";
  for (const auto& r : report.modes) {
    o << r.scene << "," << r.group << "," << r.runs << "," << Csv(r.mean_switches);
    for (const double d : r.dwell_s) o << "," << Csv(d);
    for (const double d : r.mean_stint_s) o << "," << Csv(d);
    for (const auto& row : r.exposure_m) {
      for (const double d : row) o << "," << Csv(d);
    }
    o << "," << r.classifications_scored << "," << r.classifications_correct << ","
      << Csv(r.classifier_accuracy) << "," << r.classifier_calls << "," << r.classifier_failures
      << "," << Csv(r.classifier_latency_mean_s) << "\n";
  }
  return o.str();
}

std::string ReportMarkdown(const Report& report, const std::vector<std::string>& plot_files) {
  std::ostringstream o;
  o << "# Traverse report\n\n" << report.runs.size() << " complete runs.\n\n";

  o << "## Table II: single modes per scene\n\n"
       "Success rate over all runs; time is the mean over successful runs; energy and distance "
       "the mean over all runs; hazards summed over the runs (runs with a hazard in brackets); "
       "ratio = mean time / conservative's mean time on the same scene.\n\n"
       "| scene | mode | runs | success | time (s) | energy (Wh) | distance (m) | hazards | "
       "time / conservative |\n|---|---|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& r : report.table2) {
    o << "| " << r.scene << " | " << r.group << " | " << r.runs << " | " << Pct(r.success_rate)
      << " | " << Md(r.mean_time_s, 1) << " | " << Md(r.mean_energy_wh, 2) << " | "
      << Md(r.mean_distance_m, 1) << " | " << r.hazards << " (" << r.runs_with_hazards << ") | "
      << Md(r.time_ratio_to_conservative, 3) << " |\n";
  }

  o << "\n## Table III: multi-mode against the conservative baseline\n\n"
       "Means over all runs (seeds) of each group; per mode = the time, distance and energy "
       "spent while that mode was driving.\n\n";
  for (const auto& r : report.table3) {
    o << "### " << r.scene << ": " << r.group << " (" << r.runs << " runs) vs conservative ("
      << r.baseline_runs << " runs)\n\n"
      << "| mode | time (s) | distance (m) | energy (Wh) | baseline time (s) | baseline "
         "distance (m) | baseline energy (Wh) |\n|---|---:|---:|---:|---:|---:|---:|\n";
    const std::array<std::pair<const char*, std::pair<const ModeSplit*, const ModeSplit*>>, 4>
        parts = {{{"efficient", {&r.multi.efficient, &r.baseline.efficient}},
                  {"safe", {&r.multi.safe, &r.baseline.safe}},
                  {"conservative", {&r.multi.conservative, &r.baseline.conservative}},
                  {"**total**", {&r.multi.total, &r.baseline.total}}}};
    for (const auto& [name, ms] : parts) {
      o << "| " << name << " | " << Md(ms.first->time_s, 1) << " | " << Md(ms.first->distance_m, 1)
        << " | " << Md(ms.first->energy_wh, 2) << " | " << Md(ms.second->time_s, 1) << " | "
        << Md(ms.second->distance_m, 1) << " | " << Md(ms.second->energy_wh, 2) << " |\n";
    }
    o << "\nmulti / conservative: time " << Md(r.time_ratio, 3) << ", distance "
      << Md(r.distance_ratio, 3) << ", energy " << Md(r.energy_ratio, 3) << "; success "
      << Pct(r.success_rate) << " vs " << Pct(r.baseline_success_rate) << "; hazards " << r.hazards
      << " vs " << r.baseline_hazards << ".\n\n";
    if (std::isfinite(r.floor_time_ratio))
      o << "The floor (the ground each drove at the modes' set speeds, every mode at full speed "
           "throughout: no turn, stop or slowing; multi-mode in the mode of each ground's true "
           "class): multi "
        << Md(r.floor_time_s, 1) << " s, conservative " << Md(r.baseline_floor_time_s, 1)
        << " s, time ratio " << Md(r.floor_time_ratio, 3) << ". The runs took "
        << Md(Ratio(r.multi.total.time_s, r.floor_time_s), 2) << " and "
        << Md(Ratio(r.baseline.total.time_s, r.baseline_floor_time_s), 2)
        << " times their floors.\n\n";
    o << "Time on ground of each true class (the ground under the rover, any mode):\n\n"
      << "| ground | time (s) | baseline time (s) | ratio |\n|---|---:|---:|---:|\n";
    for (std::size_t c = 0; c < 3; ++c)
      o << "| " << kClassNames[c] << " | " << Md(r.time_on_class_s[c], 1) << " | "
        << Md(r.baseline_time_on_class_s[c], 1) << " | "
        << Md(Ratio(r.time_on_class_s[c], r.baseline_time_on_class_s[c]), 3) << " |\n";
    o << "\n";
  }
  if (report.table3.empty()) o << "(no scene has both multi-mode and conservative runs)\n\n";

  o << "## Mode switching\n\n"
       "Means per run: switches; dwell = time in the mode; stint = mean length of one stretch in "
       "the mode (from trajectory.csv); exposure = distance in the mode on ground of each true "
       "class (flat/rocky/challenging, m); accuracy = correct / scored classifications against "
       "the oracle, pooled over the runs.\n\n"
       "| scene | group | runs | switches | dwell E/S/C (s) | stint E/S/C (s) | efficient on "
       "f/r/c (m) | safe on f/r/c (m) | conservative on f/r/c (m) | accuracy | calls (failed) | "
       "latency (s) |\n|---|---|---:|---:|---|---|---|---|---|---:|---:|---:|\n";
  for (const auto& r : report.modes) {
    const auto triple = [](const std::array<double, 3>& v, int d) {
      return Md(v[0], d) + " / " + Md(v[1], d) + " / " + Md(v[2], d);
    };
    o << "| " << r.scene << " | " << r.group << " | " << r.runs << " | " << Md(r.mean_switches, 1)
      << " | " << triple(r.dwell_s, 1) << " | " << triple(r.mean_stint_s, 1) << " | "
      << triple(r.exposure_m[0], 1) << " | " << triple(r.exposure_m[1], 1) << " | "
      << triple(r.exposure_m[2], 1) << " | " << Pct(r.classifier_accuracy) << " ("
      << r.classifications_correct << "/" << r.classifications_scored << ") | "
      << r.classifier_calls << " (" << r.classifier_failures << ") | "
      << Md(r.classifier_latency_mean_s, 2) << " |\n";
  }

  o << "\n## Runs\n\npose error: |estimated - true| position at the end / its largest along the "
       "run; goal: the truth's distance to the final waypoint at the end; guard holds: step downs "
       "to the efficient mode, or efficient stretches, the map showed a rock on "
       "(nav/efficient_guard.h).\n\n"
       "| scene | group | seed | outcome | time (s) | distance (m) | energy (Wh) | "
       "hazards | switches | guard holds | waypoints skipped | goal (m) | pose error (m) | "
       "directory |\n"
       "|---|---|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const auto& r : report.runs) {
    const RunMetrics& m = r.metrics;
    o << "| " << SceneLabel(m.scene) << " | " << GroupLabel(m) << " | " << m.seed << " | "
      << m.outcome << (m.failure_reason.empty() ? "" : ": " + m.failure_reason) << " | "
      << Md(m.time_s, 1) << " | " << Md(m.distance_m, 1) << " | " << Md(m.energy_wh, 2) << " | "
      << m.hazards << " | " << m.mode_switches << " | " << m.efficient_guard_holds << " | "
      << m.waypoints_skipped << " | "
      << Md(m.final_goal_distance_m, 2) << " | " << Md(m.pose_error_final_m, 2) << " / "
      << Md(m.pose_error_max_m, 2) << " | " << r.dir.string() << " |\n";
  }

  if (!plot_files.empty()) {
    o << "\n## Plots\n\n";
    for (const auto& p : plot_files) o << "![" << p << "](" << p << ")\n\n";
  }
  if (!report.warnings.empty()) {
    o << "\n## Warnings\n\n";
    for (const auto& w : report.warnings) o << "- " << w << "\n";
  }
  return o.str();
}

std::vector<std::string> WriteReport(const Report& report, const fs::path& out_dir) {
  StagedDirectory staged(out_dir);
  const fs::path dir = staged.path();
  fs::create_directories(dir / "plots");
  std::vector<std::string> plots;

  // per run: the trajectory coloured by mode
  std::map<std::pair<std::string, std::string>, std::vector<const RunRecord*>> groups;
  for (const auto& r : report.runs) {
    groups[{SceneLabel(r.metrics.scene), GroupLabel(r.metrics)}].push_back(&r);
    if (r.trajectory.t_s.empty()) continue;
    const std::string name = "plots/" +
                             PlotStem(SceneLabel(r.metrics.scene), GroupLabel(r.metrics)) +
                             "-seed-" + std::to_string(r.metrics.seed) + "-trajectory.png";
    WriteImage(
        (dir / name).string(),
        PlotTrajectory(r.trajectory, SceneLabel(r.metrics.scene) + " " + GroupLabel(r.metrics) +
                                         " seed " + std::to_string(r.metrics.seed)));
    plots.push_back(name);
  }

  // per group: speed, power and mode over time of a representative run (the successful run of
  // median time, else the first run)
  for (const auto& [key, g] : groups) {
    std::vector<const RunRecord*> ok;
    for (const RunRecord* r : g) {
      if (r->metrics.success && !r->trajectory.t_s.empty()) ok.push_back(r);
    }
    std::sort(ok.begin(), ok.end(), [](const RunRecord* a, const RunRecord* b) {
      return a->metrics.time_s < b->metrics.time_s;
    });
    const RunRecord* rep = !ok.empty() ? ok[ok.size() / 2] : nullptr;
    if (rep == nullptr) {
      for (const RunRecord* r : g) {
        if (!r->trajectory.t_s.empty()) {
          rep = r;
          break;
        }
      }
    }
    if (rep == nullptr) continue;
    const std::string name = "plots/" + PlotStem(key.first, key.second) + "-timeseries.png";
    WriteImage((dir / name).string(),
               PlotTimeSeries(rep->trajectory, key.first + " " + key.second + " seed " +
                                                   std::to_string(rep->metrics.seed) + " (" +
                                                   rep->metrics.outcome + ")"));
    plots.push_back(name);
  }

  // per scene: bars per mode for every group
  std::map<std::string, std::vector<BarGroup>> bars;
  for (const auto& [key, g] : groups) bars[key.first].push_back({key.second, MeanSplits(g)});
  for (auto& [scene, b] : bars) {
    std::sort(b.begin(), b.end(), [&](const BarGroup& x, const BarGroup& y) {
      return GroupLess({scene, x.label}, {scene, y.label});
    });
    const std::string name = "plots/" + PlotStem(scene, "modes") + "-bars.png";
    WriteImage((dir / name).string(), PlotModeBars(b, scene + ": time, distance, energy by mode"));
    plots.push_back(name);
  }

  WriteFileAtomic((dir / "table2.csv").string(), Table2Csv(report));
  WriteFileAtomic((dir / "table3.csv").string(), Table3Csv(report));
  WriteFileAtomic((dir / "modes.csv").string(), ModesCsv(report));
  WriteFileAtomic((dir / "report.md").string(), ReportMarkdown(report, plots));
  staged.Commit();
  return plots;
}

}  // namespace rover::tools
