// End-to-end: `rover terrain build` through the real binary.
#include <doctest/doctest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace fs = std::filesystem;

namespace {

struct Run {
  int exit_code;
  std::string output;  // stdout and stderr
};

Run Rover(const std::string& args, const std::string& env = "") {
  const std::string cmd = env + " " + std::string(ROVER_BIN) + " " + args + " 2>&1";
  Run r{-1, ""};
  FILE* pipe = ::popen(cmd.c_str(), "r");
  REQUIRE(pipe != nullptr);
  std::array<char, 4096> buf{};
  while (std::fgets(buf.data(), buf.size(), pipe)) r.output += buf.data();
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

fs::path TempDir(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("rover_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(p);
  fs::create_directories(p);
  return p;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const char* kScene = R"({"name": "cli", "size_x_m": 24, "size_y_m": 16, "seed": 7,
  "terrain": {"height_variation_m": 1.5}, "rocks": {"coverage": 0.05},
  "hazards": {"pit_count": 1},
  "start": {"x_m": 2, "y_m": 8, "yaw_rad": 0}, "goal_m": [22, 8], "clear_radius_m": 1.5})";

}  // namespace

TEST_CASE("rover terrain build writes every file and rebuilds them byte for byte") {
  const fs::path dir = TempDir("build");
  std::ofstream(dir / "scene.json") << kScene;
  // a separate cache for each build, so the second generates again rather than reading the first
  const Run a =
      Rover("terrain build " + (dir / "scene.json").string() + " --out " + (dir / "a").string(),
            "ROVER_CACHE_DIR=" + (dir / "cache_a").string());
  REQUIRE_MESSAGE(a.exit_code == 0, a.output);
  const Run b =
      Rover("terrain build " + (dir / "scene.json").string() + " --out " + (dir / "b").string(),
            "ROVER_CACHE_DIR=" + (dir / "cache_b").string());
  REQUIRE_MESSAGE(b.exit_code == 0, b.output);
  for (const char* f : {"heightmap.png", "heightmap.json", "classes.png", "albedo.png",
                        "rocks.json", "hazards.json", "scene.resolved.json"}) {
    INFO(f);
    REQUIRE(fs::exists(dir / "a" / f));
    CHECK(Slurp(dir / "a" / f) == Slurp(dir / "b" / f));
  }
  // the resolved spec names every default
  const std::string resolved = Slurp(dir / "a" / "scene.resolved.json");
  CHECK(resolved.find("\"gravity_mps2\": 3.71") != std::string::npos);
  CHECK(resolved.find("\"burial_fraction\"") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("rover terrain build rejects bad input with exit 2 and writes nothing") {
  const fs::path dir = TempDir("bad");
  std::ofstream(dir / "bad.json")
      << R"({"size_x_m": 24, "size_y_m": 16, "rocks": {"coverage": 2}})";
  const Run r =
      Rover("terrain build " + (dir / "bad.json").string() + " --out " + (dir / "out").string());
  CHECK(r.exit_code == 2);
  CHECK(r.output.find("bad.json: rocks.coverage: must be in [0, 0.3], got 2") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "out"));
  const Run missing =
      Rover("terrain build " + (dir / "nope.json").string() + " --out " + (dir / "out").string());
  CHECK(missing.exit_code == 2);
  CHECK(missing.output.find("nope.json") != std::string::npos);
  const Run no_out = Rover("terrain build flat-1");
  CHECK(no_out.exit_code == 2);
  CHECK(no_out.output.find("--out is required") != std::string::npos);
  const Run unknown = Rover("terrain build flat-1 --out x --colour red");
  CHECK(unknown.exit_code == 2);
  CHECK(unknown.output.find("unknown option '--colour'") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("rover --help lists the subcommands and each prints an example") {
  const Run help = Rover("--help");
  CHECK(help.exit_code == 0);
  CHECK(help.output.find("terrain") != std::string::npos);
  const Run build = Rover("terrain build --help");
  CHECK(build.exit_code == 0);
  CHECK(build.output.find("example") != std::string::npos);
  CHECK(Rover("no-such-command").exit_code == 2);
}
