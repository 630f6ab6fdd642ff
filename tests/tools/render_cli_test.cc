// End-to-end: `rover render` through the real binary on a small generated scene (temp dirs only,
// a private scene cache): one pose to PNG/JPEG at the requested size, N images along the route,
// refused flags, and a GL context that cannot be created.
#include <doctest/doctest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "tests/tools/cli_sandbox.h"
#include "tools/image_io.h"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Run = rover::test::CliRun;

// a fresh temp directory with its own scene cache, removed at the end of the test
struct Sandbox : rover::test::CliSandbox {
  explicit Sandbox(const std::string& name) : CliSandbox("rover_render_cli_", name) {}
};

// a small scene (30 × 20 m at 0.1 m) with rocks, a start, a waypoint and a goal
const char* kScene = R"({"name": "cli-render", "size_x_m": 30, "size_y_m": 20, "seed": 5,
  "resolution_m": 0.1,
  "terrain": {"height_variation_m": 0.3},
  "rocks": {"coverage": 0.03},
  "start": {"x_m": 3, "y_m": 10, "yaw_rad": 0}, "goal_m": [27, 10],
  "waypoints_m": [[15, 13]], "clear_radius_m": 2})";

std::string WriteScene(const Sandbox& box) {
  const std::string path = box / "scene.json";
  std::ofstream(path) << kScene;
  return path;
}

// mean and spread of the image's grey levels: a rendered view is neither blank nor noise-free
double GreySpread(const rover::tools::Image8& im) {
  double sum = 0, sum2 = 0;
  const double n = static_cast<double>(im.data.size());
  for (auto v : im.data) sum += v, sum2 += static_cast<double>(v) * v;
  const double mean = sum / n;
  return std::sqrt(std::max(0.0, sum2 / n - mean * mean));
}

}  // namespace

TEST_CASE("rover render --pose writes a PNG and a JPEG of the requested size with metadata") {
  const Sandbox box("pose");
  const std::string scene = WriteScene(box);
  const Run png = box.Rover("render '" + scene + "' --pose 5,10,0.2 --width 320 --height 200 " +
                            "--out '" + box / "view.png" + "'");
  REQUIRE_MESSAGE(png.exit_code == 0, png.err);
  const auto im = rover::tools::ReadImage(box / "view.png");
  CHECK(im.width == 320);
  CHECK(im.height == 200);
  CHECK(im.channels == 3);
  CHECK(GreySpread(im) > 5.0);
  // the metadata beside it: intrinsics of a 320-wide pinhole at the rover model's FOV, the pose
  const json meta = json::parse(Sandbox::Slurp(box / "view.json"));
  CHECK(meta["width_px"] == 320);
  CHECK(meta["height_px"] == 200);
  CHECK(meta["intrinsics"]["cx"].get<double>() == doctest::Approx(160.0));
  CHECK(meta["intrinsics"]["cy"].get<double>() == doctest::Approx(100.0));
  const double fov = meta["camera"]["horizontal_fov_rad"].get<double>();
  CHECK(meta["intrinsics"]["fx"].get<double>() == doctest::Approx(160.0 / std::tan(fov / 2)));
  CHECK(meta["rover_pose"]["x_m"].get<double>() == doctest::Approx(5.0));
  CHECK(meta["rover_pose"]["yaw_rad"].get<double>() == doctest::Approx(0.2));

  const Run jpg = box.Rover("render '" + scene + "' --pose 5,10,0.2 --width 160 --height 120 " +
                            "--out '" + box / "view.jpg" + "'");
  REQUIRE_MESSAGE(jpg.exit_code == 0, jpg.err);
  const std::string bytes = Sandbox::Slurp(box / "view.jpg");
  REQUIRE(bytes.size() > 3);
  CHECK(static_cast<unsigned char>(bytes[0]) == 0xFF);  // JPEG SOI marker
  CHECK(static_cast<unsigned char>(bytes[1]) == 0xD8);
  const auto j = rover::tools::ReadImage(box / "view.jpg");
  CHECK(j.width == 160);
  CHECK(j.height == 120);
}

