#include "tools/sweep.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <deque>
#include <set>
#include <stdexcept>
#include <thread>

#include "nav/io/json_archive.h"
#include "tools/run_metrics.h"

extern char** environ;

namespace rover::tools {

namespace fs = std::filesystem;

namespace {

const std::vector<std::string> kModes = {"efficient", "safe", "conservative", "multi"};
const std::vector<std::string> kClassifiers = {"image", "vlm", "geometric", "oracle"};

std::string JoinNames(const std::vector<std::string>& names) {
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

bool Contains(const std::vector<std::string>& v, const std::string& x) {
  return std::find(v.begin(), v.end(), x) != v.end();
}

// the directory name of a scene: a preset as is, a path by its stem
std::string SceneDirName(const std::string& scene) {
  const bool is_path = scene.find('/') != std::string::npos ||
                       (scene.size() > 5 && scene.substr(scene.size() - 5) == ".json");
  if (!is_path) return scene;
  fs::path p(scene);
  if (p.filename().empty()) p = p.parent_path();
  return p.stem().string();
}

template <class T>
void RejectDuplicates(const std::vector<T>& v, const std::string& field) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) {
      if (v[i] == v[j]) {
        if constexpr (std::is_same_v<T, std::string>) {
          throw std::invalid_argument(field + "[" + std::to_string(i) + "]: '" + v[i] +
                                      "' is listed twice");
        } else {
          throw std::invalid_argument(field + "[" + std::to_string(i) +
                                      "]: " + std::to_string(v[i]) + " is listed twice");
        }
      }
    }
  }
}

// the staging leftovers of a killed run beside `run_dir` (tools/atomic_file.h's names)
std::vector<fs::path> StagingLeftovers(const fs::path& run_dir) {
  std::vector<fs::path> found;
  const fs::path parent = run_dir.parent_path();
  const std::string name = run_dir.filename().string();
  std::error_code ec;
  if (!fs::is_directory(parent, ec)) return found;
  const std::string staging_prefix = "." + name + ".staging-";
  const std::string old_prefix = name + ".old-";
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string f = e.path().filename().string();
    if (f.rfind(staging_prefix, 0) == 0 || f.rfind(old_prefix, 0) == 0) found.push_back(e.path());
  }
  return found;
}

// a run's lock: an flock(2) on <run_dir>.lock; -1 when another process holds it
int TryLockRun(const fs::path& run_dir) {
  std::error_code ec;
  fs::create_directories(run_dir.parent_path(), ec);
  const std::string lock_path = run_dir.string() + ".lock";
  const int fd = ::open(lock_path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) {
    throw std::runtime_error(lock_path + ": cannot be opened (" + std::strerror(errno) + ")");
  }
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

struct Child {
  std::size_t index{0};  // into the expanded runs
  pid_t pid{-1};
  int lock_fd{-1};
};

}  // namespace

void SweepSpec::Validate() const {
  if (scenes.empty()) throw std::invalid_argument("scenes: expected at least one scene");
  if (modes.empty()) {
    throw std::invalid_argument("modes: expected at least one of " + JoinNames(kModes));
  }
  if (seeds.empty()) throw std::invalid_argument("seeds: expected at least one seed");
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    if (SceneDirName(scenes[i]).empty()) {
      throw std::invalid_argument("scenes[" + std::to_string(i) + "]: '" + scenes[i] +
                                  "' names no scene");
    }
  }
  for (std::size_t i = 0; i < modes.size(); ++i) {
    if (!Contains(kModes, modes[i])) {
      throw std::invalid_argument("modes[" + std::to_string(i) + "]: '" + modes[i] +
                                  "' is not a mode (allowed: " + JoinNames(kModes) + ")");
    }
  }
  for (std::size_t i = 0; i < classifiers.size(); ++i) {
    if (!Contains(kClassifiers, classifiers[i])) {
      throw std::invalid_argument("classifiers[" + std::to_string(i) + "]: '" + classifiers[i] +
                                  "' is not a classifier (allowed: " + JoinNames(kClassifiers) +
                                  ")");
    }
  }
  RejectDuplicates(scenes, "scenes");
  std::vector<std::string> dir_names;
  for (const auto& s : scenes) dir_names.push_back(SceneDirName(s));
  RejectDuplicates(dir_names, "scenes (directory names)");
  RejectDuplicates(modes, "modes");
  RejectDuplicates(classifiers, "classifiers");
  RejectDuplicates(seeds, "seeds");
  const bool multi = Contains(modes, "multi");
  if (multi && classifiers.empty()) {
    throw std::invalid_argument("classifiers: mode 'multi' needs at least one of " +
                                JoinNames(kClassifiers));
  }
  if (!multi && !classifiers.empty()) {
    throw std::invalid_argument(
        "classifiers: only mode 'multi' uses a classifier, and modes lists no 'multi'");
  }
  for (std::size_t i = 0; i < extra_args.size(); ++i) {
    for (const char* reserved : {"--mode", "--classifier", "--seed", "--out"}) {
      if (extra_args[i] == reserved || extra_args[i].rfind(std::string(reserved) + "=", 0) == 0) {
        throw std::invalid_argument("extra_args[" + std::to_string(i) + "]: " + reserved +
                                    " is set by the sweep itself");
      }
    }
  }
}

