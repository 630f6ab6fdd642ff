#pragma once
/// The chat-completions request body: a system message, a user message whose content parts are
/// the prompt text and the image as a data:image/jpeg;base64 URL, temperature 0, and the answer
/// constrained by a JSON schema or JSON mode.
#include <cstdint>
#include <string>
#include <vector>

#include "perception/vlm/vlm_config.h"
#include "perception/vlm/vlm_prompt.h"

namespace rover::perception {

/// The JSON schema of the answer (terrain enum, two scores in [0, 1], a short rationale).
std::string AssessmentJsonSchema();

/// The request body as JSON text. `format` is the one to use for this attempt (the classifier
/// falls back from kJsonSchema to kJsonObject).
std::string BuildChatRequestBody(const VlmConfig& config, const Prompt& prompt,
                                 const std::vector<std::uint8_t>& jpeg, VlmResponseFormat format);

/// RFC 4648 base64 with padding.
std::string Base64Encode(const std::uint8_t* data, std::size_t size);

}  // namespace rover::perception
