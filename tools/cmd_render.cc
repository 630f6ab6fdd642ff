// `rover render`: camera images of a scene from a pose, or evenly spaced along its route.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "nav/io/json_archive.h"
#include "sim/render/camera.h"
#include "sim/render/camera_poses.h"
#include "sim/rover_model.h"
#include "tools/atomic_file.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/image_io.h"
#include "tools/scene_loader.h"

namespace rover::tools {

namespace {

namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

constexpr const char* kUsage =
    "usage: rover render SCENE --pose X,Y,YAW [options] --out FILE.png|.jpg\n"
    "       rover render SCENE --along-route N [options] --out DIR\n\n"
    "Renders the rover's navigation camera (OSMesa) on SCENE (a preset such as 'mixed' or\n"
    "'rocky-2', a scene JSON, or a directory written by 'rover terrain build'). The rover stands\n"
    "on the terrain at X, Y (m) with heading YAW (rad, counter-clockwise from east), tilted to\n"
    "the ground under its wheels; the camera sits on its mast mount (sim/rover_model.h). Beside\n"
    "each image a .json file gives the intrinsics (fx fy cx cy, pixels), the pose X_WC (camera\n"
    "frame: x right, y down, z forward) and the settings used.\n\n"
    "options:\n"
    "  --pose X,Y,YAW       rover position (m) and heading (rad)\n"
    "  --along-route N      N images evenly spaced from start through the waypoints to the goal,\n"
    "                       heading along the route; written as DIR/route-000.png, ...\n"
    "  --out PATH           the image file (.png or .jpg), or the directory with --along-route\n"
    "  --format png|jpg     image format with --along-route (default png)\n"
    "  --pitch DEG          camera pitch down from the body's x axis (default: rover model, 20)\n"
    "  --mast-height M      optical centre above the ground (default: rover model, 1.85)\n"
    "  --fov DEG            horizontal field of view (default: rover model, 70)\n"
    "  --width W --height H image size in pixels (default 640 × 480, up to 1280 × 960)\n"
    "  --depth FILE.png     also write depth as a 16-bit PNG in millimetres (0 = sky)\n"
    "  --settings FILE      RenderSettings JSON (sun, sky, haze, shadows, LOD; unknown keys are\n"
    "                       errors); the resolved settings are written into each .json\n"
    "  --no-shadows         switch shadow mapping off\n\n"
    "examples:\n"
    "  rover render rocky-2 --pose 20,30,0 --pitch 15 --out rocky2.png\n"
    "  rover render mixed --along-route 12 --out renders/mixed\n";

struct RenderRequest {
  std::string scene;
  std::optional<std::vector<double>> pose;
  int along_route{0};
  std::string out;
  std::string format{"png"};
  std::string depth_out;
  double pitch_down_deg{20.0};
  double mast_height_m{1.85};
  double forward_m{0.9};
  sim::CameraSpec camera;
  sim::RenderSettings settings;
};

RenderRequest ParseRequest(const ParsedArgs& a) {
  RenderRequest r;
  if (a.positional().size() != 1) throw UsageError("expected one SCENE argument");
  r.scene = a.positional()[0];
  // defaults from the rover model's camera mount
  const sim::RoverModel rover;
  r.pitch_down_deg = rover.camera.mount.pitch_down_deg;
  r.mast_height_m = rover.camera.mount.p_R_m.z();
  r.forward_m = rover.camera.mount.p_R_m.x();
  r.camera.horizontal_fov_rad = rover.camera.horizontal_fov_deg * kDeg;

  r.pose = a.GetNumbers("--pose", 3);
  r.along_route = a.GetInt("--along-route", 0);
  if (r.pose.has_value() == a.Has("--along-route"))
    throw UsageError("give exactly one of --pose X,Y,YAW and --along-route N");
  if (a.Has("--along-route") && (r.along_route < 1 || r.along_route > 10000))
    throw UsageError("--along-route: must be in [1, 10000], got " + std::to_string(r.along_route));
  r.out = a.Require("--out");
  r.format = a.GetOr("--format", "png");
  if (r.format != "png" && r.format != "jpg")
    throw UsageError("--format: must be png or jpg, got '" + r.format + "'");
  r.depth_out = a.GetOr("--depth", "");
  if (!r.depth_out.empty() && r.along_route > 0)
    throw UsageError("--depth: only with --pose (with --along-route depth goes beside each image)");
  r.pitch_down_deg = a.GetDouble("--pitch", r.pitch_down_deg);
  if (!(r.pitch_down_deg >= -90 && r.pitch_down_deg <= 90))
    throw UsageError("--pitch: must be in [-90, 90] degrees");
  r.mast_height_m = a.GetDouble("--mast-height", r.mast_height_m);
  if (!(r.mast_height_m >= 0.05 && r.mast_height_m <= 100))
    throw UsageError("--mast-height: must be in [0.05, 100] m");
  r.camera.horizontal_fov_rad = a.GetDouble("--fov", r.camera.horizontal_fov_rad / kDeg) * kDeg;
  r.camera.width_px = a.GetInt("--width", r.camera.width_px);
  r.camera.height_px = a.GetInt("--height", r.camera.height_px);
  // the flags by name (CameraSpec::Validate below names the fields)
  if (r.camera.width_px < 16 || r.camera.width_px > 1280)
    throw UsageError("--width: must be in [16, 1280] pixels, got " +
                     std::to_string(r.camera.width_px));
  if (r.camera.height_px < 16 || r.camera.height_px > 960)
    throw UsageError("--height: must be in [16, 960] pixels, got " +
                     std::to_string(r.camera.height_px));
  r.camera.with_depth = !r.depth_out.empty();
  try {
    r.camera.Validate();
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("camera: ") + e.what());
  }
  if (const auto path = a.Get("--settings"))
    r.settings = nav::io::LoadJsonFile<sim::RenderSettings>(*path);
  if (a.Has("--no-shadows")) r.settings.shadows = false;
  return r;
}

nlohmann::json PoseJson(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  nlohmann::json m = nlohmann::json::array();
  for (int i = 0; i < 4; ++i) m.push_back({X(i, 0), X(i, 1), X(i, 2), X(i, 3)});
  return {{"translation_m", {X.translation().x(), X.translation().y(), X.translation().z()}},
          {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
          {"matrix", m}};
}

// writes image + metadata; returns the frame time
double RenderOne(sim::Renderer& renderer, const sim::TerrainModel& terrain, const RenderRequest& r,
                 const sim::Pose2Spec& pose, const std::string& image_path,
                 const std::string& depth_path) {
  const sim::RoverModel rover;
  std::vector<Eigen::Vector2d> wheels;
  for (int i = 0; i < sim::RoverModel::kNumWheels; ++i)
    wheels.push_back(rover.WheelHub_R(i).head<2>());
  const Eigen::Isometry3d X_WB =
      sim::BodyPoseOnTerrain(terrain, pose.x_m, pose.y_m, pose.yaw_rad, wheels);
  const Eigen::Isometry3d X_WC = sim::CameraPoseOnBody(
      X_WB, Eigen::Vector3d(r.forward_m, 0.0, r.mast_height_m), r.pitch_down_deg * kDeg);
  sim::CameraSpec camera = r.camera;
  camera.with_depth = !depth_path.empty();
  const sim::CameraImage im = renderer.Render(X_WC, camera);

  WriteImage(image_path, Image8{im.width, im.height, 3, im.rgb});
  if (!depth_path.empty()) {
    Image16 d{im.width, im.height, std::vector<std::uint16_t>(im.depth_m.size(), 0)};
    for (size_t i = 0; i < d.data.size(); ++i)
      if (std::isfinite(im.depth_m[i]))
        d.data[i] =
            static_cast<std::uint16_t>(std::clamp(std::lround(im.depth_m[i] * 1000.0), 1L, 65535L));
    WritePng16(depth_path, d);
  }
  const auto& k = im.intrinsics;
  const nlohmann::json meta = {
      {"scene", terrain.spec.name},
      {"image", fs::path(image_path).filename().string()},
      {"width_px", im.width},
      {"height_px", im.height},
      {"intrinsics", {{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}}},
      {"camera_frame", "x right, y down, z forward (optical axis); pixel (0,0) = top-left corner"},
      {"rover_pose", {{"x_m", pose.x_m}, {"y_m", pose.y_m}, {"yaw_rad", pose.yaw_rad}}},
      {"X_WB", PoseJson(X_WB)},
      {"X_WC", PoseJson(X_WC)},
      {"pitch_down_deg", r.pitch_down_deg},
      {"mast_height_m", r.mast_height_m},
      {"ground_class",
       [&]() -> nlohmann::json {
         const auto c = terrain.ClassAt({pose.x_m, pose.y_m});
         return c ? nlohmann::json(sim::ToString(*c)) : nlohmann::json(nullptr);
       }()},
      {"camera", nav::io::ToJson(camera)},
      {"settings", nav::io::ToJson(r.settings)},
      {"render_ms", renderer.last_stats().cpu_s * 1e3},
  };
  WriteFileAtomic(fs::path(image_path).replace_extension(".json").string(), meta.dump(2) + "\n");
  return renderer.last_stats().cpu_s;
}

}  // namespace

int RunRender(const std::vector<std::string>& args) {
  const ParsedArgs a = ParseArgs(args, {{"--pose"},
                                        {"--along-route"},
                                        {"--out"},
                                        {"--format"},
                                        {"--pitch"},
                                        {"--mast-height"},
                                        {"--fov"},
                                        {"--width"},
                                        {"--height"},
                                        {"--depth"},
                                        {"--settings"},
                                        {"--no-shadows", false}});
  if (a.help()) {
    std::printf("%s", kUsage);
    return kExitOk;
  }
  const RenderRequest r = ParseRequest(a);
  if (r.pose) {
    const std::string ext = fs::path(r.out).extension().string();
    if (ext != ".png" && ext != ".jpg" && ext != ".jpeg")
      throw UsageError("--out: must end in .png or .jpg, got '" + r.out + "'");
  }

  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const sim::TerrainModel terrain = LoadTerrain(r.scene);
  const double load_s = std::chrono::duration<double>(Clock::now() - t0).count();
  auto renderer = sim::MakeRenderer(terrain, r.settings);
  const auto& ss = renderer->scene_stats();
  std::printf("scene %s: %d×%d cells, %d rocks; load %.2f s, context %.3f s, upload %.3f s\n",
              terrain.spec.name.c_str(), terrain.grid.size_x, terrain.grid.size_y, ss.rocks, load_s,
              ss.context_s, ss.upload_s);

  if (r.pose) {
    const sim::Pose2Spec pose{(*r.pose)[0], (*r.pose)[1], (*r.pose)[2]};
    const double s = RenderOne(*renderer, terrain, r, pose, r.out, r.depth_out);
    std::printf("wrote %s (%d×%d, %.1f ms)\n", r.out.c_str(), r.camera.width_px, r.camera.height_px,
                s * 1e3);
    return kExitOk;
  }
  fs::create_directories(r.out);
  const auto poses = sim::PosesAlongRoute(terrain.spec, r.along_route);
  nlohmann::json index = nlohmann::json::array();
  double total = 0;
  for (size_t i = 0; i < poses.size(); ++i) {
    char name[64];
    std::snprintf(name, sizeof(name), "route-%03zu.%s", i, r.format.c_str());
    const std::string path = (fs::path(r.out) / name).string();
    total += RenderOne(*renderer, terrain, r, poses[i], path, "");
    const auto c = terrain.ClassAt({poses[i].x_m, poses[i].y_m});
    index.push_back({{"image", name},
                     {"x_m", poses[i].x_m},
                     {"y_m", poses[i].y_m},
                     {"yaw_rad", poses[i].yaw_rad},
                     {"ground_class", c ? sim::ToString(*c) : "outside"}});
  }
  WriteFileAtomic((fs::path(r.out) / "route.json").string(), index.dump(2) + "\n");
  std::printf("wrote %zu images to %s (mean %.1f ms per frame)\n", poses.size(), r.out.c_str(),
              1e3 * total / poses.size());
  return kExitOk;
}

}  // namespace rover::tools
