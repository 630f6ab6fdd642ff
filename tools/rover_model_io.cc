#include "tools/rover_model_io.h"

#include <filesystem>

#include "nav/io/json_archive.h"
#include "tools/scene_loader.h"

namespace rover::tools {

sim::RoverModel LoadRoverModel(const std::string& rover) {
  std::filesystem::path path(rover);
  const bool is_name = rover.find('/') == std::string::npos && path.extension() != ".json";
  if (is_name) path = AssetsDir() / "rovers" / (rover + ".json");
  return nav::io::LoadJsonFile<sim::RoverModel>(path.string());
}

nlohmann::json RoverModelToJson(const sim::RoverModel& model) { return nav::io::ToJson(model); }

}  // namespace rover::tools
