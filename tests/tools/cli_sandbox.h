#pragma once
// Running the real `rover` binary (ROVER_BIN) from end-to-end tests: a fresh temp directory with
// its own scene cache, removed at the end of the test, and the run's exit code, stdout and stderr.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace rover::test {

struct CliRun {
  int exit_code;
  std::string out;  // stdout
  std::string err;  // stderr
};

class CliSandbox {
 public:
  /// Directory <tmp>/<prefix><name>_<pid>, emptied first.
  CliSandbox(const std::string& prefix, const std::string& name)
      : dir(std::filesystem::temp_directory_path() /
            (prefix + name + "_" + std::to_string(::getpid()))) {
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
  }
  ~CliSandbox() {
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  CliSandbox(const CliSandbox&) = delete;
  CliSandbox& operator=(const CliSandbox&) = delete;

  std::string operator/(const std::string& f) const { return (dir / f).string(); }

  /// Runs `rover ARGS` with `env` (NAME=value ...) prepended and the sandbox's scene cache.
  CliRun Rover(const std::string& args, const std::string& env = "") const {
    const std::string out = (dir / "stdout.txt").string(), err = (dir / "stderr.txt").string();
    const std::string cmd = env + " ROVER_CACHE_DIR='" + (dir / "cache").string() + "' '" +
                            std::string(ROVER_BIN) + "' " + args + " >'" + out + "' 2>'" + err +
                            "'";
    const int status = std::system(cmd.c_str());
    CliRun r{WIFEXITED(status) ? WEXITSTATUS(status) : -1, Slurp(out), Slurp(err)};
    std::filesystem::remove(out);
    std::filesystem::remove(err);
    return r;
  }
  void Write(const std::string& f, const std::string& text) const {
    std::ofstream(dir / f) << text;
  }
  static std::string Slurp(const std::string& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  }

  std::filesystem::path dir;
};

}  // namespace rover::test
