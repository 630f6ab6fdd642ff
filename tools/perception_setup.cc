#include "tools/perception_setup.h"

#include <algorithm>
#include <numbers>

#include "nav/io/json_archive.h"
#include "sim/depth_camera.h"
#include "sim/lidar.h"
#include "tools/scene_loader.h"

namespace rover::tools {

perception::RoverLimits RoverLimitsFromModel(const sim::RoverModel& model) {
  perception::RoverLimits limits;
  limits.max_slope_deg = std::min(model.safety.max_roll_deg, model.safety.max_pitch_deg);
  limits.max_step_m = kStepDetectionFraction * model.suspension.max_step_m;
  limits.max_depth_m = model.wheels.radius_m;
  limits.footprint_length_m = model.chassis.overall_length_m;
  limits.footprint_width_m = model.chassis.overall_width_m;
  limits.Validate();
  return limits;
}

perception::ObstacleMapParams ObstacleMapParamsFromModel(
    const sim::RoverModel& model, const perception::ObstacleMapParams& base) {
  perception::ObstacleMapParams params = base;
  params.hazard_height_m = kStepDetectionFraction * model.suspension.max_step_m;
  params.hazard_depth_m = model.wheels.radius_m;
  params.body_clearance_m = model.chassis.ground_clearance_m;
  params.Validate();
  return params;
}

std::vector<Eigen::Vector3f> HitPoints(const sim::PointCloud& cloud) {
  std::vector<Eigen::Vector3f> points;
  points.reserve(cloud.points_L.size());
  for (std::size_t i = 0; i < cloud.points_L.size(); ++i)
    if (i < cloud.hit.size() && cloud.hit[i]) points.push_back(cloud.points_L[i]);
  return points;
}

std::vector<SensorCloud> ScanAtPose(const sim::World& world, const sim::RoverModel& model,
                                    const Eigen::Isometry3d& X_WR, RangeSensor sensor, int turns,
                                    int scans, std::mt19937_64& rng) {
  std::vector<SensorCloud> clouds;
  for (int k = 0; k < turns; ++k) {
    // turning in place: the same position, the heading advanced about the world's z axis
    Eigen::Isometry3d X_WRk = X_WR;
    X_WRk.linear() =
        Eigen::AngleAxisd(2.0 * std::numbers::pi * k / turns, Eigen::Vector3d::UnitZ()) *
        X_WR.linear();
    for (int s = 0; s < scans; ++s) {
      const sim::PointCloud cloud =
          sensor == RangeSensor::kLidar
              ? sim::ScanLidar(world, model.lidar, X_WRk, 0.0, rng, world.params().ray_threads)
              : sim::RenderDepth(world, model.depth_camera, X_WRk, 0.0, rng,
                                 world.params().ray_threads)
                    .cloud;
      clouds.push_back({HitPoints(cloud), cloud.X_WL, static_cast<int>(cloud.points_L.size())});
    }
  }
  return clouds;
}

std::vector<Eigen::Isometry3d> ApproachPoses(const sim::TerrainModel& terrain,
                                             const Eigen::Isometry3d& X_WR, double distance_m,
                                             double step_m) {
  std::vector<Eigen::Isometry3d> poses;
  const Eigen::Vector3d p = X_WR.translation();
  Eigen::Vector3d heading = X_WR.linear().col(0);
  heading.z() = 0.0;
  if (heading.norm() < 1e-9 || step_m <= 0.0) return {X_WR};
  heading.normalize();
  const double clearance = p.z() - terrain.HeightAt(p.head<2>());
  const int n = static_cast<int>(std::floor(distance_m / step_m + 1e-9));
  for (int k = n; k >= 0; --k) {
    Eigen::Isometry3d X = X_WR;
    const Eigen::Vector2d xy = p.head<2>() - k * step_m * heading.head<2>();
    X.translation() = Eigen::Vector3d(xy.x(), xy.y(), terrain.HeightAt(xy) + clearance);
    poses.push_back(X);
  }
  return poses;
}

perception::GeometricClassifierParams LoadGeometricClassifierParams(const std::string& path) {
  const std::string file =
      path.empty() ? (AssetsDir() / "perception" / "geometric_classifier.json").string() : path;
  return nav::io::LoadJsonFile<perception::GeometricClassifierParams>(file);
}

}  // namespace rover::tools
