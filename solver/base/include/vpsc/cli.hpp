// The project's command lines: every program declares its options once, in a table (a cli::Command: name,
// value name, help, kind, where to store the value), and cli::parse() validates every value against it while
// cli::help() prints the usage text from the same table -- so the two cannot disagree. A bad value is
// reported with the option's name and what would be valid. DDS-free and portable (the input PC's Windows
// build compiles it).
//
// Below the table: the single-value helpers (parseNumber, ...) it is built from, also used on their own.
#pragma once

#include <cmath>
#include <cstdlib>
#include <functional>
#include <iosfwd>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace vpsc::cli {

/// A command-line error: the message is printed with the usage text and the program exits with status 2.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

inline double parseNumber(const std::string& flag, const std::string& text, double lo, double hi) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi) {
    std::ostringstream os;
    os << flag << ": expected a number in [" << lo << ", " << hi << "], got '" << text << "'";
    throw UsageError(os.str());
  }
  return v;
}

inline long parseInteger(const std::string& flag, const std::string& text, long lo, long hi) {
  char* end = nullptr;
  const long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || v < lo || v > hi) {
    std::ostringstream os;
    os << flag << ": expected a whole number in [" << lo << ", " << hi << "], got '" << text << "'";
    throw UsageError(os.str());
  }
  return v;
}

/// "a,b,c" -> {"a", "b", "c"}; empty items are errors.
inline std::vector<std::string> parseList(const std::string& flag, const std::string& text) {
  std::vector<std::string> items;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) throw UsageError(flag + ": empty item in the comma-separated list '" + text + "'");
    items.push_back(item);
  }
  if (items.empty()) throw UsageError(flag + ": expected a comma-separated list, got ''");
  return items;
}

/// Each item of `items` must be one of `valid`.
inline void checkChoices(const std::string& flag, const std::vector<std::string>& items,
                         const std::vector<std::string>& valid) {
  for (const std::string& item : items) {
    bool ok = false;
    for (const std::string& v : valid) ok = ok || v == item;
    if (!ok) {
      std::string list;
      for (const std::string& v : valid) list += (list.empty() ? "" : ", ") + v;
      throw UsageError(flag + ": unknown value '" + item + "'; valid: " + list);
    }
  }
}

// ------------------------------------------------------------------------------------ the option table

/// What an option's value must be (the parser checks it, the help states it).
enum class Kind {
  kFlag,        ///< no value: given or not
  kNumber,      ///< a finite number in [lo, hi] (or (lo, hi] with lo_open), in `unit`
  kInteger,     ///< a whole number in [int_lo, int_hi]
  kText,        ///< any non-empty text
  kPath,        ///< a file or folder (non-empty; whether it must exist is up to whoever opens it)
  kChoice,      ///< one of `choices`
  kList,        ///< comma-separated items without empty ones; each one of `choices` when there are any
  kNumberList,  ///< comma-separated numbers, each as kNumber; exactly `count` of them when count > 0
};

/// A value that passed its option's checks, as handed to the option's store.
struct Value {
  std::string text;                ///< as given on the command line
  double number = 0.0;             ///< kNumber
  long long integer = 0;           ///< kInteger
  std::vector<std::string> items;  ///< kList
  std::vector<double> numbers;     ///< kNumberList
};

/// One option or positional argument of a command line. Made by the functions below (flag, number, ...),
/// adjusted with the chained setters (alias, required, ...).
struct Option {
  std::string name;        ///< "--rate"; empty for a positional argument (matched in declaration order)
  std::string short_name;  ///< a second spelling ("-o" beside "--output"), or empty
  std::string value_name;  ///< "HZ", "FILE": shown in the synopsis, the help and the errors; empty for a flag
  std::string help;        ///< what it does; the help adds the range, unit, choices and default from below
  Kind kind = Kind::kFlag;
  double lo = 0.0, hi = 0.0;  ///< kNumber, kNumberList
  bool lo_open = false;       ///< lo itself is not valid: (lo, hi]
  std::string unit;           ///< kNumber, kNumberList: "s", "Hz", "m", "rad"; empty for a plain number
  long long int_lo = 0, int_hi = 0;  ///< kInteger
  std::vector<std::string> choices;  ///< kChoice, kList
  size_t count = 0;                  ///< kNumberList: how many numbers (0: any)
  bool must_be_given = false;        ///< an error when absent (positional arguments: true unless optional())
  bool may_repeat = false;  ///< may be given again, each value stored in turn (positional: takes the rest)
  std::string exclusive_group;  ///< at most one option of a group; one of it is required if any is required()
  std::string default_text;     ///< the help's "default ..."; empty: none shown
  std::function<void(const Value&)> store;  ///< where the value goes (made by the functions below)

  Option& alias(std::string spelling) {
    short_name = std::move(spelling);
    return *this;
  }
  Option& required() {
    must_be_given = true;
    return *this;
  }
  Option& optional() {
    must_be_given = false;
    return *this;
  }
  Option& repeatable() {
    may_repeat = true;
    return *this;
  }
  Option& oneOf(std::string group) {
    exclusive_group = std::move(group);
    return *this;
  }
  Option& defaultText(std::string text) {
    default_text = std::move(text);
    return *this;
  }
  /// kNumber: lo itself is not valid, (lo, hi] (a default equal to lo is then no longer shown).
  Option& excludingLo();
  Option& storeWith(std::function<void(const Value&)> s) {
    store = std::move(s);
    return *this;
  }
};

