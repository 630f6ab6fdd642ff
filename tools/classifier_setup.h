#pragma once
/// Wiring of the terrain classifiers to the simulation and the assets (tools/ is the only place
/// that sees both): the rover facts the VLM prompt states, the navigation camera at a pose, the
/// oracle's ground-truth grid, and the classifiers built from their files.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <string>

#include "nav/grid_map.h"
#include "perception/image/rgb_image.h"
#include "perception/oracle_classifier.h"
#include "perception/vlm/vlm_classifier.h"
#include "perception/vlm/vlm_prompt.h"
#include "sim/render/camera.h"
#include "sim/rover_model.h"
#include "sim/terrain/terrain_model.h"

namespace rover::tools {

/// The facts of the rover model that the VLM prompt states: envelope, clearance, the climbable
/// step (the perception limit), the drive slope limit (the safety monitor's) and the camera mount.
perception::RoverFacts RoverFactsFromModel(const sim::RoverModel& model);

/// The navigation camera of a rover standing at a pose (tilted with the ground under its wheels),
/// its mast head panned by pan_rad from the mount's yaw (positive to the left).
struct NavCamera {
  Eigen::Isometry3d X_WC{Eigen::Isometry3d::Identity()};  ///< sim/render/camera.h's frame
  sim::CameraSpec spec;                                   ///< 640 × 480, the mount's FOV
  perception::CameraView view;                            ///< the same for the oracle
};
NavCamera NavCameraAt(const sim::TerrainModel& terrain, const sim::RoverModel& model, double x_m,
                      double y_m, double yaw_rad, double pan_rad = 0.0);

/// The terrain as the oracle reads it: "elevation_m", "ground_class" and "rock_cover" (fraction
/// of each cell under rock footprints, sampled 2 × 2 per cell).
nav::GridMap OracleGrid(const sim::TerrainModel& terrain);

perception::RgbImage ToRgbImage(const sim::CameraImage& image);

/// assets/models/rtrees-v4: the shipped onboard model.
std::filesystem::path DefaultImageModelDir();

/// A VLM classifier from a config file ("" = defaults), the environment (ROVER_VLM_BASE_URL,
/// ROVER_VLM_MODEL, the key from ROVER_VLM_API_KEY / OPENAI_API_KEY) and the prompt file with the
/// rover's facts filled in. Without libcurl only a replay-only cache works.
/// @throws std::invalid_argument / std::runtime_error "file: field: what is wrong".
std::unique_ptr<perception::VlmClassifier> MakeVlmClassifier(const std::string& config_path,
                                                             const sim::RoverModel& model);

}  // namespace rover::tools
