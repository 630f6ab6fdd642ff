// `rover sweep`: runs a matrix of `rover traverse` runs (scenes × modes × classifiers × seeds) as
// child processes, resumably, or prints them as shell lines for a cluster.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/sweep.h"

namespace rover::tools {

namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: rover sweep SPEC.json --out DIR [-j N] [--emit-jobs] [--rover-bin PATH]\n\n"
    "Runs every combination of SPEC's scenes, modes, classifiers (multi mode only) and seeds as\n"
    "`rover traverse SCENE --mode M [--classifier C] --seed N --out RUN` + extra_args, each in\n"
    "DIR/<scene>/<mode>[-<classifier>]/seed-<N>/ with its log in seed-<N>.log beside it.\n"
    "SPEC: {\"scenes\": [...], \"modes\": [...], \"classifiers\": [...], \"seeds\": [...],\n"
    "       \"extra_args\": [...]}  (unknown keys are errors; classifiers only with \"multi\")\n"
    "Resumable: complete runs (a valid metrics.json) are skipped, half runs are removed and\n"
    "redone, a run another process is working on is waited for. A child's exit 0 (success) or 1\n"
    "(the experiment failed) is a completed run; exit 2 or a signal is a broken run: it is\n"
    "listed at the end and the sweep exits 2. Summarise with `rover report DIR --out REPORT`.\n\n"
    "options:\n"
    "  --out DIR         the sweep's directory (created; reused on a restart)\n"
    "  -j N              runs at a time on this machine (default 1)\n"
    "  --emit-jobs       print one self-contained shell line per pending run and run nothing\n"
    "  --rover-bin PATH  the rover executable the runs use (default: this one)\n\n"
    "examples:\n"
    "  rover sweep assets/sweeps/table2.json -j 2 --out runs/table2\n"
    "  rover report runs/table2 --out runs/table2/report\n"
    "  # many machines with GNU parallel, or a Slurm array (one line per task):\n"
    "  rover sweep assets/sweeps/table3.json --out /shared/table3 --emit-jobs > jobs.txt\n"
    "  parallel --sshloginfile hosts < jobs.txt\n"
    "  sbatch --array=1-$(wc -l < jobs.txt) --wrap 'sed -n \"${SLURM_ARRAY_TASK_ID}p\" jobs.txt "
    "| bash'\n";

const char* OutcomeName(RunOutcome o) {
  switch (o) {
    case RunOutcome::kSkipped:
      return "skipped";
    case RunOutcome::kSucceeded:
      return "succeeded";
    case RunOutcome::kFailed:
      return "failed";
    case RunOutcome::kBroken:
      return "broken";
  }
  return "?";
}

}  // namespace

int RunSweepCommand(const std::vector<std::string>& args) {
  const ParsedArgs a =
      ParseArgs(args, {{"--out"}, {"-j"}, {"--emit-jobs", false}, {"--rover-bin"}});
  if (a.help()) {
    std::printf("%s", kUsage);
    return kExitOk;
  }
  if (a.positional().size() != 1) throw UsageError("expected one SPEC.json argument");
  const SweepSpec spec = LoadSweepSpec(a.positional()[0]);
  const fs::path out = a.Require("--out");
  const int jobs = a.GetInt("-j", 1);
  if (jobs < 1) throw UsageError("-j: expected at least 1, got " + std::to_string(jobs));
  std::error_code ec;
  const fs::path bin = a.Has("--rover-bin") ? fs::path(*a.Get("--rover-bin"))
                                            : fs::read_symlink("/proc/self/exe", ec);
  if (bin.empty()) throw UsageError("--rover-bin: cannot find this executable; give its path");

  if (a.Has("--emit-jobs")) {
    for (const auto& line : EmitJobs(spec, out, bin)) std::printf("%s\n", line.c_str());
    return kExitOk;
  }

  SweepOptions options;
  options.out_dir = fs::absolute(out);
  options.jobs = jobs;
  options.command = {fs::absolute(bin).string(), "traverse"};
  const bool tty = ::isatty(STDOUT_FILENO) != 0;
  const SweepResult result = RunSweep(spec, options, [&](const SweepProgress& p) {
    if (!tty) return;
    std::printf("\rsweep: %d/%d done, %d running, %d failed, %d broken   ", p.done, p.total,
                p.running, p.failed, p.broken);
    std::fflush(stdout);
  });
  if (tty) std::printf("\n");

  // the summary, broken runs by name
  for (const auto& r : result.runs) {
    if (r.outcome != RunOutcome::kBroken) continue;
    std::fprintf(stderr, "rover sweep: %s: %s: %s\n", (out / r.run.relative_dir).c_str(),
                 OutcomeName(r.outcome), r.detail.c_str());
  }
  std::printf(
      "sweep %s: %zu runs: %d skipped (already complete), %d succeeded, %d failed, "
      "%d broken\n",
      out.c_str(), result.runs.size(), result.skipped, result.succeeded, result.failed,
      result.broken);
  return result.broken > 0 ? kExitUsage : kExitOk;
}

}  // namespace rover::tools
