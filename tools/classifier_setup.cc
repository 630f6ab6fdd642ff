#include "tools/classifier_setup.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "sim/render/camera_poses.h"
#include "tools/perception_setup.h"
#include "tools/scene_loader.h"

namespace rover::tools {

namespace {
constexpr double kDegToRad = std::numbers::pi / 180.0;
}

perception::RoverFacts RoverFactsFromModel(const sim::RoverModel& model) {
  perception::RoverFacts f;
  f.name = model.name == "default" ? "the rover" : model.name;
  f.length_m = model.chassis.overall_length_m;
  f.width_m = model.chassis.overall_width_m;
  f.height_m = model.camera.mount.p_R_m.z();
  f.ground_clearance_m = model.chassis.ground_clearance_m;
  // the same limits perception plans with
  const perception::RoverLimits limits = RoverLimitsFromModel(model);
  f.max_step_m = limits.max_step_m;
  f.max_slope_deg = limits.max_slope_deg;
  f.camera_height_m = model.camera.mount.p_R_m.z();
  f.camera_pitch_deg = model.camera.mount.pitch_down_deg;
  return f;
}

NavCamera NavCameraAt(const sim::TerrainModel& terrain, const sim::RoverModel& model, double x_m,
                      double y_m, double yaw_rad, double pan_rad) {
  // the rover body on the ground under its wheels, the camera on its mast
  std::vector<Eigen::Vector2d> support;
  for (int i = 0; i < sim::RoverModel::kNumWheels; ++i)
    support.push_back(model.WheelHub_R(i).head<2>());
  const Eigen::Isometry3d X_WB = sim::BodyPoseOnTerrain(terrain, x_m, y_m, yaw_rad, support);
  NavCamera cam;
  cam.X_WC = sim::CameraPoseOnBody(X_WB, model.camera.mount.p_R_m,
                                   model.camera.mount.pitch_down_deg * kDegToRad,
                                   model.camera.mount.yaw_deg * kDegToRad + pan_rad);
  cam.spec.width_px = 640;
  cam.spec.height_px = 480;
  cam.spec.horizontal_fov_rad = model.camera.horizontal_fov_deg * kDegToRad;
  // the same view as plain numbers for the oracle
  const Eigen::Vector3d p = cam.X_WC.translation();
  const Eigen::Vector3d axis = cam.X_WC.linear().col(2);  // optical axis (camera +z)
  cam.view.p_WC = p.head<2>();
  cam.view.yaw_rad = std::atan2(axis.y(), axis.x());
  cam.view.pitch_down_rad = -std::asin(std::clamp(axis.z(), -1.0, 1.0));
  cam.view.height_m = std::max(0.05, p.z() - terrain.HeightAt(p.head<2>()));
  cam.view.horizontal_fov_rad = cam.spec.horizontal_fov_rad;
  cam.view.vertical_fov_rad = 2.0 * std::atan(std::tan(0.5 * cam.spec.horizontal_fov_rad) *
                                              cam.spec.height_px / cam.spec.width_px);
  return cam;
}

nav::GridMap OracleGrid(const sim::TerrainModel& terrain) {
  nav::GridMap grid = TerrainToGridMap(terrain);
  grid.AddLayer(perception::kRockCoverLayer, 0.0f);
  auto& cover = grid.layer(perception::kRockCoverLayer);
  const double res = grid.resolution_m();
  // each rock's footprint polygon, sampled 2 × 2 per cell
  for (const sim::Rock& rock : terrain.rocks) {
    if (rock.footprint_R.size() < 3) continue;
    const double c = std::cos(rock.yaw_rad), s = std::sin(rock.yaw_rad);
    std::vector<Eigen::Vector2d> poly;
    double radius = 0.0;
    for (const auto& q : rock.footprint_R) {
      poly.emplace_back(rock.center_W.x() + c * q.x() - s * q.y(),
                        rock.center_W.y() + s * q.x() + c * q.y());
      radius = std::max(radius, q.norm());
    }
    const Eigen::Vector2d centre = rock.center_W.head<2>();
    const Eigen::Vector2i lo = grid.UnboundedCellOf(centre - Eigen::Vector2d::Constant(radius));
    const Eigen::Vector2i hi = grid.UnboundedCellOf(centre + Eigen::Vector2d::Constant(radius));
    for (int iy = std::max(0, lo.y()); iy <= std::min(grid.size_y() - 1, hi.y()); ++iy) {
      for (int ix = std::max(0, lo.x()); ix <= std::min(grid.size_x() - 1, hi.x()); ++ix) {
        int inside = 0;
        for (int sy = 0; sy < 2; ++sy)
          for (int sx = 0; sx < 2; ++sx) {
            const Eigen::Vector2d p =
                grid.origin_W() +
                Eigen::Vector2d((ix + 0.25 + 0.5 * sx) * res, (iy + 0.25 + 0.5 * sy) * res);
            // convex, counter-clockwise polygon: inside when left of every edge
            bool in = true;
            for (std::size_t k = 0; k < poly.size() && in; ++k) {
              const Eigen::Vector2d& a = poly[k];
              const Eigen::Vector2d& b = poly[(k + 1) % poly.size()];
              in = (b - a).x() * (p - a).y() - (b - a).y() * (p - a).x() >= 0.0;
            }
            inside += in;
          }
        float& v = cover[grid.Index(ix, iy)];
        v = std::min(1.0f, v + 0.25f * inside);
      }
    }
  }
  return grid;
}

perception::RgbImage ToRgbImage(const sim::CameraImage& image) {
  perception::RgbImage out;
  out.width = image.width;
  out.height = image.height;
  out.data = image.rgb;
  return out;
}

std::filesystem::path DefaultImageModelDir() { return AssetsDir() / "models" / "rtrees-v4"; }

std::unique_ptr<perception::VlmClassifier> MakeVlmClassifier(const std::string& config_path,
                                                             const sim::RoverModel& model) {
  perception::VlmConfig config =
      config_path.empty() ? perception::VlmConfig{} : perception::LoadVlmConfig(config_path);
  const perception::VlmEnvironment env = perception::ReadVlmEnvironment();
  config = perception::ApplyEnvironment(config, env);
  // relative paths: the prompt from the assets, the cache from the config file's folder
  std::filesystem::path prompt = config.prompt_file;
  if (prompt.is_relative()) prompt = AssetsDir() / prompt;
  if (!config.cache_dir.empty() && std::filesystem::path(config.cache_dir).is_relative() &&
      !config_path.empty())
    config.cache_dir =
        (std::filesystem::path(config_path).parent_path() / config.cache_dir).string();
  const perception::Prompt text =
      perception::LoadPrompt(prompt.string(), RoverFactsFromModel(model));
  std::unique_ptr<perception::HttpTransport> transport;
  if (config.cache_mode != perception::VlmCacheMode::kReplayOnly)
    transport = perception::MakeHttpTransport();
  return std::make_unique<perception::VlmClassifier>(config, text, env.api_key,
                                                     std::move(transport));
}

}  // namespace rover::tools
