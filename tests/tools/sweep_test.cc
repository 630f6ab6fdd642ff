#include "tools/sweep.h"

#include <doctest/doctest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <thread>

#include "nav/io/json_archive.h"
#include "tools/run_metrics.h"

namespace rover::tools {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() /
           ("rover-sweep-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter()++));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  static int& counter() {
    static int c = 0;
    return c;
  }
};

void WriteText(const fs::path& p, const std::string& s) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << s;
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A stand-in for `rover traverse` (test scaffolding): logs "start RUN", stages the run like
// tools/atomic_file.h does, sleeps, writes metrics.json, renames the run into place, logs
// "done RUN". Seed 2 ends with exit 1 (a failed experiment, still a complete run), seed 3 with
// exit 2 and no metrics (a broken run) when FAKE_BREAK is set in the script.
fs::path WriteFakeTraverse(const fs::path& dir, const fs::path& log, double sleep_s,
                           bool with_failures) {
  const fs::path script = dir / "fake-traverse.sh";
  std::ostringstream s;
  s << "#!/bin/sh\n"
       "out=''; seed=''\n"
       "while [ $# -gt 0 ]; do case \"$1\" in --out) out=\"$2\"; shift;; --seed) seed=\"$2\"; "
       "shift;; esac; shift; done\n"
    << "echo \"start $out\" >> '" << log.string() << "'\n"
    << (with_failures ? "if [ \"$seed\" = 3 ]; then echo 'bad input' >&2; exit 2; fi\n" : "")
    << "stage=\"$(dirname \"$out\")/.$(basename \"$out\").staging-$$\"\n"
       "mkdir -p \"$stage\"\n"
    << "sleep " << sleep_s << "\n"
    << "printf '{\"scene\":\"flat\",\"mode\":\"safe\",\"classifier\":\"none\",\"seed\":%s,"
       "\"success\":true}' \"$seed\" > \"$stage/metrics.json\"\n"
       "mv \"$stage\" \"$out\"\n"
    << "echo \"done $out\" >> '" << log.string() << "'\n"
    << (with_failures ? "if [ \"$seed\" = 2 ]; then exit 1; fi\n" : "") << "exit 0\n";
  WriteText(script, s.str());
  fs::permissions(script, fs::perms::owner_all);
  return script;
}

// how many log lines "<word> <run dir>" each run dir has
std::map<std::string, int> CountLines(const fs::path& log, const std::string& word) {
  std::map<std::string, int> counts;
  std::ifstream in(log);
  std::string w, dir;
  while (in >> w >> dir) {
    if (w == word) ++counts[dir];
  }
  return counts;
}

SweepSpec SmallSpec(int seeds) {
  SweepSpec spec;
  spec.scenes = {"flat", "rocky"};
  spec.modes = {"safe", "conservative"};
  for (int s = 1; s <= seeds; ++s) spec.seeds.push_back(static_cast<std::uint64_t>(s));
  return spec;
}

}  // namespace

TEST_CASE("The example sweep specs expand to the paper's matrices") {
  const SweepSpec t2 = LoadSweepSpec(std::string(ROVER_SOURCE_DIR) + "/assets/sweeps/table2.json");
  const auto runs2 = ExpandSweep(t2);
  CHECK(runs2.size() == 3u * 3u * 5u);
  CHECK(runs2.front().relative_dir == fs::path("flat/efficient/seed-1"));
  CHECK(runs2.back().relative_dir == fs::path("challenging/conservative/seed-5"));
  for (const auto& r : runs2) CHECK(r.classifier.empty());

  const SweepSpec t3 = LoadSweepSpec(std::string(ROVER_SOURCE_DIR) + "/assets/sweeps/table3.json");
  const auto runs3 = ExpandSweep(t3);
  CHECK(runs3.size() == 2u * 2u * 5u);
  CHECK(runs3.front().relative_dir == fs::path("mixed/multi-image/seed-1"));
  CHECK(runs3.front().classifier == "image");
  CHECK(runs3[5].relative_dir == fs::path("mixed/conservative/seed-1"));
  CHECK(runs3[5].classifier.empty());
  CHECK(runs3.back().relative_dir == fs::path("gale/conservative/seed-5"));
}

