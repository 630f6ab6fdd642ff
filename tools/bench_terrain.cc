// `rover bench terrain`: generation time of a scene (default: the mixed scene at 0.1 m).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "sim/terrain/terrain_generator.h"
#include "tools/atomic_file.h"
#include "tools/benches.h"
#include "tools/cli.h"
#include "tools/scene_loader.h"

namespace rover::tools {

int BenchTerrain(const std::vector<std::string>& args) {
  const ParsedArgs a = ParseArgs(args, {{"--scene"}, {"--repeats"}, {"--json"}});
  if (a.help()) {
    std::printf(
        "usage: rover bench terrain [--scene SCENE] [--repeats N] [--json FILE]\n\n"
        "Times sim::GenerateTerrain (relief, hazards, rocks, albedo; no file I/O and no cache)\n"
        "on one scene, best of N runs. Target: <= 10 s for the mixed scene at 0.1 m.\n\n"
        "example:\n  rover bench terrain --scene mixed --repeats 3\n");
    return kExitOk;
  }
  const std::string scene = a.GetOr("--scene", "mixed");
  const int repeats = a.GetInt("--repeats", 1);
  if (repeats < 1 || repeats > 100) throw UsageError("--repeats: must be in [1, 100]");
  const sim::SceneSpec spec = LoadSceneSpec(scene);
  double best = 1e300, total = 0.0;
  std::size_t rocks = 0;
  int cells = 0;
  for (int i = 0; i < repeats; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const sim::TerrainModel t = GenerateSceneTerrain(spec);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::min(best, s);
    total += s;
    rocks = t.rocks.size();
    cells = t.grid.num_cells();
  }
  std::printf("scene %s: %d cells at %.3g m, %zu rocks\n", spec.name.c_str(), cells,
              spec.resolution_m, rocks);
  std::printf("  generation: best %.3f s, mean %.3f s over %d run(s)  (target <= 10 s)\n", best,
              total / repeats, repeats);
  std::printf("  throughput: %.2f M cells/s\n", cells / best / 1e6);
  if (const auto path = a.Get("--json")) {
    const nlohmann::json j = {
        {"scene", spec.name},        {"cells", cells},    {"rocks", rocks}, {"best_s", best},
        {"mean_s", total / repeats}, {"repeats", repeats}};
    WriteFileAtomic(*path, j.dump(2) + "\n");
  }
  return kExitOk;
}

}  // namespace rover::tools