SweepSpec LoadSweepSpec(const std::string& path) { return nav::io::LoadJsonFile<SweepSpec>(path); }

std::vector<SweepRun> ExpandSweep(const SweepSpec& spec) {
  std::vector<SweepRun> runs;
  for (const auto& scene : spec.scenes) {
    for (const auto& mode : spec.modes) {
      const std::vector<std::string> classifiers =
          mode == "multi" ? spec.classifiers : std::vector<std::string>{""};
      for (const auto& classifier : classifiers) {
        for (const auto seed : spec.seeds) {
          SweepRun r;
          r.scene = scene;
          r.mode = mode;
          r.classifier = classifier;
          r.seed = seed;
          r.relative_dir = fs::path(SceneDirName(scene)) /
                           (classifier.empty() ? mode : mode + "-" + classifier) /
                           ("seed-" + std::to_string(seed));
          runs.push_back(std::move(r));
        }
      }
    }
  }
  return runs;
}

RunState InspectRun(const fs::path& run_dir) {
  std::error_code ec;
  if (!fs::exists(run_dir, ec)) return RunState::kAbsent;
  const fs::path metrics = run_dir / "metrics.json";
  if (!fs::is_regular_file(metrics, ec)) return RunState::kPartial;
  try {
    (void)nav::io::LoadJsonFile<RunMetrics>(metrics.string());
  } catch (const std::exception&) {
    return RunState::kPartial;
  }
  return RunState::kComplete;
}

void ClearPartialRun(const fs::path& run_dir) {
  std::error_code ec;
  std::vector<fs::path> doomed = StagingLeftovers(run_dir);
  if (fs::exists(run_dir, ec)) doomed.push_back(run_dir);
  for (const auto& p : doomed) {
    fs::remove_all(p, ec);
    if (ec) throw std::runtime_error(p.string() + ": cannot be removed (" + ec.message() + ")");
  }
}

std::vector<std::string> TraverseArgs(const SweepRun& run, const SweepSpec& spec,
                                      const fs::path& run_dir) {
  std::error_code ec;
  std::string scene = run.scene;
  if (fs::exists(scene, ec)) scene = fs::absolute(scene).lexically_normal().string();
  std::vector<std::string> args = {scene, "--mode", run.mode};
  if (!run.classifier.empty()) {
    args.push_back("--classifier");
    args.push_back(run.classifier);
  }
  args.push_back("--seed");
  args.push_back(std::to_string(run.seed));
  args.push_back("--out");
  args.push_back(run_dir.string());
  args.insert(args.end(), spec.extra_args.begin(), spec.extra_args.end());
  return args;
}

