#pragma once
/// `rover bench <name>`: each benchmark lives in tools/bench_<name>.cc, prints a human-readable
/// table to stdout and, with --json FILE, writes its figures as JSON. Benchmarks are not tests:
/// they measure, and the figures go into notes and the README.
#include <string>
#include <vector>

namespace rover::tools {

using BenchFn = int (*)(const std::vector<std::string>& args);

struct Bench {
  const char* name;
  const char* summary;
  BenchFn run;
};


int BenchTerrain(const std::vector<std::string>& args);  // tools/bench_terrain.cc
int BenchNav(const std::vector<std::string>& args);      // tools/bench_nav.cc
int BenchRender(const std::vector<std::string>& args);   // tools/bench_render.cc
int BenchPerception(const std::vector<std::string>& args);  // tools/bench_perception.cc
int BenchSim(const std::vector<std::string>& args);      // tools/bench_sim.cc
int BenchLoop(const std::vector<std::string>& args);     // tools/bench_loop.cc
int BenchPose(const std::vector<std::string>& args);     // tools/bench_pose.cc

/// Every benchmark (defined in cmd_bench.cc).
const std::vector<Bench>& Benches();

}  // namespace rover::tools