TEST_CASE("A sweep spec with an unknown key or a bad value is rejected naming file and field") {
  TempDir tmp;
  const fs::path p = tmp.path / "spec.json";
  WriteText(p, R"({"scenes": ["flat"], "modes": ["safe"], "seeds": [1], "seed": 3})");
  CHECK_THROWS_WITH_AS(LoadSweepSpec(p.string()), doctest::Contains("spec.json: seed: unknown key"),
                       std::invalid_argument);
  WriteText(p, R"({"scenes": ["flat"], "modes": ["safe", "fast"], "seeds": [1]})");
  CHECK_THROWS_WITH_AS(LoadSweepSpec(p.string()), doctest::Contains("modes[1]: 'fast'"),
                       std::invalid_argument);
  WriteText(p, R"({"scenes": ["mixed"], "modes": ["multi"], "seeds": [1]})");
  CHECK_THROWS_WITH_AS(LoadSweepSpec(p.string()), doctest::Contains("classifiers"),
                       std::invalid_argument);
  WriteText(p, R"({"scenes": ["flat"], "modes": ["safe"], "classifiers": ["vlm"], "seeds": [1]})");
  CHECK_THROWS_WITH_AS(LoadSweepSpec(p.string()), doctest::Contains("only mode 'multi'"),
                       std::invalid_argument);
  WriteText(p, R"({"scenes": ["flat"], "modes": ["safe"], "seeds": [1, 2, 1]})");
  CHECK_THROWS_WITH_AS(LoadSweepSpec(p.string()), doctest::Contains("seeds[2]: 1 is listed twice"),
                       std::invalid_argument);
  WriteText(p,
            R"({"scenes": ["flat"], "modes": ["safe"], "seeds": [1], "extra_args": ["--seed"]})");
  CHECK_THROWS_WITH_AS(LoadSweepSpec(p.string()), doctest::Contains("extra_args[0]"),
                       std::invalid_argument);
}

TEST_CASE("A run's traverse command line carries scene, mode, classifier, seed, out and extras") {
  SweepSpec spec;
  spec.scenes = {"mixed"};
  spec.modes = {"multi"};
  spec.classifiers = {"vlm"};
  spec.seeds = {7};
  spec.extra_args = {"--save-frames"};
  const auto runs = ExpandSweep(spec);
  REQUIRE(runs.size() == 1);
  const auto args = TraverseArgs(runs[0], spec, "/x/mixed/multi-vlm/seed-7");
  CHECK(args == std::vector<std::string>{"mixed", "--mode", "multi", "--classifier", "vlm",
                                         "--seed", "7", "--out", "/x/mixed/multi-vlm/seed-7",
                                         "--save-frames"});
  CHECK(ShellQuote("plain/path-1.json") == "plain/path-1.json");
  CHECK(ShellQuote("it's here") == "'it'\\''s here'");
}

TEST_CASE("Emitted jobs are one absolute shell line per pending run, complete runs left out") {
  TempDir tmp;
  const SweepSpec spec = SmallSpec(2);
  const fs::path out = tmp.path / "sweep";
  // one complete run, one half run
  RunMetrics m;
  m.scene = "flat";
  m.mode = "safe";
  WriteText(out / "flat/safe/seed-1/metrics.json", nav::io::ToJson(m).dump());
  WriteText(out / "flat/safe/seed-2/trajectory.csv", "t_s\n");
  const auto lines = EmitJobs(spec, out, "/opt/rover/bin/rover");
  CHECK(lines.size() == 7u);
  const std::string& first = lines.front();
  const fs::path run = fs::absolute(out / "flat/safe/seed-2").lexically_normal();
  CHECK(first.find("cd " + run.parent_path().string()) != std::string::npos);
  CHECK(first.find("rm -rf seed-2 .seed-2.staging-* seed-2.old-*") != std::string::npos);
  CHECK(first.find("/opt/rover/bin/rover traverse flat --mode safe --seed 2 --out " + run.string() +
                   " > " + run.string() + ".log 2>&1; [ $? -le 1 ]") != std::string::npos);

  // the line runs as is in a shell (with a fake rover) and completes the run
  const fs::path log = tmp.path / "calls.log";
  const fs::path fake = WriteFakeTraverse(tmp.path, log, 0.0, false);
  const fs::path bin = tmp.path / "bin/rover";
  WriteText(bin, "#!/bin/sh\nshift\nexec '" + fake.string() + "' \"$@\"\n");
  fs::permissions(bin, fs::perms::owner_all);
  const auto real_lines = EmitJobs(spec, out, bin);
  REQUIRE(real_lines.size() == 7u);
  WriteText(tmp.path / "job.sh", real_lines.front() + "\n");
  CHECK(std::system(("bash " + (tmp.path / "job.sh").string()).c_str()) == 0);
  CHECK(InspectRun(out / "flat/safe/seed-2") == RunState::kComplete);
  CHECK(EmitJobs(spec, out, bin).size() == 6u);
}

