// `rover report`: the paper's Tables II and III and the mode-switch metrics from run directories
// (of `rover traverse` or `rover sweep`, merged from any number of machines), as Markdown, CSV
// and PNG plots.
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/report.h"

namespace rover::tools {

namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: rover report DIR... --out OUTDIR\n\n"
    "Finds every complete run directory (one with a valid metrics.json) under the DIRs,\n"
    "recursively, groups them by scene and mode (multi-mode runs by classifier too; the same\n"
    "scene/mode/classifier/seed found twice counts once) and writes into OUTDIR:\n"
    "  report.md    Table II (per scene and mode: runs, success rate, mean time of the successful\n"
    "               runs, mean energy, hazards, time / conservative's), Table III (multi-mode vs\n"
    "               the conservative baseline: time, distance, energy per mode and in total, the\n"
    "               ratios, success, hazards), mode switching (switches, dwell, exposure per true\n"
    "               class, classifier accuracy against the oracle), every run, the plots\n"
    "  table2.csv, table3.csv, modes.csv   the same tables, full precision\n"
    "  plots/       per run the path coloured by mode; per group speed, power and mode over time\n"
    "               of a representative run (the successful run of median time); per scene bars\n"
    "               of time, distance and energy by mode\n"
    "OUTDIR is replaced as a whole (written beside it, then moved into place).\n\n"
    "options:\n"
    "  --out OUTDIR   where the report goes\n\n"
    "examples:\n"
    "  rover report runs/table2 --out runs/table2/report\n"
    "  rover report host1/table3 host2/table3 --out table3-report\n";

}  // namespace

int RunReportCommand(const std::vector<std::string>& args) {
  const ParsedArgs a = ParseArgs(args, {{"--out"}});
  if (a.help()) {
    std::printf("%s", kUsage);
    return kExitOk;
  }
  if (a.positional().empty()) throw UsageError("expected at least one run directory DIR");
  const fs::path out = a.Require("--out");
  std::vector<fs::path> roots;
  for (const auto& p : a.positional()) roots.emplace_back(p);
  std::vector<std::string> warnings;
  std::vector<RunRecord> runs = FindRuns(roots, &warnings);
  if (runs.empty()) {
    throw std::runtime_error(a.positional()[0] +
                             ": no complete run directory (with a metrics.json) found");
  }
  Report report = BuildReport(std::move(runs));
  report.warnings = warnings;
  const auto plots = WriteReport(report, out);
  for (const auto& w : warnings) std::fprintf(stderr, "rover report: warning: %s\n", w.c_str());
  std::printf("report %s: %zu runs, %zu Table II rows, %zu Table III rows, %zu plots -> %s\n",
              out.c_str(), report.runs.size(), report.table2.size(), report.table3.size(),
              plots.size(), (out / "report.md").c_str());
  return kExitOk;
}

}  // namespace rover::tools