std::string ShellQuote(const std::string& word) {
  const bool plain = !word.empty() && std::all_of(word.begin(), word.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || std::strchr("_-.,/:=+@%", c);
  });
  if (plain) return word;
  std::string q = "'";
  for (const char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::vector<std::string> EmitJobs(const SweepSpec& spec, const fs::path& out_dir,
                                  const fs::path& rover_bin) {
  const fs::path out = fs::absolute(out_dir).lexically_normal();
  const fs::path bin = fs::absolute(rover_bin).lexically_normal();
  std::vector<std::string> lines;
  for (const auto& run : ExpandSweep(spec)) {
    const fs::path run_dir = out / run.relative_dir;
    if (InspectRun(run_dir) == RunState::kComplete) continue;
    const std::string name = run_dir.filename().string();
    const std::string parent = ShellQuote(run_dir.parent_path().string());
    // clear a partial run, run it, and count exit 1 (the experiment failed) as done
    std::string line = "mkdir -p " + parent + " && cd " + parent + " && rm -rf " + name + " ." +
                       name + ".staging-* " + name + ".old-* && " + ShellQuote(bin.string()) +
                       " traverse";
    for (const auto& a : TraverseArgs(run, spec, run_dir)) {
      line += ' ';
      line += ShellQuote(a);
    }
    line += " > " + ShellQuote(run_dir.string() + ".log") + " 2>&1; [ $? -le 1 ]";
    lines.push_back(std::move(line));
  }
  return lines;
}

SweepResult RunSweep(const SweepSpec& spec, const SweepOptions& options,
                     const std::function<void(const SweepProgress&)>& progress) {
  if (options.jobs < 1) {
    throw std::invalid_argument("jobs: expected at least 1, got " + std::to_string(options.jobs));
  }
  if (options.command.empty()) throw std::invalid_argument("command: expected a program");
  const std::vector<SweepRun> runs = ExpandSweep(spec);
  SweepResult result;
  result.runs.resize(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) result.runs[i].run = runs[i];

  std::deque<std::size_t> pending;
  for (std::size_t i = 0; i < runs.size(); ++i) pending.push_back(i);
  std::deque<std::size_t> busy;  // locked by another process: retried later
  std::vector<Child> children;
  SweepProgress state;
  state.total = static_cast<int>(runs.size());
  const auto report = [&] {
    state.running = static_cast<int>(children.size());
    if (progress) progress(state);
  };
  const auto finish = [&](std::size_t i, RunOutcome outcome, std::string detail) {
    result.runs[i].outcome = outcome;
    result.runs[i].detail = std::move(detail);
    ++state.done;
    switch (outcome) {
      case RunOutcome::kSkipped:
        ++result.skipped;
        break;
      case RunOutcome::kSucceeded:
        ++result.succeeded;
        break;
      case RunOutcome::kFailed:
        ++result.failed;
        ++state.failed;
        break;
      case RunOutcome::kBroken:
        ++result.broken;
        ++state.broken;
        break;
    }
  };

  // starts run i if its lock is free; false when another process holds it
  const auto try_start = [&](std::size_t i) -> bool {
    const fs::path run_dir = options.out_dir / runs[i].relative_dir;
    const int lock_fd = TryLockRun(run_dir);
    if (lock_fd < 0) return false;
    if (InspectRun(run_dir) == RunState::kComplete) {
      ::close(lock_fd);
      finish(i, RunOutcome::kSkipped, "");
      return true;
    }
    ClearPartialRun(run_dir);
    const std::string log_path = run_dir.string() + ".log";
    const int log_fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (log_fd < 0) {
      ::close(lock_fd);
      throw std::runtime_error(log_path + ": cannot be written (" + std::strerror(errno) + ")");
    }
    std::vector<std::string> argv_s = options.command;
    const auto targs = TraverseArgs(runs[i], spec, run_dir);
    argv_s.insert(argv_s.end(), targs.begin(), targs.end());
    std::vector<char*> argv;
    for (auto& s : argv_s) argv.push_back(s.data());
    argv.push_back(nullptr);
    // the child writes its log and inherits the run's lock (dup2 clears close-on-exec)
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, log_fd, STDOUT_FILENO);
    posix_spawn_file_actions_adddup2(&actions, log_fd, STDERR_FILENO);
    const int lock_target = lock_fd == 3 ? 4 : 3;
    posix_spawn_file_actions_adddup2(&actions, lock_fd, lock_target);
    pid_t pid = -1;
    const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    ::close(log_fd);
    if (rc != 0) {
      ::close(lock_fd);
      throw std::runtime_error(options.command[0] + ": cannot be started (" + std::strerror(rc) +
                               ")");
    }
    children.push_back({i, pid, lock_fd});
    return true;
  };

  report();
  while (!pending.empty() || !busy.empty() || !children.empty()) {
    // start what the job limit allows: new runs first, then runs that were busy
    bool started = false;
    while (children.size() < static_cast<std::size_t>(options.jobs) && !pending.empty()) {
      const std::size_t i = pending.front();
      pending.pop_front();
      if (try_start(i)) {
        started = true;
      } else {
        busy.push_back(i);
      }
    }
    for (std::size_t k = busy.size();
         k > 0 && children.size() < static_cast<std::size_t>(options.jobs); --k) {
      const std::size_t i = busy.front();
      busy.pop_front();
      if (try_start(i)) {
        started = true;
      } else {
        busy.push_back(i);
      }
    }
    if (started) report();

    // collect the children that ended
    bool ended = false;
    for (std::size_t c = 0; c < children.size();) {
      int status = 0;
      const pid_t r = ::waitpid(children[c].pid, &status, WNOHANG);
      if (r == 0 || (r < 0 && errno == EINTR)) {
        ++c;
        continue;
      }
      const Child child = children[c];
      children.erase(children.begin() + static_cast<std::ptrdiff_t>(c));
      const fs::path run_dir = options.out_dir / runs[child.index].relative_dir;
      const std::string log = run_dir.string() + ".log";
      const bool complete = InspectRun(run_dir) == RunState::kComplete;
      ::close(child.lock_fd);
      if (r < 0) {
        finish(child.index, RunOutcome::kBroken, "the child was lost (waitpid failed); see " + log);
      } else if (WIFEXITED(status) && (WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 1)) {
        if (complete) {
          finish(child.index,
                 WEXITSTATUS(status) == 0 ? RunOutcome::kSucceeded : RunOutcome::kFailed, "");
        } else {
          finish(child.index, RunOutcome::kBroken,
                 "exit " + std::to_string(WEXITSTATUS(status)) +
                     " but no valid metrics.json; see " + log);
        }
      } else if (WIFEXITED(status)) {
        finish(child.index, RunOutcome::kBroken,
               "exit " + std::to_string(WEXITSTATUS(status)) + "; see " + log);
      } else {
        finish(child.index, RunOutcome::kBroken,
               "killed by signal " + std::to_string(WTERMSIG(status)) + "; see " + log);
      }
      ended = true;
    }
    if (ended) report();
    if (!ended && !started) {
      std::this_thread::sleep_for(std::chrono::duration<double>(options.poll_interval_s));
    }
  }
  return result;
}

}  // namespace rover::tools
