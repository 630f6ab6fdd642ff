#include "perception/vlm/vlm_answer.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <nlohmann/json.hpp>

namespace rover::perception {

namespace {

using nlohmann::json;

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

std::string Snippet(const std::string& s, std::size_t n = 120) {
  std::string out = s.substr(0, n);
  for (char& c : out)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  return s.size() > n ? out + "…" : out;
}

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// phrases with which chat models decline; only consulted when the content is not JSON
bool LooksLikeRefusal(const std::string& text) {
  const std::string t = Lower(text);
  for (const char* phrase :
       {"i'm sorry", "i am sorry", "i cannot", "i can't", "i can’t", "i am unable", "i'm unable",
        "unable to assist", "cannot assist", "can't help", "cannot help"}) {
    if (t.find(phrase) != std::string::npos) return true;
  }
  return false;
}

ClassifierError Bad(const std::string& reason) {
  return ClassifierError{ClassifierStatus::kBadAnswer, reason};
}

// removes one ```json … ``` (or ``` … ```) fence around the whole content
std::variant<std::string, ClassifierError> Unfence(const std::string& content) {
  std::string t = Trim(content);
  if (t.rfind("```", 0) != 0) return t;
  const std::size_t newline = t.find('\n');
  if (newline == std::string::npos) return Bad("unterminated ``` fence: " + Snippet(t));
  const std::string tag = Lower(Trim(t.substr(3, newline - 3)));
  if (!tag.empty() && tag != "json")
    return Bad("content fenced as \"" + Snippet(tag, 20) + "\", expected ```json");
  if (t.size() < newline + 4 || t.compare(t.size() - 3, 3, "```") != 0)
    return Bad("unterminated ``` fence: " + Snippet(t));
  return Trim(t.substr(newline + 1, t.size() - 3 - newline - 1));
}

// a number field in [0, 1]
std::variant<double, ClassifierError> Score(const json& object, const char* name) {
  const auto it = object.find(name);
  if (it == object.end()) return Bad(std::string("missing field \"") + name + "\"");
  if (!it->is_number())
    return Bad(std::string("field \"") + name + "\" must be a number, got " + it->type_name());
  const double v = it->get<double>();
  if (!std::isfinite(v) || v < 0.0 || v > 1.0)
    return Bad(std::string("field \"") + name + "\" must be in [0, 1], got " + it->dump());
  return v;
}

}  // namespace

ClassifierResult ParseAssessmentContent(const std::string& content, const std::string& source) {
  auto unfenced = Unfence(content);
  if (auto* e = std::get_if<ClassifierError>(&unfenced)) return *e;
  const std::string& text = std::get<std::string>(unfenced);
  if (text.empty()) return Bad("empty answer");
  // the content must be one JSON object
  json object;
  try {
    object = json::parse(text);
  } catch (const json::parse_error&) {
    if (LooksLikeRefusal(text))
      return ClassifierError{ClassifierStatus::kRefused, "model declined: " + Snippet(text)};
    return Bad("answer is not JSON: " + Snippet(text));
  }
  if (!object.is_object()) return Bad("answer is JSON but not an object: " + Snippet(text));
  // terrain: exactly one of the three class names
  TerrainAssessment a;
  a.source = source;
  const auto terrain = object.find("terrain");
  if (terrain == object.end()) return Bad("missing field \"terrain\"");
  if (!terrain->is_string())
    return Bad("field \"terrain\" must be a string, got " + terrain->dump());
  const auto cls = nav::TerrainClassFromString(terrain->get<std::string>());
  if (!cls)
    return Bad("field \"terrain\" must be \"flat\", \"rocky\" or \"challenging\", got " +
               Snippet(terrain->dump(), 40));
  a.terrain = *cls;
  // the two complexity scores
  auto rock = Score(object, "rock_complexity");
  if (auto* e = std::get_if<ClassifierError>(&rock)) return *e;
  auto slope = Score(object, "slope_complexity");
  if (auto* e = std::get_if<ClassifierError>(&slope)) return *e;
  a.rock_complexity = std::get<double>(rock);
  a.slope_complexity = std::get<double>(slope);
  // the rationale is optional but must be text when present
  if (const auto r = object.find("rationale"); r != object.end() && !r->is_null()) {
    if (!r->is_string())
      return Bad(std::string("field \"rationale\" must be a string, got ") + r->type_name());
    a.rationale = r->get<std::string>().substr(0, 400);
  }
  return a;
}

std::variant<std::string, ClassifierError> ExtractMessageContent(const std::string& body) {
  json response;
  try {
    response = json::parse(body);
  } catch (const json::parse_error&) {
    return Bad("response body is not JSON: " + Snippet(body));
  }
  if (!response.is_object()) return Bad("response body is not a JSON object");
  if (const auto err = response.find("error"); err != response.end() && !err->is_null()) {
    const std::string message =
        err->is_object() && err->contains("message") && (*err)["message"].is_string()
            ? (*err)["message"].get<std::string>()
            : err->dump();
    return ClassifierError{ClassifierStatus::kTransportError, "server error: " + Snippet(message)};
  }
  const auto choices = response.find("choices");
  if (choices == response.end() || !choices->is_array() || choices->empty())
    return Bad("response has no choices");
  const json& choice = (*choices)[0];
  if (!choice.is_object() || !choice.contains("message") || !choice["message"].is_object())
    return Bad("first choice has no message");
  const json& message = choice["message"];
  // an explicit refusal (OpenAI structured outputs) or a content filter stop
  if (const auto refusal = message.find("refusal");
      refusal != message.end() && refusal->is_string() && !refusal->get<std::string>().empty())
    return ClassifierError{ClassifierStatus::kRefused,
                           "model declined: " + Snippet(refusal->get<std::string>())};
  if (choice.contains("finish_reason") && choice["finish_reason"] == "content_filter")
    return ClassifierError{ClassifierStatus::kRefused, "answer stopped by the content filter"};
  const auto content = message.find("content");
  if (content == message.end() || content->is_null()) return Bad("message has no content");
  if (content->is_string()) return content->get<std::string>();
  // some servers return the content as a list of parts
  if (content->is_array()) {
    std::string text;
    for (const auto& part : *content)
      if (part.is_object() && part.value("type", "") == "text" && part.contains("text") &&
          part["text"].is_string())
        text += part["text"].get<std::string>();
    if (!text.empty()) return text;
  }
  return Bad("message content is neither text nor text parts");
}

}  // namespace rover::perception
