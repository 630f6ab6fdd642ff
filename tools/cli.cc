#include "tools/cli.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace rover::tools {
namespace {

std::optional<double> ToDouble(const std::string& s) {
  if (s.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s.c_str(), &end);
  if (errno != 0 || end != s.c_str() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

}  // namespace

bool ParsedArgs::Has(const std::string& flag) const { return values_.count(flag) > 0; }

std::optional<std::string> ParsedArgs::Get(const std::string& flag) const {
  const auto it = values_.find(flag);
  if (it == values_.end()) return std::nullopt;
  return it->second;
}

std::string ParsedArgs::GetOr(const std::string& flag, const std::string& fallback) const {
  return Get(flag).value_or(fallback);
}

std::string ParsedArgs::Require(const std::string& flag) const {
  const auto v = Get(flag);
  if (!v) throw UsageError(flag + " is required");
  return *v;
}

double ParsedArgs::GetDouble(const std::string& flag, double fallback) const {
  const auto v = Get(flag);
  if (!v) return fallback;
  const auto d = ToDouble(*v);
  if (!d) throw UsageError(flag + ": expected a number, got '" + *v + "'");
  return *d;
}

int ParsedArgs::GetInt(const std::string& flag, int fallback) const {
  const auto v = Get(flag);
  if (!v) return fallback;
  const auto d = ToDouble(*v);
  if (!d || *d != std::floor(*d) || std::abs(*d) > 2e9)
    throw UsageError(flag + ": expected an integer, got '" + *v + "'");
  return static_cast<int>(*d);
}

std::optional<std::vector<double>> ParsedArgs::GetNumbers(const std::string& flag,
                                                          int count) const {
  const auto v = Get(flag);
  if (!v) return std::nullopt;
  return ParseNumbers(*v, count, flag);
}

std::vector<double> ParseNumbers(const std::string& text, int count, const std::string& what) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  bool ok = true;
  while (std::getline(ss, item, ',')) {
    const auto d = ToDouble(item);
    if (!d) ok = false;
    out.push_back(d.value_or(0.0));
  }
  if (!text.empty() && text.back() == ',') ok = false;
  if (!ok || static_cast<int>(out.size()) != count) {
    throw UsageError(what + ": expected " + std::to_string(count) +
                     " comma-separated numbers, got '" + text + "'");
  }
  return out;
}

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

ParsedArgs ParseArgs(const std::vector<std::string>& args, const std::vector<FlagSpec>& specs) {
  ParsedArgs parsed;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      parsed.help_ = true;
      continue;
    }
    const bool looks_like_flag = a.size() > 1 && a[0] == '-' && !ToDouble(a).has_value();
    if (!looks_like_flag) {
      parsed.positional_.push_back(a);
      continue;
    }
    std::string name = a, value;
    bool inline_value = false;
    if (const auto eq = a.find('='); eq != std::string::npos) {
      name = a.substr(0, eq);
      value = a.substr(eq + 1);
      inline_value = true;
    }
    const FlagSpec* spec = nullptr;
    for (const auto& s : specs)
      if (s.name == name) spec = &s;
    if (!spec) throw UsageError("unknown option '" + name + "'");
    if (parsed.values_.count(name)) throw UsageError(name + " given twice");
    if (!spec->takes_value) {
      if (inline_value) throw UsageError(name + " takes no value");
      parsed.values_[name] = "";
      continue;
    }
    if (!inline_value) {
      if (i + 1 >= args.size()) throw UsageError(name + " needs a value");
      value = args[++i];
    }
    parsed.values_[name] = value;
  }
  return parsed;
}

}  // namespace rover::tools
