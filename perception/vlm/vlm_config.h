#pragma once
/// Configuration of the VLM terrain classifier (the paper's §III-B): which OpenAI-compatible
/// endpoint to ask, how patiently, and what image to send. The API key is deliberately NOT a
/// field: it comes only from the environment (ROVER_VLM_API_KEY, else OPENAI_API_KEY), so a
/// resolved config written beside a run can never leak it.
///
/// The same config works unchanged against OpenAI's API, vLLM, llama.cpp's server and Ollama's
/// /v1 endpoint: they all speak POST {base_url}/chat/completions.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>

namespace rover::perception {

/// Response cache: off, read-write (hits answer, misses ask and store), replay-only (hits
/// answer, a miss is a ClassifierStatus::kCacheMiss error and nothing goes to the network).
enum class VlmCacheMode { kOff, kReadWrite, kReplayOnly };
inline constexpr std::array<std::pair<VlmCacheMode, const char*>, 3> kVlmCacheModeNames{{
    {VlmCacheMode::kOff, "off"},
    {VlmCacheMode::kReadWrite, "read-write"},
    {VlmCacheMode::kReplayOnly, "replay-only"},
}};
inline constexpr const auto& EnumNames(VlmCacheMode) { return kVlmCacheModeNames; }

/// How the request constrains the answer: a JSON schema (OpenAI structured outputs, vLLM,
/// llama.cpp, recent Ollama), falling back to plain JSON mode when the server rejects the schema;
/// JSON mode only; or no response_format at all (the prompt alone asks for JSON).
enum class VlmResponseFormat { kJsonSchema, kJsonObject, kNone };
inline constexpr std::array<std::pair<VlmResponseFormat, const char*>, 3> kVlmResponseFormatNames{{
    {VlmResponseFormat::kJsonSchema, "json_schema"},
    {VlmResponseFormat::kJsonObject, "json_object"},
    {VlmResponseFormat::kNone, "none"},
}};
inline constexpr const auto& EnumNames(VlmResponseFormat) { return kVlmResponseFormatNames; }

struct VlmConfig {
  std::string base_url{
      "https://api.openai.com/v1"};  ///< http(s)://host[:port]/path, no trailing /chat/completions
  std::string model{"gpt-4o"};       ///< model name as the server knows it
  std::string prompt_file{
      "prompts/terrain_classification.txt"};  ///< relative paths: from the assets dir
  double connect_timeout_s{5.0};              ///< TCP + TLS connect, 0.05..120 s
  double total_timeout_s{60.0};    ///< one whole attempt (connect, send, answer), 0.1..600 s
  int max_retries{3};              ///< retries after the first attempt, 0..10
  double backoff_initial_s{1.0};   ///< first retry delay before jitter, 0..60 s
  double backoff_max_s{20.0};      ///< cap of the exponential delay, 0..600 s
  double max_retry_after_s{60.0};  ///< longest Retry-After honoured, 0..3600 s
  std::int64_t max_response_bytes{1 << 20};  ///< larger answers are an error, 1 KiB..64 MiB
  int max_tokens{400};                       ///< answer length limit sent to the server, 16..8192
  std::string max_tokens_field{
      "max_tokens"};          ///< "max_tokens", "max_completion_tokens" or "" (omit)
  int image_max_width{640};   ///< the image is shrunk (never enlarged) to fit, 64..4096 px
  int image_max_height{480};  ///< 64..4096 px
  int jpeg_quality{85};       ///< 10..100
  std::string image_detail;   ///< OpenAI's image_url.detail ("low", "high", "auto"); "" = omit
  VlmResponseFormat response_format{VlmResponseFormat::kJsonSchema};
  VlmCacheMode cache_mode{VlmCacheMode::kOff};
  std::string cache_dir;         ///< required unless cache_mode is off
  std::uint64_t jitter_seed{1};  ///< seeds the backoff jitter (runs stay reproducible)

  template <class A>
  void Serialize(A* a) {
    a->Visit("base_url", &base_url);
    a->Visit("model", &model);
    a->Visit("prompt_file", &prompt_file);
    a->Visit("connect_timeout_s", &connect_timeout_s);
    a->Visit("total_timeout_s", &total_timeout_s);
    a->Visit("max_retries", &max_retries);
    a->Visit("backoff_initial_s", &backoff_initial_s);
    a->Visit("backoff_max_s", &backoff_max_s);
    a->Visit("max_retry_after_s", &max_retry_after_s);
    a->Visit("max_response_bytes", &max_response_bytes);
    a->Visit("max_tokens", &max_tokens);
    a->Visit("max_tokens_field", &max_tokens_field);
    a->Visit("image_max_width", &image_max_width);
    a->Visit("image_max_height", &image_max_height);
    a->Visit("jpeg_quality", &jpeg_quality);
    a->Visit("image_detail", &image_detail);
    a->Visit("response_format", &response_format);
    a->Visit("cache_mode", &cache_mode);
    a->Visit("cache_dir", &cache_dir);
    a->Visit("jitter_seed", &jitter_seed);
  }
  /// @throws std::invalid_argument "field: must be …, got …" (also for a base_url that carries
  /// credentials, a scheme other than http/https, or a cache mode without cache_dir).
  void Validate() const;
};

/// What the process environment says about the VLM (read once, at the edge).
struct VlmEnvironment {
  std::optional<std::string> base_url;  ///< ROVER_VLM_BASE_URL
  std::optional<std::string> model;     ///< ROVER_VLM_MODEL
  std::string api_key;                  ///< ROVER_VLM_API_KEY, else OPENAI_API_KEY; may be empty
};

/// Reads ROVER_VLM_BASE_URL, ROVER_VLM_MODEL, ROVER_VLM_API_KEY and OPENAI_API_KEY (empty
/// variables count as unset).
VlmEnvironment ReadVlmEnvironment();

/// `config` with the environment's base URL and model (when set) in place of its own.
/// @throws std::invalid_argument when the result does not validate.
VlmConfig ApplyEnvironment(VlmConfig config, const VlmEnvironment& env);

/// Loads a config from JSON (unknown keys are errors, missing keys keep the defaults).
/// @throws std::runtime_error / std::invalid_argument "path: field: what is wrong".
VlmConfig LoadVlmConfig(const std::string& path);

/// The config as JSON text, every field written out (never contains a key: there is no field).
std::string VlmConfigToJson(const VlmConfig& config);

}  // namespace rover::perception
