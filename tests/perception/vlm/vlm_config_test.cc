#include "perception/vlm/vlm_config.h"

#include <doctest/doctest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "perception/vlm/vlm_cache.h"
#include "perception/vlm/vlm_prompt.h"

namespace rover::perception {
namespace {

std::filesystem::path TempDir(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("rover_vlm_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

TEST_CASE("VLM config validation names the field and the problem") {
  VlmConfig c;
  CHECK_NOTHROW(c.Validate());
  c.base_url = "ftp://example.org/v1";
  CHECK_THROWS_WITH_AS(c.Validate(), doctest::Contains("base_url: must start with http"),
                       std::invalid_argument);
  c.base_url = "https://user:sk-secret@api.example.org/v1";
  CHECK_THROWS_WITH_AS(c.Validate(), doctest::Contains("must not carry credentials"),
                       std::invalid_argument);
  c = VlmConfig{};
  c.total_timeout_s = 0.0;
  CHECK_THROWS_WITH_AS(c.Validate(), doctest::Contains("total_timeout_s: must be in"),
                       std::invalid_argument);
  c = VlmConfig{};
  c.cache_mode = VlmCacheMode::kReplayOnly;
  CHECK_THROWS_WITH_AS(c.Validate(), doctest::Contains("cache_dir"), std::invalid_argument);
  c = VlmConfig{};
  c.max_tokens_field = "tokens";
  CHECK_THROWS_WITH_AS(c.Validate(), doctest::Contains("max_tokens_field"), std::invalid_argument);
}

TEST_CASE("A VLM config file rejects unknown keys and keeps defaults for missing ones") {
  const auto dir = TempDir("config");
  const auto good = dir / "good.json";
  std::ofstream(good) << R"({"base_url": "http://127.0.0.1:11434/v1", "model": "llava",
                           "cache_mode": "replay-only", "cache_dir": "c"})";
  const VlmConfig c = LoadVlmConfig(good.string());
  CHECK(c.model == "llava");
  CHECK(c.cache_mode == VlmCacheMode::kReplayOnly);
  CHECK(c.max_retries == VlmConfig{}.max_retries);
  const auto bad = dir / "bad.json";
  std::ofstream(bad) << R"({"base_url": "http://127.0.0.1/v1", "api_key": "sk-x"})";
  CHECK_THROWS_WITH_AS(LoadVlmConfig(bad.string()), doctest::Contains("api_key: unknown key"),
                       std::invalid_argument);
  const auto mode = dir / "mode.json";
  std::ofstream(mode) << R"({"cache_mode": "sometimes"})";
  CHECK_THROWS_WITH_AS(LoadVlmConfig(mode.string()), doctest::Contains("cache_mode"),
                       std::invalid_argument);
  std::filesystem::remove_all(dir);
}

TEST_CASE("The environment overrides base URL and model, and the key comes only from it") {
  ::setenv("ROVER_VLM_BASE_URL", "http://127.0.0.1:9/v1", 1);
  ::setenv("ROVER_VLM_MODEL", "qwen2-vl", 1);
  ::setenv("ROVER_VLM_API_KEY", "sk-rover-first", 1);
  ::setenv("OPENAI_API_KEY", "sk-openai-second", 1);
  VlmEnvironment env = ReadVlmEnvironment();
  CHECK(env.api_key == "sk-rover-first");
  const VlmConfig c = ApplyEnvironment(VlmConfig{}, env);
  CHECK(c.base_url == "http://127.0.0.1:9/v1");
  CHECK(c.model == "qwen2-vl");
  // the resolved config has no place for the key
  CHECK(VlmConfigToJson(c).find("sk-rover-first") == std::string::npos);
  ::unsetenv("ROVER_VLM_API_KEY");
  CHECK(ReadVlmEnvironment().api_key == "sk-openai-second");
  ::setenv("ROVER_VLM_BASE_URL", "not a url", 1);
  CHECK_THROWS_WITH_AS(ApplyEnvironment(VlmConfig{}, ReadVlmEnvironment()),
                       doctest::Contains("ROVER_VLM_BASE_URL"), std::invalid_argument);
  for (const char* v : {"ROVER_VLM_BASE_URL", "ROVER_VLM_MODEL", "OPENAI_API_KEY"}) ::unsetenv(v);
  CHECK(ReadVlmEnvironment().api_key.empty());
  CHECK_FALSE(ReadVlmEnvironment().base_url.has_value());
}

TEST_CASE("The shipped prompt states the rover's size and limits from the facts passed in") {
  RoverFacts facts;
  facts.name = "Testrover";
  facts.length_m = 2.9;
  facts.max_slope_deg = 25;
  const Prompt p = LoadPrompt(
      std::string(ROVER_SOURCE_DIR) + "/assets/prompts/terrain_classification.txt", facts);
  CHECK(p.system.find("Testrover") != std::string::npos);
  CHECK(p.system.find("2.90 m long") != std::string::npos);
  CHECK(p.system.find("25 degrees") != std::string::npos);
  CHECK(p.system.find("{{") == std::string::npos);
  CHECK(p.system.find("\"challenging\"") != std::string::npos);
  CHECK_FALSE(p.user.empty());
}

TEST_CASE("A prompt template with an unknown placeholder or no sections is rejected") {
  CHECK_THROWS_WITH_AS(RenderPrompt("[system]\nsize {{lenght_m}}\n[user]\nhi\n", RoverFacts{}),
                       doctest::Contains("unknown placeholder {{lenght_m}}"),
                       std::invalid_argument);
  CHECK_THROWS_WITH_AS(RenderPrompt("[system]\nonly a system prompt\n", RoverFacts{}),
                       doctest::Contains("[user]"), std::invalid_argument);
  const Prompt p = RenderPrompt("# comment\n[system]\n{{length_m}} m\n[user]\nlook\n", {});
  CHECK(p.system == "3.30 m");
  CHECK(p.user == "look");
}

TEST_CASE("The cache key changes with base URL, model, prompt and image, and with nothing else") {
  const Prompt prompt{"sys", "user"};
  const std::vector<std::uint8_t> image{1, 2, 3, 4};
  const std::string key = VlmCacheKey("http://a/v1", "m", prompt, image);
  CHECK(key.size() == 64);
  CHECK(key == VlmCacheKey("http://a/v1", "m", prompt, image));
  CHECK(key != VlmCacheKey("http://b/v1", "m", prompt, image));
  CHECK(key != VlmCacheKey("http://a/v1", "m2", prompt, image));
  CHECK(key != VlmCacheKey("http://a/v1", "m", Prompt{"sys2", "user"}, image));
  CHECK(key != VlmCacheKey("http://a/v1", "m", Prompt{"sys", "user2"}, image));
  CHECK(key != VlmCacheKey("http://a/v1", "m", prompt, {1, 2, 3, 5}));
  // fields are length-prefixed: moving a character across a boundary changes the key
  CHECK(VlmCacheKey("ab", "c", prompt, image) != VlmCacheKey("a", "bc", prompt, image));
}

TEST_CASE("A cache stores content atomically and replays it; off and replay-only never write") {
  const auto dir = TempDir("cache");
  VlmCache rw(dir.string(), VlmCacheMode::kReadWrite);
  CHECK_FALSE(rw.Lookup("k1").has_value());
  rw.Store("k1", "http://127.0.0.1/v1", "m", "{\"terrain\":\"flat\"}");
  REQUIRE(rw.Lookup("k1").has_value());
  CHECK(*rw.Lookup("k1") == "{\"terrain\":\"flat\"}");
  VlmCache replay(dir.string(), VlmCacheMode::kReplayOnly);
  CHECK(replay.Lookup("k1").has_value());
  replay.Store("k2", "u", "m", "x");
  CHECK_FALSE(std::filesystem::exists(replay.PathOf("k2")));
  VlmCache off(dir.string(), VlmCacheMode::kOff);
  CHECK_FALSE(off.Lookup("k1").has_value());
  // a damaged entry reads as a miss, not as an answer
  std::ofstream(rw.PathOf("k3")) << "{truncated";
  CHECK_FALSE(rw.Lookup("k3").has_value());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace rover::perception
