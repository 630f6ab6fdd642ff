#pragma once
/// What every terrain classifier returns (geometric, vlm, image, oracle), and how a classifier
/// that could not answer says so: an error value with a reason, never a guess.
#include <string>
#include <variant>

#include "nav/terrain_class.h"

namespace rover::perception {

struct TerrainAssessment {
  nav::TerrainClass terrain{nav::TerrainClass::kFlat};
  double rock_complexity{0.0};   ///< 0 (no rocks) .. 1 (dense, large rocks)
  double slope_complexity{0.0};  ///< 0 (level) .. 1 (steep, broken relief)
  std::string rationale;         ///< short text from the model; may be empty
  std::string source;            ///< "vlm:gpt-4o", "image:rtrees-v4", "geometric", "oracle"
};

/// Why a classifier produced no assessment.
enum class ClassifierStatus {
  kTimeout,         ///< no answer within the time allowed
  kTransportError,  ///< connection refused, TLS, HTTP error after retries
  kBadAnswer,       ///< the answer was not a valid assessment (wrong class, missing field, …)
  kRefused,         ///< the model declined to answer
  kNoData,          ///< nothing to classify (empty map, blank image, pose off the map)
  kCacheMiss,       ///< replay-only cache without this request
};

struct ClassifierError {
  ClassifierStatus status{ClassifierStatus::kNoData};
  std::string reason;  ///< human-readable; never contains an API key
};

/// Either an assessment or the reason there is none.
using ClassifierResult = std::variant<TerrainAssessment, ClassifierError>;

inline bool Ok(const ClassifierResult& r) { return std::holds_alternative<TerrainAssessment>(r); }

}  // namespace rover::perception
