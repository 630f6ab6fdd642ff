#pragma once
/// Argument parsing for the `rover` subcommands. Each subcommand declares its flags, parses the
/// arguments into a struct, calls one library function and writes its outputs.
///
/// Errors: UsageError (bad flags or values) and any std::invalid_argument / std::runtime_error
/// (bad config, unreadable file) leave the command with exit code 2 and a one-line message
/// "rover <cmd>: <what is wrong>" on stderr (see main.cc).
#include <Eigen/Core>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace rover::tools {

/// Exit codes shared by every subcommand.
inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;  ///< the experiment ran but failed (goal not reached)
inline constexpr int kExitUsage = 2;   ///< usage, config or input error

/// A wrong flag, a missing argument or a malformed value. main() prints the message and the
/// command's usage, exits 2.
class UsageError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

struct FlagSpec {
  std::string name;        ///< "--out", "-j"
  bool takes_value{true};  ///< false for switches such as "--json"
};

/// The parsed command line of one subcommand.
class ParsedArgs {
 public:
  const std::vector<std::string>& positional() const { return positional_; }
  bool help() const { return help_; }
  bool Has(const std::string& flag) const;
  /// The flag's value; std::nullopt when absent.
  std::optional<std::string> Get(const std::string& flag) const;
  std::string GetOr(const std::string& flag, const std::string& fallback) const;
  /// @throws UsageError when the flag is absent.
  std::string Require(const std::string& flag) const;
  /// Numeric values; @throws UsageError naming the flag on a malformed number.
  double GetDouble(const std::string& flag, double fallback) const;
  int GetInt(const std::string& flag, int fallback) const;
  /// Comma-separated numbers, e.g. "--pose 10,20,0.5": exactly `count` numbers.
  std::optional<std::vector<double>> GetNumbers(const std::string& flag, int count) const;

  friend ParsedArgs ParseArgs(const std::vector<std::string>& args,
                              const std::vector<FlagSpec>& specs);

 private:
  std::vector<std::string> positional_;
  std::map<std::string, std::string> values_;
  bool help_{false};
};

/// Parses `args` (without the program and subcommand names). "--flag value" and "--flag=value"
/// are both accepted; "-h" and "--help" set help().
/// @throws UsageError for an unknown flag, a missing value or a repeated flag.
ParsedArgs ParseArgs(const std::vector<std::string>& args, const std::vector<FlagSpec>& specs);

/// Parses "a,b,c" into exactly `count` numbers; `what` names the flag in the error.
/// @throws UsageError "--pose: expected X,Y,YAW (3 numbers), got 'x'".
std::vector<double> ParseNumbers(const std::string& text, int count, const std::string& what);

/// The items of a comma-separated list ("a,b,,c" gives a, b, c: empty items are dropped).
std::vector<std::string> SplitList(const std::string& text);

}  // namespace rover::tools
