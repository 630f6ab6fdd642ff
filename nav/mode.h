#pragma once
/// The three navigation modes of the paper (§III-C/D/E), ordered from least to most cautious, and
/// the class → mode mapping the mode manager uses.
#include <array>
#include <optional>
#include <string_view>
#include <utility>

#include "nav/terrain_class.h"

namespace rover::nav {

/// Navigation modes, ordered by caution: a larger value is a safer mode (and, in the map server,
/// a higher priority for map data).
enum class Mode { kEfficient = 0, kSafe = 1, kConservative = 2 };

inline constexpr std::array<std::pair<Mode, const char*>, 3> kModeNames{{
    {Mode::kEfficient, "efficient"},
    {Mode::kSafe, "safe"},
    {Mode::kConservative, "conservative"},
}};

/// Found by ADL from the JSON archive (nav/io/json_archive.h).
inline constexpr const auto& EnumNames(Mode) { return kModeNames; }
inline const char* ToString(Mode m) { return kModeNames[static_cast<int>(m)].second; }

/// std::nullopt for a name that is not "efficient", "safe" or "conservative".
inline std::optional<Mode> ModeFromString(std::string_view name) {
  for (const auto& [value, text] : kModeNames)
    if (name == text) return value;
  return std::nullopt;
}

/// flat → efficient, rocky → safe, challenging → conservative.
inline Mode ModeForClass(TerrainClass c) {
  switch (c) {
    case TerrainClass::kFlat:
      return Mode::kEfficient;
    case TerrainClass::kRocky:
      return Mode::kSafe;
    case TerrainClass::kChallenging:
      return Mode::kConservative;
  }
  return Mode::kConservative;
}

/// The next safer mode; std::nullopt for the conservative mode (there is none).
inline std::optional<Mode> SaferMode(Mode m) {
  if (m == Mode::kConservative) return std::nullopt;
  return static_cast<Mode>(static_cast<int>(m) + 1);
}

inline bool IsSaferThan(Mode a, Mode b) { return static_cast<int>(a) > static_cast<int>(b); }

}  // namespace rover::nav