/// A program's command line, or one sub-command's: its options and positional arguments in the order the
/// help lists them. Every table also knows -h/--help.
struct Command {
  std::string program;      ///< "vpsc-bag"
  std::string subcommand;   ///< "play" (errors are then prefixed "play: "); empty for a plain program
  std::string description;  ///< printed under the synopsis, as written (lines of at most ~105 characters)
  std::vector<Option> options;
};

/// A program of sub-commands (vpsc-bag record | info | play ...): the first argument names one of
/// `commands`; with `default_command`, arguments that start with an option go to that one.
struct Program {
  std::string name;         ///< "vpsc-bag"
  std::string description;  ///< printed under the overview line, before the sub-commands
  std::vector<Command> commands;
  std::string default_command;  ///< e.g. "check": `vpsc-scene-check --samples 5` runs it; empty: none
};

// ---- making options: `target` is written when the option is given (it must outlive parse()); its value
// at declaration is the default the help shows (when it is a valid value). A positional argument is made
// by passing an empty name (and is required unless .optional()).
Option flag(std::string name, bool* target, std::string help);  ///< sets *target = true
Option number(std::string name, std::string value_name, double* target, double lo, double hi,
              std::string unit, std::string help);
Option text(std::string name, std::string value_name, std::string* target, std::string help);
Option path(std::string name, std::string value_name, std::string* target, std::string help);
Option choice(std::string name, std::string value_name, std::string* target, std::vector<std::string> choices,
              std::string help);
/// `choices` empty: any items.
Option list(std::string name, std::string value_name, std::vector<std::string>* target, std::string help,
            std::vector<std::string> choices = {});
/// count > 0: exactly that many numbers.
Option numbers(std::string name, std::string value_name, std::vector<double>* target, double lo, double hi,
               std::string unit, std::string help, size_t count = 0);
/// Every remaining positional argument (at least one unless .optional()), each appended to *target as given.
Option arguments(std::string value_name, std::vector<std::string>* target, std::string help);

/// A whole number into any integer type; [lo, hi] must fit the type (a table that says otherwise is a bug
/// in the program, refused with std::logic_error when it is declared -- long is 32 bits on Windows).
Option integerOption(std::string name, std::string value_name, long long lo, long long hi, std::string help);
template <class Int>
Option integer(std::string name, std::string value_name, Int* target, long long lo, long long hi,
               std::string help) {
  static_assert(std::is_integral_v<Int> && !std::is_same_v<Int, bool>, "integer() stores into an integer");
  using Limits = std::numeric_limits<Int>;
  const bool fits = std::is_signed_v<Int> ? lo >= static_cast<long long>(Limits::min()) &&
                                                hi <= static_cast<long long>(Limits::max())
                                          : lo >= 0 && static_cast<unsigned long long>(hi) <= Limits::max();
  if (!fits || lo > hi) {
    throw std::logic_error(name + ": the range [" + std::to_string(lo) + ", " + std::to_string(hi) +
                           "] does not fit the option's integer type");
  }
  Option o = integerOption(std::move(name), std::move(value_name), lo, hi, std::move(help));
  const long long current = static_cast<long long>(*target);
  if (current >= lo && current <= hi) o.default_text = std::to_string(current);
  o.store = [target](const Value& v) { *target = static_cast<Int>(v.integer); };
  return o;
}

// ---- parsing and help

/// A number as the help and the errors print it ("0.01", "1e+07").
std::string formatNumber(double v);

/// Parses `args` (what follows the program name, or the sub-command's name) into the table's targets,
/// validating every value; refuses unknown options, missing and repeated values, missing required options
/// and arguments, two options of one exclusive group and surplus arguments, with a UsageError naming them.
/// `--` ends the options (what follows is positional); `--name=value` is `--name value`; an argument such as
/// `-1.5` is a value, not an option. Returns false, having written help(command) to `help_out`, when `args`
/// ask for -h/--help (nothing stored then: the caller exits 0).
bool parse(const Command& command, const std::vector<std::string>& args, std::ostream& help_out);
bool parse(const Command& command, int argc, char** argv);  ///< argv[1..], help to std::cout
/// The sub-command args[0] names (or the default one), parsed with the rest; nullptr, having written the
/// help asked for (the program's, or `COMMAND --help`: the sub-command's) to `help_out`, for -h/--help.
const Command* parse(const Program& program, const std::vector<std::string>& args, std::ostream& help_out);
const Command* parse(const Program& program, int argc, char** argv);  ///< argv[1..], help to std::cout

/// "usage: PROGRAM [SUBCOMMAND] SYNOPSIS", the description, then one line per option (wrapped when long).
std::string help(const Command& command);
/// The overview line, the description, then every sub-command's help.
std::string help(const Program& program);

}  // namespace vpsc::cli
