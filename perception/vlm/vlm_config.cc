#include "perception/vlm/vlm_config.h"

#include <cstdlib>
#include <stdexcept>

#include "nav/io/json_archive.h"
#include "nav/validate.h"

namespace rover::perception {

namespace {

std::optional<std::string> GetEnv(const char* name) {
  const char* value = std::getenv(name);
  if (value == nullptr || *value == '\0') return std::nullopt;
  return std::string(value);
}

}  // namespace

void VlmConfig::Validate() const {
  using nav::CheckRange;
  using nav::CheckThat;
  // the URL: http(s) only, no credentials in it (the key has its own channel)
  const bool http = base_url.rfind("http://", 0) == 0;
  const bool https = base_url.rfind("https://", 0) == 0;
  CheckThat(http || https, "base_url",
            "must start with http:// or https://, got \"" + base_url.substr(0, 64) + "\"");
  const std::size_t host_start = base_url.find("://") + 3;
  const std::size_t host_end = base_url.find('/', host_start);
  const std::string authority = base_url.substr(host_start, host_end - host_start);
  CheckThat(!authority.empty(), "base_url", "has no host");
  CheckThat(authority.find('@') == std::string::npos, "base_url",
            "must not carry credentials (put the key in ROVER_VLM_API_KEY)");
  CheckThat(base_url.find_first_of(" \t\r\n") == std::string::npos, "base_url",
            "must not contain white space");
  CheckThat(!model.empty(), "model", "must not be empty");
  CheckThat(!prompt_file.empty(), "prompt_file", "must not be empty");
  CheckRange("connect_timeout_s", connect_timeout_s, 0.05, 120.0);
  CheckRange("total_timeout_s", total_timeout_s, 0.1, 600.0);
  CheckRange("max_retries", max_retries, 0, 10);
  CheckRange("backoff_initial_s", backoff_initial_s, 0.0, 60.0);
  CheckRange("backoff_max_s", backoff_max_s, 0.0, 600.0);
  CheckRange("max_retry_after_s", max_retry_after_s, 0.0, 3600.0);
  CheckRange("max_response_bytes", static_cast<double>(max_response_bytes), 1024.0,
             64.0 * 1024.0 * 1024.0);
  CheckRange("max_tokens", max_tokens, 16, 8192);
  CheckThat(max_tokens_field.empty() || max_tokens_field == "max_tokens" ||
                max_tokens_field == "max_completion_tokens",
            "max_tokens_field",
            "must be \"max_tokens\", \"max_completion_tokens\" or \"\", got \"" + max_tokens_field +
                "\"");
  CheckRange("image_max_width", image_max_width, 64, 4096);
  CheckRange("image_max_height", image_max_height, 64, 4096);
  CheckRange("jpeg_quality", jpeg_quality, 10, 100);
  CheckThat(image_detail.empty() || image_detail == "low" || image_detail == "high" ||
                image_detail == "auto",
            "image_detail",
            "must be \"low\", \"high\", \"auto\" or \"\", got \"" + image_detail + "\"");
  CheckThat(cache_mode == VlmCacheMode::kOff || !cache_dir.empty(), "cache_dir",
            "must be set when cache_mode is not off");
}

VlmEnvironment ReadVlmEnvironment() {
  VlmEnvironment env;
  env.base_url = GetEnv("ROVER_VLM_BASE_URL");
  env.model = GetEnv("ROVER_VLM_MODEL");
  if (auto key = GetEnv("ROVER_VLM_API_KEY")) {
    env.api_key = *key;
  } else if (auto openai = GetEnv("OPENAI_API_KEY")) {
    env.api_key = *openai;
  }
  return env;
}

VlmConfig ApplyEnvironment(VlmConfig config, const VlmEnvironment& env) {
  if (env.base_url) config.base_url = *env.base_url;
  if (env.model) config.model = *env.model;
  try {
    config.Validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("environment (ROVER_VLM_BASE_URL/ROVER_VLM_MODEL): ") +
                                e.what());
  }
  return config;
}

VlmConfig LoadVlmConfig(const std::string& path) { return nav::io::LoadJsonFile<VlmConfig>(path); }

std::string VlmConfigToJson(const VlmConfig& config) { return nav::io::ToJson(config).dump(2); }

}  // namespace rover::perception
