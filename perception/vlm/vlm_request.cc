#include "perception/vlm/vlm_request.h"

#include <nlohmann/json.hpp>

namespace rover::perception {

namespace {
using nlohmann::json;

json SchemaObject() {
  return json{
      {"type", "object"},
      {"properties",
       {{"terrain", {{"type", "string"}, {"enum", {"flat", "rocky", "challenging"}}}},
        {"rock_complexity", {{"type", "number"}, {"minimum", 0}, {"maximum", 1}}},
        {"slope_complexity", {{"type", "number"}, {"minimum", 0}, {"maximum", 1}}},
        {"rationale", {{"type", "string"}}}}},
      {"required", {"terrain", "rock_complexity", "slope_complexity", "rationale"}},
      {"additionalProperties", false},
  };
}
}  // namespace

std::string AssessmentJsonSchema() { return SchemaObject().dump(); }

std::string Base64Encode(const std::uint8_t* data, std::size_t size) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const std::uint32_t v = (data[i] << 16) | (data[i + 1] << 8) | data[i + 2];
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i + 1 == size) {
    const std::uint32_t v = data[i] << 16;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == size) {
    const std::uint32_t v = (data[i] << 16) | (data[i + 1] << 8);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

std::string BuildChatRequestBody(const VlmConfig& config, const Prompt& prompt,
                                 const std::vector<std::uint8_t>& jpeg, VlmResponseFormat format) {
  json image_url = {{"url", "data:image/jpeg;base64," + Base64Encode(jpeg.data(), jpeg.size())}};
  if (!config.image_detail.empty()) image_url["detail"] = config.image_detail;
  json body = {
      {"model", config.model},
      {"temperature", 0},
      {"messages",
       {{{"role", "system"}, {"content", prompt.system}},
        {{"role", "user"},
         {"content",
          {{{"type", "text"}, {"text", prompt.user}},
           {{"type", "image_url"}, {"image_url", image_url}}}}}}},
  };
  if (!config.max_tokens_field.empty()) body[config.max_tokens_field] = config.max_tokens;
  switch (format) {
    case VlmResponseFormat::kJsonSchema:
      body["response_format"] = {
          {"type", "json_schema"},
          {"json_schema",
           {{"name", "terrain_assessment"}, {"strict", true}, {"schema", SchemaObject()}}}};
      break;
    case VlmResponseFormat::kJsonObject:
      body["response_format"] = {{"type", "json_object"}};
      break;
    case VlmResponseFormat::kNone:
      break;
  }
  return body.dump();
}

}  // namespace rover::perception
