#pragma once
/// Helpers for the Validate() methods of parameter structs. Each throws std::invalid_argument
/// whose message starts with the field name, states the allowed range and the value found:
///   "lookahead_m: must be in [0.1, 20], got 42"
/// A loader (tools/, through nav/io/json_archive.h) prefixes the file, so the user reads
///   "rover plan: params.json: lookahead_m: must be in [0.1, 20], got 42".
///
/// nav/validate.h is the same code in rover::nav: the layering keeps sim/ and nav/ apart.
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace rover::sim {

/// Throws unless lo <= value <= hi (and value is finite).
inline void CheckRange(const std::string& field, double value, double lo, double hi) {
  if (!(std::isfinite(value) && value >= lo && value <= hi)) {
    std::ostringstream os;
    os << field << ": must be in [" << lo << ", " << hi << "], got " << value;
    throw std::invalid_argument(os.str());
  }
}

/// Throws unless `condition`; `what` says what was expected, e.g. "min_m must be < max_m".
inline void CheckThat(bool condition, const std::string& field, const std::string& what) {
  if (!condition) throw std::invalid_argument(field + ": " + what);
}

/// Runs `nested.Validate()` and prefixes any error with "prefix.", so that nested structs name
/// their full path ("rocks.coverage: ...").
template <class T>
void ValidateNested(const std::string& prefix, const T& nested) {
  try {
    nested.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(prefix + "." + e.what());
  }
}

}  // namespace rover::sim
