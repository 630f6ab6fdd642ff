// The `rover` command line: dispatches to one subcommand and turns escaping exceptions into the
// project's exit codes (0 ok, 1 experiment failed, 2 usage/config/input error).
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "tools/cli.h"
#include "tools/commands.h"

namespace rover::tools {

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"terrain", "build, preview, measure and import terrain scenes", RunTerrain},
      {"render", "camera images of a scene from a pose or along its route", RunRender},
      {"map", "local perception maps (obstacle, elevation, cost) at a pose", RunMap},
      {"classify", "terrain class of a camera view or image; the paper's Table I", RunClassify},
      {"classifier", "train and evaluate the onboard image classifier", RunClassifier},
      {"plan", "one A* path across a scene (truth or satellite map), JSON and PNG", RunPlan},
      {"waypoints", "the mission waypoints of a scene (automatic from the satellite map)", RunWaypoints},
      {"drive", "open-loop drive of the simulated rover: trajectory, hazards, energy", RunDrive},
      {"scan", "one lidar or depth-camera scan at a pose, as a PLY point cloud", RunScan},
      {"traverse", "one closed-loop traversal: efficient, safe, conservative or multi-mode", RunTraverse},
      {"sweep", "a matrix of traverse runs (scenes x modes x seeds), resumable, -j or cluster jobs", RunSweepCommand},
      {"report", "Tables II and III, mode-switch metrics and plots from run directories", RunReportCommand},
      {"bench", "benchmarks: terrain, sim, render, perception, nav", RunBench},
  };
  return commands;
}

}  // namespace rover::tools

namespace {

void PrintHelp() {
  std::printf(
      "rover: a planetary-rover simulator with multi-mode navigation\n\n"
      "usage: rover <command> [options]    (rover <command> --help for its options and an "
      "example)\n\ncommands:\n");
  for (const auto& c : rover::tools::Commands()) std::printf("  %-12s %s\n", c.name, c.summary);
  std::printf(
      "\nexit codes: 0 success, 1 the experiment ran but failed, 2 usage/config/input error\n");
}

}  // namespace

int main(int argc, char** argv) {
  using namespace rover::tools;
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h" ||
      std::string(argv[1]) == "help") {
    PrintHelp();
    return argc < 2 ? kExitUsage : kExitOk;
  }
  const std::string name = argv[1];
  const std::vector<std::string> args(argv + 2, argv + argc);
  for (const auto& c : Commands()) {
    if (name != c.name) continue;
    try {
      return c.run(args);
    } catch (const UsageError& e) {
      std::fprintf(stderr, "rover %s: %s\n(run 'rover %s --help' for usage)\n", c.name, e.what(),
                   c.name);
      return kExitUsage;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "rover %s: %s\n", c.name, e.what());
      return kExitUsage;
    }
  }
  std::fprintf(stderr, "rover: unknown command '%s' (rover --help lists them)\n", name.c_str());
  return kExitUsage;
}
