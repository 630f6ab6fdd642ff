#include "perception/vlm/vlm_cache.h"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "perception/vlm/sha256.h"

namespace rover::perception {

namespace {

// each field is length-prefixed so that ("ab", "c") and ("a", "bc") hash differently
void Field(Sha256* h, std::string_view text) {
  const std::string len = std::to_string(text.size()) + ":";
  h->Update(len);
  h->Update(text);
}

}  // namespace

std::string VlmCacheKey(const std::string& base_url, const std::string& model, const Prompt& prompt,
                        const std::vector<std::uint8_t>& image_bytes) {
  Sha256 h;
  Field(&h, "rovernav-vlm-cache-v1");
  Field(&h, base_url);
  Field(&h, model);
  Field(&h, prompt.system);
  Field(&h, prompt.user);
  Field(&h,
        std::string_view(reinterpret_cast<const char*>(image_bytes.data()), image_bytes.size()));
  return h.FinishHex();
}

VlmCache::VlmCache(std::string dir, VlmCacheMode mode) : dir_(std::move(dir)), mode_(mode) {}

std::string VlmCache::PathOf(const std::string& key) const {
  return (std::filesystem::path(dir_) / (key + ".json")).string();
}

std::optional<std::string> VlmCache::Lookup(const std::string& key) const {
  if (mode_ == VlmCacheMode::kOff) return std::nullopt;
  std::ifstream in(PathOf(key), std::ios::binary);
  if (!in) return std::nullopt;
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    const auto entry = nlohmann::json::parse(ss.str());
    if (!entry.is_object() || entry.value("key", "") != key || !entry.contains("content") ||
        !entry["content"].is_string())
      return std::nullopt;
    return entry["content"].get<std::string>();
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

void VlmCache::Store(const std::string& key, const std::string& base_url, const std::string& model,
                     const std::string& content) const {
  if (mode_ != VlmCacheMode::kReadWrite) return;
  // what a person needs to know where an answer came from; never a header or key
  const nlohmann::json entry = {
      {"key", key}, {"base_url", base_url}, {"model", model}, {"content", content}};
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  const std::string path = PathOf(key);
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(dir_ + ": cannot be written (VLM cache)");
    out << entry.dump(2) << "\n";
    if (!out) throw std::runtime_error(dir_ + ": cannot be written (VLM cache)");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw std::runtime_error(dir_ + ": cannot be written (VLM cache)");
  }
}

}  // namespace rover::perception
