#include "perception/vlm/vlm_prompt.h"

#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "nav/validate.h"

namespace rover::perception {

namespace {

std::string Fixed(double value, int decimals) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", decimals, value);
  return buf;
}

std::string Trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

}  // namespace

void RoverFacts::Validate() const {
  nav::CheckThat(!name.empty(), "name", "must not be empty");
  nav::CheckRange("length_m", length_m, 0.01, 50.0);
  nav::CheckRange("width_m", width_m, 0.01, 50.0);
  nav::CheckRange("height_m", height_m, 0.01, 50.0);
  nav::CheckRange("ground_clearance_m", ground_clearance_m, 0.0, 50.0);
  nav::CheckRange("max_step_m", max_step_m, 0.0, 50.0);
  nav::CheckRange("max_slope_deg", max_slope_deg, 0.1, 89.9);
  nav::CheckRange("camera_height_m", camera_height_m, 0.01, 50.0);
  nav::CheckRange("camera_pitch_deg", camera_pitch_deg, -89.9, 89.9);
}

Prompt RenderPrompt(const std::string& template_text, const RoverFacts& facts) {
  facts.Validate();
  const std::map<std::string, std::string> values = {
      {"rover_name", facts.name},
      {"length_m", Fixed(facts.length_m, 2)},
      {"width_m", Fixed(facts.width_m, 2)},
      {"height_m", Fixed(facts.height_m, 2)},
      {"ground_clearance_m", Fixed(facts.ground_clearance_m, 2)},
      {"max_step_m", Fixed(facts.max_step_m, 2)},
      {"max_slope_deg", Fixed(facts.max_slope_deg, 0)},
      {"camera_height_m", Fixed(facts.camera_height_m, 2)},
      {"camera_pitch_deg", Fixed(facts.camera_pitch_deg, 0)},
  };
  // substitute {{name}} placeholders; an unknown one is an error
  std::string filled;
  std::size_t pos = 0;
  while (true) {
    const std::size_t open = template_text.find("{{", pos);
    if (open == std::string::npos) {
      filled += template_text.substr(pos);
      break;
    }
    const std::size_t close = template_text.find("}}", open);
    if (close == std::string::npos)
      throw std::invalid_argument("prompt: unterminated placeholder at offset " +
                                  std::to_string(open));
    const std::string key = Trim(template_text.substr(open + 2, close - open - 2));
    const auto it = values.find(key);
    if (it == values.end()) {
      std::string allowed;
      for (const auto& [k, v] : values) allowed += (allowed.empty() ? "" : ", ") + k;
      throw std::invalid_argument("prompt: unknown placeholder {{" + key +
                                  "}} (allowed: " + allowed + ")");
    }
    filled += template_text.substr(pos, open - pos) + it->second;
    pos = close + 2;
  }
  // split into the [system] and [user] sections
  std::istringstream in(filled);
  std::string line;
  std::string* section = nullptr;
  Prompt prompt;
  bool seen_system = false;
  bool seen_user = false;
  while (std::getline(in, line)) {
    const std::string t = Trim(line);
    if (t == "[system]") {
      section = &prompt.system;
      seen_system = true;
      continue;
    }
    if (t == "[user]") {
      section = &prompt.user;
      seen_user = true;
      continue;
    }
    if (section == nullptr) {
      if (t.empty() || t[0] == '#') continue;
      throw std::invalid_argument("prompt: text before the [system] section: \"" + t.substr(0, 60) +
                                  "\"");
    }
    *section += line + "\n";
  }
  if (!seen_system || !seen_user)
    throw std::invalid_argument("prompt: needs a [system] and a [user] section");
  prompt.system = Trim(prompt.system);
  prompt.user = Trim(prompt.user);
  if (prompt.system.empty() || prompt.user.empty())
    throw std::invalid_argument("prompt: the [system] and [user] sections must not be empty");
  return prompt;
}

Prompt LoadPrompt(const std::string& path, const RoverFacts& facts) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot be read");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return RenderPrompt(ss.str(), facts);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

}  // namespace rover::perception
