#pragma once
/// The classification prompt: a template file in assets/prompts/ with the rover's size and
/// limits filled in, so that re-targeting to another vehicle or mission is a prompt edit, not a
/// re-tune (the paper's point in §III-B).
///
/// Template format: a line "[system]" starts the system prompt, a line "[user]" starts the text
/// of the user message (the image follows it); lines starting with "#" before "[system]" are
/// comments. Placeholders {{name}} take the RoverFacts fields below; an unknown placeholder is
/// an error (so a typo never reaches the model as literal braces).
#include <string>

namespace rover::perception {

/// The facts about the vehicle the prompt states. perception/ cannot see sim's rover model; the
/// tools layer fills this from it.
struct RoverFacts {
  std::string name{"rover"};
  double length_m{3.3};  ///< overall length (the paper's rover: 3.3 × 3.2 × 1.85 m)
  double width_m{3.2};
  double height_m{1.85};
  double ground_clearance_m{0.45};  ///< belly height above level ground
  double max_step_m{0.3};           ///< tallest rock / step it may drive over
  double max_slope_deg{20.0};       ///< steepest slope it may drive on
  double camera_height_m{1.85};     ///< camera above the ground
  double camera_pitch_deg{20.0};    ///< camera looks down by this much

  /// @throws std::invalid_argument naming the field (sizes in (0, 50] m, slope in (0, 90) deg).
  void Validate() const;
};

struct Prompt {
  std::string system;  ///< the system message
  std::string user;    ///< the text part of the user message
};

/// Fills a template. @throws std::invalid_argument "prompt: …" for a missing section or an
/// unknown placeholder.
Prompt RenderPrompt(const std::string& template_text, const RoverFacts& facts);

/// Reads and fills a template file. @throws std::runtime_error "path: cannot be read" and
/// std::invalid_argument "path: prompt: …".
Prompt LoadPrompt(const std::string& path, const RoverFacts& facts);

}  // namespace rover::perception
