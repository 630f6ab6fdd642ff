#pragma once
/// The VLM terrain classifier (the paper's §III-B): sends the camera image and the prompt to an
/// OpenAI-compatible chat-completions endpoint and parses the strict JSON answer into a
/// TerrainAssessment (source "vlm:<model>").
///
/// Transport policy: each attempt has a connect and a total timeout; 429, 5xx, timeouts and
/// refused connections are retried up to max_retries times with exponential backoff and jitter
/// (delay = min(backoff_max, backoff_initial·2^k)·U[0.5, 1]), never shorter than the server's
/// Retry-After (capped at max_retry_after_s). A 400/422 answer to a json_schema request is retried
/// at once in json_object mode, and the classifier keeps that mode from then on. Other 4xx
/// answers are not retried. Every reason text is scrubbed of the API key.
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "perception/image/rgb_image.h"
#include "perception/terrain_assessment.h"
#include "perception/vlm/http_transport.h"
#include "perception/vlm/vlm_cache.h"
#include "perception/vlm/vlm_config.h"
#include "perception/vlm/vlm_prompt.h"

namespace rover::perception {

/// What the last Classify() call did (for metrics: calls, latencies, retries).
struct VlmCallInfo {
  int attempts{0};  ///< HTTP requests sent (0 for a cache hit)
  bool cache_hit{false};
  double wall_time_s{0.0};  ///< wall time of the call, including backoff waits
  double waited_s{0.0};     ///< total time spent in backoff waits
  std::string cache_key;
};

class VlmClassifier {
 public:
  using SleepFn = std::function<void(double seconds)>;

  /// @param api_key  sent as "Authorization: Bearer …" when non-empty; never stored elsewhere.
  /// @param transport  the HTTP transport (MakeHttpTransport() in production).
  /// @param sleep  how to wait between retries (a real sleep by default; tests may record).
  /// @throws std::invalid_argument when config does not validate.
  VlmClassifier(VlmConfig config, Prompt prompt, std::string api_key,
                std::unique_ptr<HttpTransport> transport, SleepFn sleep = {});

  /// Classifies one RGB image (shrunk to fit the config's image size, JPEG-encoded).
  ClassifierResult Classify(const RgbImage& image);
  /// Classifies an already encoded JPEG (sent as is).
  ClassifierResult ClassifyJpeg(const std::vector<std::uint8_t>& jpeg);

  const VlmConfig& config() const { return config_; }
  const VlmCallInfo& last_call() const { return last_call_; }
  /// The response format the next request will use (json_object after a schema rejection).
  VlmResponseFormat current_format() const { return format_; }
  std::string source() const { return "vlm:" + config_.model; }

 private:
  ClassifierError Error(ClassifierStatus status, const std::string& reason) const;
  std::string Scrub(std::string text) const;
  ClassifierResult Ask(const std::vector<std::uint8_t>& jpeg);

  VlmConfig config_;
  Prompt prompt_;
  std::string api_key_;
  std::unique_ptr<HttpTransport> transport_;
  SleepFn sleep_;
  VlmCache cache_;
  VlmResponseFormat format_;
  std::mt19937_64 rng_;
  VlmCallInfo last_call_;
};

/// Shrinks (never enlarges) an RGB image to fit max_width × max_height, keeping its aspect, and
/// encodes it as JPEG. @throws std::invalid_argument for an invalid image.
std::vector<std::uint8_t> EncodeJpegForVlm(const RgbImage& image, int max_width, int max_height,
                                           int quality);

}  // namespace rover::perception
