// `rover scan SCENE --pose X,Y,YAW --sensor lidar|depth --out FILE.ply`: one ray-cast scan of the
// rover's lidar or depth camera, standing at a pose on the scene, as a PLY point cloud.
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "sim/depth_camera.h"
#include "sim/lidar.h"
#include "sim/world.h"
#include "tools/atomic_file.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/rover_model_io.h"
#include "tools/scene_loader.h"

namespace rover::tools {
namespace {

constexpr const char* kUsage =
    "usage: rover scan SCENE --pose X,Y,YAW --sensor lidar|depth --out FILE.ply\n"
    "                  [--rover NAME|FILE] [--seed N] [--frame world|sensor] [--threads N]\n\n"
    "Stands the rover at X,Y (m) heading YAW (rad) on the scene (settled on its wheels for 1 s\n"
    "of simulated time) and casts one lidar scan or depth frame with the model's sensor (mount,\n"
    "resolution, range and noise from the rover model; noise from --seed). Writes the returns\n"
    "(no-hit rays are left out) as an ASCII PLY: x y z in the world frame (default) or in the\n"
    "sensor frame, plus the range. Prints the number of rays, returns and the sensor pose.\n\n"
    "example:\n"
    "  rover scan rocky --pose 30,30,0 --sensor lidar --out /tmp/rocky_lidar.ply\n";

}  // namespace

int RunScan(const std::vector<std::string>& args) {
  const ParsedArgs a = ParseArgs(
      args,
      {{"--pose"}, {"--sensor"}, {"--out"}, {"--rover"}, {"--seed"}, {"--frame"}, {"--threads"}});
  if (a.help()) {
    std::printf("%s", kUsage);
    return kExitOk;
  }
  if (a.positional().size() != 1) throw UsageError("expected one SCENE argument");
  const auto pose = a.GetNumbers("--pose", 3);
  if (!pose) throw UsageError("--pose: required (X,Y,YAW)");
  const std::string sensor = a.Require("--sensor");
  if (sensor != "lidar" && sensor != "depth")
    throw UsageError("--sensor: expected lidar or depth, got '" + sensor + "'");
  const std::string frame = a.GetOr("--frame", "world");
  if (frame != "world" && frame != "sensor")
    throw UsageError("--frame: expected world or sensor, got '" + frame + "'");
  const std::string out = a.Require("--out");
  const int seed = a.GetInt("--seed", 1);
  const int threads = a.GetInt("--threads", 2);
  if (threads < 1 || threads > 16) throw UsageError("--threads: must be in [1, 16]");

  const sim::RoverModel model = LoadRoverModel(a.GetOr("--rover", "default"));
  const sim::TerrainModel terrain = LoadTerrain(a.positional()[0]);
  const double sx = terrain.grid.size_x * terrain.grid.resolution_m;
  const double sy = terrain.grid.size_y * terrain.grid.resolution_m;
  if (!((*pose)[0] >= 0 && (*pose)[0] <= sx && (*pose)[1] >= 0 && (*pose)[1] <= sy))
    throw UsageError("--pose: X,Y must lie on the scene [0, " + std::to_string(sx) + "] x [0, " +
                     std::to_string(sy) + "]");
  sim::WorldParams params;
  params.ray_threads = threads;
  sim::World world(terrain, model, params, {(*pose)[0], (*pose)[1], (*pose)[2]});
  if (world.StepTo(1.0) != sim::StepStatus::kOk)
    throw std::runtime_error("physics blew up while settling: " + world.blowup_reason());

  std::mt19937_64 rng(static_cast<std::uint64_t>(seed));
  sim::PointCloud cloud;
  if (sensor == "lidar") {
    cloud = sim::ScanLidar(world, model.lidar, world.state().X_WR, world.time_s(), rng, threads);
  } else {
    cloud = sim::RenderDepth(world, model.depth_camera, world.state().X_WR, world.time_s(), rng,
                             threads)
                .cloud;
  }
  // PLY: returns only
  const int hits = cloud.num_hits();
  std::string ply = "ply\nformat ascii 1.0\ncomment rover scan " + sensor + " frame " + frame +
                    "\nelement vertex " + std::to_string(hits) +
                    "\nproperty float x\nproperty float y\nproperty float z\nproperty float "
                    "range\nend_header\n";
  char buf[128];
  for (std::size_t i = 0; i < cloud.points_L.size(); ++i) {
    if (!cloud.hit[i]) continue;
    const Eigen::Vector3d p = frame == "world"
                                  ? Eigen::Vector3d(cloud.X_WL * cloud.points_L[i].cast<double>())
                                  : Eigen::Vector3d(cloud.points_L[i].cast<double>());
    std::snprintf(buf, sizeof buf, "%.4f %.4f %.4f %.4f\n", p.x(), p.y(), p.z(), cloud.ranges_m[i]);
    ply += buf;
  }
  WriteFileAtomic(out, ply);
  const Eigen::Vector3d o = cloud.X_WL.translation();
  std::printf("%s: %zu rays, %d returns; sensor at (%.3f, %.3f, %.3f) -> %s\n", sensor.c_str(),
              cloud.points_L.size(), hits, o.x(), o.y(), o.z(), out.c_str());
  return kExitOk;
}

}  // namespace rover::tools
