#pragma once
/// `rover terrain <sub>`: the subcommands, dispatched by tools/cmd_terrain.cc.
#include <string>
#include <vector>

namespace rover::tools {

int RunTerrainBuild(const std::vector<std::string>& args);    // tools/cmd_terrain.cc
int RunTerrainPreview(const std::vector<std::string>& args);  // tools/terrain_preview.cc
int RunTerrainStats(const std::vector<std::string>& args);    // tools/terrain_stats_cmd.cc
int RunTerrainImport(const std::vector<std::string>& args);   // tools/terrain_import.cc

}  // namespace rover::tools
