#pragma once
/// The VLM response cache on disk: one small JSON file per request, named by the SHA-256 of
/// (base URL, model, prompt, image bytes). It stores the model's raw message content, which is
/// parsed again on a hit, so a replay reproduces a run's answers (and its bad answers) exactly,
/// offline. It never stores the API key or any header.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "perception/vlm/vlm_config.h"
#include "perception/vlm/vlm_prompt.h"

namespace rover::perception {

/// The cache key of one request: lowercase hex SHA-256 over the length-prefixed fields.
std::string VlmCacheKey(const std::string& base_url, const std::string& model, const Prompt& prompt,
                        const std::vector<std::uint8_t>& image_bytes);

class VlmCache {
 public:
  /// @pre mode != kOff implies !dir.empty() (VlmConfig::Validate checks it).
  VlmCache(std::string dir, VlmCacheMode mode);

  VlmCacheMode mode() const { return mode_; }
  /// The stored content for `key`; std::nullopt when absent or unreadable.
  std::optional<std::string> Lookup(const std::string& key) const;
  /// Stores `content` for `key` (atomic: temp file + rename); read-write mode only.
  /// @throws std::runtime_error "dir: cannot be written".
  void Store(const std::string& key, const std::string& base_url, const std::string& model,
             const std::string& content) const;
  std::string PathOf(const std::string& key) const;

 private:
  std::string dir_;
  VlmCacheMode mode_;
};

}  // namespace rover::perception
