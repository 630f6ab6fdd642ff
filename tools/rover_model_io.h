#pragma once
/// Loading a rover model (sim::RoverModel) from JSON through nav/io/json_archive.h: unknown keys
/// are errors, missing keys keep the defaults, and every error names the file and the field
/// ("assets/rovers/x.json: wheels.radius_m: must be in [0.02, 3], got -1").
#include <nlohmann/json.hpp>
#include <string>

#include "sim/rover_model.h"

namespace rover::tools {

/// A ROVER argument: a name ("default": assets/rovers/<name>.json) or a path to a JSON file.
/// @throws std::invalid_argument / std::runtime_error "file: field: what is wrong".
sim::RoverModel LoadRoverModel(const std::string& rover);

/// Every field of the model, defaults included (the resolved configuration of a run).
nlohmann::json RoverModelToJson(const sim::RoverModel& model);

}  // namespace rover::tools
