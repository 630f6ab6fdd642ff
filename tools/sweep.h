#pragma once
/// `rover sweep`: a matrix of closed-loop runs (scenes × modes × classifiers × seeds), each run a
/// `rover traverse` child process writing its own run directory (tools/run_metrics.h).
///
/// Layout under the sweep's output directory:
///   <scene>/<mode>[-<classifier>]/seed-<N>/      the run directory (metrics.json marks it done)
///   <scene>/<mode>[-<classifier>]/seed-<N>.log   the child's stdout and stderr
///   <scene>/<mode>[-<classifier>]/seed-<N>.lock  flock(2) held while a process works on the run
/// Resumption: a run directory with a valid metrics.json is skipped; a directory without one, and
/// leftover staging directories of a killed run (".seed-N.staging-*", "seed-N.old-*"), are removed
/// and the run is redone. The lock file descriptor is inherited by the child, so a run whose
/// sweep was killed stays locked until its orphaned child ends: a restarted sweep waits for it
/// instead of starting a second process on the same run.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace rover::tools {

/// The sweep file (strict JSON: unknown keys are errors).
struct SweepSpec {
  std::vector<std::string> scenes;       ///< presets ("flat") or scene paths
  std::vector<std::string> modes;        ///< efficient | safe | conservative | multi
  std::vector<std::string> classifiers;  ///< for multi only: image | vlm | geometric | oracle
  std::vector<std::uint64_t> seeds;      ///< one run per seed
  std::vector<std::string> extra_args;   ///< appended to every `rover traverse` command line

  /// @throws std::invalid_argument naming the field: empty lists, unknown modes or classifiers,
  /// duplicates, multi without classifiers.
  void Validate() const;

  template <class A>
  void Serialize(A* a) {
    a->Visit("scenes", &scenes);
    a->Visit("modes", &modes);
    a->Visit("classifiers", &classifiers);
    a->Visit("seeds", &seeds);
    a->Visit("extra_args", &extra_args);
  }
};

/// Reads and validates a sweep file. @throws std::invalid_argument / std::runtime_error starting
/// with the path ("table2.json: modes[1]: ...").
SweepSpec LoadSweepSpec(const std::string& path);

/// One run of the matrix.
struct SweepRun {
  std::string scene;  ///< as given in the spec
  std::string mode;
  std::string classifier;  ///< empty for single-mode runs
  std::uint64_t seed{0};
  std::filesystem::path relative_dir;  ///< <scene>/<mode>[-<classifier>]/seed-<N>
};

/// The matrix in a fixed order (scene, mode, classifier, seed). Single-mode runs get no
/// classifier; multi runs one per classifier. A scene given as a path is named by its file stem.
std::vector<SweepRun> ExpandSweep(const SweepSpec& spec);

/// What a run directory holds.
enum class RunState {
  kAbsent,    ///< nothing there (leftover staging directories may still exist)
  kPartial,   ///< a directory without a valid metrics.json
  kComplete,  ///< metrics.json parses as RunMetrics
};
RunState InspectRun(const std::filesystem::path& run_dir);

/// Removes a partial run: the directory itself and its staging leftovers beside it.
void ClearPartialRun(const std::filesystem::path& run_dir);

/// The `rover traverse` arguments of one run (after the program and "traverse"):
/// SCENE --mode M [--classifier C] --seed N --out RUN_DIR, then the spec's extra_args.
/// A scene that exists as a file or directory is made absolute, so the line runs from anywhere.
std::vector<std::string> TraverseArgs(const SweepRun& run, const SweepSpec& spec,
                                      const std::filesystem::path& run_dir);

/// Quotes one word for a POSIX shell ('...' with embedded quotes escaped) when it needs it.
std::string ShellQuote(const std::string& word);

/// One self-contained shell line per run that is not complete in `out_dir` (absolute paths):
/// clears a partial run, runs `rover_bin traverse ...` with its log beside the run directory, and
/// exits 0 for a completed run whether the experiment succeeded (0) or failed (1).
std::vector<std::string> EmitJobs(const SweepSpec& spec, const std::filesystem::path& out_dir,
                                  const std::filesystem::path& rover_bin);

struct SweepOptions {
  std::filesystem::path out_dir;
  int jobs{1};  ///< child processes at a time, >= 1
  /// The program and leading arguments of a run; TraverseArgs() are appended. Default: this
  /// executable with "traverse".
  std::vector<std::string> command;
  double poll_interval_s{0.05};  ///< how often running children and busy locks are polled
};

/// How one run of this sweep ended.
enum class RunOutcome {
  kSkipped,    ///< already complete
  kSucceeded,  ///< child exit 0 and a valid metrics.json
  kFailed,     ///< child exit 1 and a valid metrics.json (the experiment failed: a result)
  kBroken,     ///< exit 2, a signal, or no valid metrics.json after the child ended
};

struct SweepRunResult {
  SweepRun run;
  RunOutcome outcome{RunOutcome::kSkipped};
  std::string detail;  ///< for kBroken: exit code or signal, and the log path
};

struct SweepProgress {
  int total{0};
  int done{0};  ///< skipped + finished (any outcome)
  int running{0};
  int failed{0};  ///< experiment failures (exit 1)
  int broken{0};
};

struct SweepResult {
  std::vector<SweepRunResult> runs;  ///< in ExpandSweep() order
  int skipped{0};
  int succeeded{0};
  int failed{0};
  int broken{0};
};

/// Runs every pending run of `spec` as a child process, at most options.jobs at a time.
/// `progress` (may be empty) is called after each change.
/// @throws std::invalid_argument for jobs < 1 or an empty command; std::runtime_error when a run
/// directory cannot be prepared or a child cannot be started.
SweepResult RunSweep(const SweepSpec& spec, const SweepOptions& options,
                     const std::function<void(const SweepProgress&)>& progress = {});

}  // namespace rover::tools