TEST_CASE("rover render --along-route N writes N images and an index along the route") {
  const Sandbox box("route");
  const std::string scene = WriteScene(box);
  const Run r = box.Rover("render '" + scene + "' --along-route 3 --width 96 --height 64 --out '" +
                          box / "route" + "'");
  REQUIRE_MESSAGE(r.exit_code == 0, r.err);
  int images = 0;
  for (const auto& e : fs::directory_iterator(box / "route"))
    images += e.path().extension() == ".png";
  CHECK(images == 3);
  const json index = json::parse(Sandbox::Slurp(box / "route/route.json"));
  REQUIRE(index.size() == 3);
  // first at the start, last at the goal
  CHECK(index[0]["x_m"].get<double>() == doctest::Approx(3.0));
  CHECK(index[2]["x_m"].get<double>() == doctest::Approx(27.0));
  for (int i = 0; i < 3; ++i) {
    const auto im =
        rover::tools::ReadImage(box / ("route/" + index[i]["image"].get<std::string>()));
    CHECK(im.width == 96);
    CHECK(im.height == 64);
  }
}

TEST_CASE("rover render refuses a bad --width with exit 2 naming the flag and the range") {
  const Sandbox box("bad");
  const std::string scene = WriteScene(box);
  for (const char* w : {"4000", "8", "abc"}) {
    CAPTURE(w);
    const Run r = box.Rover("render '" + scene + "' --pose 5,10,0 --width " + std::string(w) +
                            " --out '" + box / "x.png" + "'");
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("--width") != std::string::npos);
    if (std::string(w) != "abc") CHECK(r.err.find("[16, 1280]") != std::string::npos);
    CHECK_FALSE(fs::exists(box / "x.png"));
  }
  const Run both = box.Rover("render '" + scene + "' --pose 5,10,0 --along-route 2 --out '" +
                             box / "x.png" + "'");
  CHECK(both.exit_code == 2);
  CHECK(both.err.find("--along-route") != std::string::npos);
}

TEST_CASE("rover render fails clearly, without crashing, when no GL context can be created") {
  const Sandbox box("nocontext");
  const std::string scene = WriteScene(box);
  // Mesa's software screen refuses an unknown driver name, so the context cannot be made
  const Run r = box.Rover("render '" + scene + "' --pose 5,10,0 --out '" + box / "x.png" + "'",
                          "GALLIUM_DRIVER=no-such-driver");
  CHECK(r.exit_code == 2);
  CHECK(r.err.find("OSMesa: cannot create") != std::string::npos);
  CHECK_FALSE(fs::exists(box / "x.png"));
}

TEST_CASE("rover render keeps the look of the reference renders (<= 2 grey levels per channel)") {
  // the reference: tests/sim/render/golden (see its README), rendered before the speed-ups
  const Sandbox box("golden");
  const std::string golden = std::string(ROVER_SOURCE_DIR) + "/tests/sim/render/golden";
  const char* poses[] = {"3,8,0", "10,4,0.8", "20,12,-2.5"};
  for (int k = 0; k < 3; ++k) {
    CAPTURE(poses[k]);
    const std::string out = box / ("view-" + std::to_string(k) + ".png");
    const Run r = box.Rover("render '" + golden + "/scene' --pose " + poses[k] +
                            " --width 160 --height 120 --out '" + out + "'");
    REQUIRE_MESSAGE(r.exit_code == 0, r.err);
    const auto now = rover::tools::ReadImage(out);
    const auto ref = rover::tools::ReadImage(golden + "/views/view-" + std::to_string(k) + ".png");
    REQUIRE(now.data.size() == ref.data.size());
    double mad[3] = {0, 0, 0};
    for (size_t i = 0; i < now.data.size(); ++i)
      mad[i % 3] += std::abs(static_cast<int>(now.data[i]) - static_cast<int>(ref.data[i]));
    for (double& m : mad) m /= static_cast<double>(now.data.size() / 3);
    CAPTURE(mad[0]);
    CAPTURE(mad[1]);
    CAPTURE(mad[2]);
    for (double m : mad) CHECK(m <= 2.0);
  }
}
