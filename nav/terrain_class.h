#pragma once
/// The three terrain classes of the paper (§III-B) and their names as they appear in configs,
/// reports and model answers.
#include <array>
#include <optional>
#include <string_view>
#include <utility>

namespace rover::nav {

/// Terrain traversal complexity: flat (minimal relief and rocks), rocky (scattered rocks, bumps or
/// pits, minor relief), challenging (steep slopes and hills combined with geometric hazards).
enum class TerrainClass { kFlat = 0, kRocky = 1, kChallenging = 2 };

inline constexpr std::array<std::pair<TerrainClass, const char*>, 3> kTerrainClassNames{{
    {TerrainClass::kFlat, "flat"},
    {TerrainClass::kRocky, "rocky"},
    {TerrainClass::kChallenging, "challenging"},
}};

/// Found by ADL from the JSON archive (nav/io/json_archive.h).
inline constexpr const auto& EnumNames(TerrainClass) { return kTerrainClassNames; }

inline const char* ToString(TerrainClass c) { return kTerrainClassNames[static_cast<int>(c)].second; }

/// std::nullopt for a name that is not one of "flat", "rocky", "challenging".
inline std::optional<TerrainClass> TerrainClassFromString(std::string_view name) {
  for (const auto& [value, text] : kTerrainClassNames)
    if (name == text) return value;
  return std::nullopt;
}

}  // namespace rover::nav