TEST_CASE("A sweep runs every run once, in parallel, and classifies exit codes") {
  TempDir tmp;
  const fs::path log = tmp.path / "calls.log";
  SweepOptions options;
  options.out_dir = tmp.path / "sweep";
  options.jobs = 3;
  options.command = {WriteFakeTraverse(tmp.path, log, 0.05, true).string()};
  const SweepSpec spec = SmallSpec(4);  // 2 scenes × 2 modes × 4 seeds
  int max_running = 0;
  const SweepResult r = RunSweep(spec, options, [&](const SweepProgress& p) {
    max_running = std::max(max_running, p.running);
    CHECK(p.running <= 3);
  });
  CHECK(r.runs.size() == 16u);
  CHECK(max_running == 3);
  CHECK(r.skipped == 0);
  CHECK(r.succeeded == 8);  // seeds 1 and 4
  CHECK(r.failed == 4);     // seed 2: exit 1 with metrics, a result
  CHECK(r.broken == 4);     // seed 3: exit 2
  for (const auto& run : r.runs) {
    if (run.run.seed == 3) {
      CHECK(run.outcome == RunOutcome::kBroken);
      CHECK(run.detail.find("exit 2") != std::string::npos);
      CHECK(ReadText(options.out_dir / (run.run.relative_dir.string() + ".log")) == "bad input\n");
    }
  }
  for (const auto& [dir, n] : CountLines(log, "start")) CHECK(n == 1);

  // a second sweep skips the complete runs and retries only the broken ones
  const SweepResult again = RunSweep(spec, options);
  CHECK(again.skipped == 12);
  CHECK(again.broken == 4);
}

TEST_CASE("A sweep killed half-way and restarted finishes every run exactly once") {
  // the kill takes the sweep's process group (sweep and children): killed runs are redone
  for (const bool kill_children : {true, false}) {
    CAPTURE(kill_children);
    TempDir tmp;
    const fs::path log = tmp.path / "calls.log";
    SweepOptions options;
    options.out_dir = tmp.path / "sweep";
    options.jobs = 2;
    options.command = {WriteFakeTraverse(tmp.path, log, 0.25, false).string()};
    const SweepSpec spec = SmallSpec(3);  // 12 runs
    const pid_t pid = ::fork();
    REQUIRE(pid >= 0);
    if (pid == 0) {
      ::setpgid(0, 0);
      try {
        (void)RunSweep(spec, options);
      } catch (...) {
        ::_exit(3);
      }
      ::_exit(0);
    }
    ::setpgid(pid, pid);
    // wait until a few runs are done and two are under way, then kill
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    while (CountLines(log, "done").size() < 3 && std::chrono::steady_clock::now() < deadline) {
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    if (kill_children) {
      ::kill(-pid, SIGKILL);
    } else {
      ::kill(pid, SIGKILL);  // the children live on, orphaned, holding their runs' locks
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    REQUIRE(WIFSIGNALED(status));
    const std::size_t done_before = CountLines(log, "done").size();
    CHECK(done_before >= 3u);
    CHECK(done_before < 12u);

    const SweepResult r = RunSweep(spec, options);
    CHECK(r.broken == 0);
    CHECK(r.succeeded + r.skipped == 12);
    CHECK(r.skipped >= static_cast<int>(done_before));
    const auto done = CountLines(log, "done");
    CHECK(done.size() == 12u);
    for (const auto& [dir, n] : done) CHECK(n == 1);  // no run committed twice
    const auto started = CountLines(log, "start");
    for (const auto& [dir, n] : started) {
      CAPTURE(dir);
      // an orphaned child finishes its run: nothing is started twice
      if (!kill_children) CHECK(n == 1);
      CHECK(n <= 2);
    }
    for (const auto& run : ExpandSweep(spec)) {
      CHECK(InspectRun(options.out_dir / run.relative_dir) == RunState::kComplete);
    }
    // no staging leftovers
    for (const auto& e : fs::recursive_directory_iterator(options.out_dir)) {
      CHECK(e.path().filename().string().find(".staging-") == std::string::npos);
    }
  }
}

TEST_CASE("A half run and a staging leftover are removed and the run redone") {
  TempDir tmp;
  const fs::path log = tmp.path / "calls.log";
  SweepOptions options;
  options.out_dir = tmp.path / "sweep";
  options.command = {WriteFakeTraverse(tmp.path, log, 0.0, false).string()};
  SweepSpec spec;
  spec.scenes = {"flat"};
  spec.modes = {"safe"};
  spec.seeds = {1};
  const fs::path run = options.out_dir / "flat/safe/seed-1";
  WriteText(run / "trajectory.csv", "t_s\n0\n");
  WriteText(run / "metrics.json", "{\"scene\": ");  // truncated
  WriteText(options.out_dir / "flat/safe/.seed-1.staging-99999/metrics.json", "{}");
  CHECK(InspectRun(run) == RunState::kPartial);
  const SweepResult r = RunSweep(spec, options);
  CHECK(r.succeeded == 1);
  CHECK(InspectRun(run) == RunState::kComplete);
  CHECK_FALSE(fs::exists(run / "trajectory.csv"));
  CHECK_FALSE(fs::exists(options.out_dir / "flat/safe/.seed-1.staging-99999"));
}

}  // namespace rover::tools
