// `rover bench <name>`: runs one benchmark (tools/bench_<name>.cc).
#include <cstdio>
#include <string>
#include <vector>

#include "tools/benches.h"
#include "tools/cli.h"
#include "tools/commands.h"

namespace rover::tools {

const std::vector<Bench>& Benches() {
  static const std::vector<Bench> benches = {
      {"terrain", "terrain generation time for the mixed scene at 0.1 m", BenchTerrain},
      {"sim", "physics RTF, lidar/depth rays/s vs Bullet rayTest, peak memory (mixed)", BenchSim},
      {"loop", "closed-loop RTF of the multi-mode traversal beside physics alone (mixed)",
       BenchLoop},
      {"nav", "A* on 200², 400², 2000² cost grids; B-spline, smoothing, pure pursuit", BenchNav},
      {"render", "camera frame time (640×480, shadows) on the mixed scene", BenchRender},
      {"pose", "localisation drift with and without scan-to-map fixes (rocky, challenging)",
       BenchPose},
      {"perception", "obstacle map (vs naive OctoMap), elevation map, costmap update times", BenchPerception},
  };
  return benches;
}

int RunBench(const std::vector<std::string>& args) {
  if (args.empty() || args[0] == "--help" || args[0] == "-h") {
    std::printf(
        "usage: rover bench <name> [options]\n\n"
        "Measures one part of rovernav on this machine and prints a table; --json FILE also\n"
        "writes the figures as JSON. 'rover bench <name> --help' lists a benchmark's options.\n\n"
        "benchmarks:\n");
    for (const auto& b : Benches()) std::printf("  %-12s %s\n", b.name, b.summary);
    std::printf("\nexample:\n  rover bench terrain --repeats 3\n");
    return args.empty() ? kExitUsage : kExitOk;
  }
  for (const auto& b : Benches())
    if (args[0] == b.name) return b.run(std::vector<std::string>(args.begin() + 1, args.end()));
  throw UsageError("unknown benchmark '" + args[0] + "'");
}

}  // namespace rover::tools
