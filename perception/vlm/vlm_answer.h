#pragma once
/// Strict parsing of a model's answer. The message content must be the JSON object the prompt
/// asks for (one ```json … ``` fence around it is tolerated):
///   {"terrain": "flat"|"rocky"|"challenging", "rock_complexity": 0..1,
///    "slope_complexity": 0..1, "rationale": "short text"}
/// A wrong class name, a missing or mistyped field, a score outside [0, 1], a refusal or anything
/// that is not that object is a ClassifierError with the reason, never a guess.
#include <string>
#include <variant>

#include "perception/terrain_assessment.h"

namespace rover::perception {

/// Parses the content string of the assistant message. `source` goes into the assessment
/// ("vlm:<model>"). The rationale is optional (json_object servers may omit it) and is cut to
/// 400 characters.
ClassifierResult ParseAssessmentContent(const std::string& content, const std::string& source);

/// The assistant message's content out of a chat-completions response body, or the error:
/// malformed JSON, no choices, an explicit refusal (message.refusal, finish_reason
/// "content_filter") or an "error" object.
std::variant<std::string, ClassifierError> ExtractMessageContent(const std::string& body);

}  // namespace rover::perception
