#pragma once
/// The `rover` subcommands. Each lives in its own tools/cmd_<name>.cc, parses its own flags
/// (tools/cli.h), prints its usage with a worked example on --help, and returns an exit code
/// (tools/cli.h: kExitOk, kExitFailed, kExitUsage). Exceptions escaping a command are reported by
/// main() as "rover <name>: <message>" with exit code 2.
#include <string>
#include <vector>

namespace rover::tools {

using CommandFn = int (*)(const std::vector<std::string>& args);

struct Command {
  const char* name;
  const char* summary;  ///< one line for `rover --help`
  CommandFn run;
};

int RunTerrain(const std::vector<std::string>& args);  // tools/cmd_terrain.cc
int RunTraverse(const std::vector<std::string>& args);  // tools/cmd_traverse.cc
int RunBench(const std::vector<std::string>& args);    // tools/cmd_bench.cc
int RunPlan(const std::vector<std::string>& args);     // tools/cmd_plan.cc
int RunWaypoints(const std::vector<std::string>& args);  // tools/cmd_waypoints.cc
int RunRender(const std::vector<std::string>& args);   // tools/cmd_render.cc
int RunMap(const std::vector<std::string>& args);      // tools/cmd_map.cc
int RunClassify(const std::vector<std::string>& args);  // tools/cmd_classify.cc
int RunClassifier(const std::vector<std::string>& args);  // tools/cmd_classifier.cc
int RunDrive(const std::vector<std::string>& args);    // tools/cmd_drive.cc
int RunScan(const std::vector<std::string>& args);     // tools/cmd_scan.cc
int RunSweepCommand(const std::vector<std::string>& args);   // tools/cmd_sweep.cc
int RunReportCommand(const std::vector<std::string>& args);  // tools/cmd_report.cc

/// Every subcommand, in the order `rover --help` lists them (defined in main.cc).
const std::vector<Command>& Commands();

}  // namespace rover::tools
