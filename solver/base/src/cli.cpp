#include "vpsc/cli.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <iostream>
#include <map>

namespace vpsc::cli {

namespace {

/// The help and synopsis lines are wrapped to this width (the project's source line length).
constexpr size_t kLineWidth = 110;
/// Option labels ("-o, --output FILE") longer than this do not push every help text further right.
constexpr size_t kMaxLabelWidth = 26;

Option valueOption(std::string name, std::string value_name, Kind kind, std::string help) {
  Option o;
  o.name = std::move(name);
  o.value_name = std::move(value_name);
  o.kind = kind;
  o.help = std::move(help);
  o.must_be_given = o.name.empty();  // positional arguments are required unless .optional()
  return o;
}

std::string joined(const std::vector<std::string>& items, const std::string& separator) {
  std::string out;
  for (const std::string& item : items) out += (out.empty() ? "" : separator) + item;
  return out;
}

std::string joinedNumbers(const std::vector<double>& values) {
  std::vector<std::string> texts;
  for (double v : values) texts.push_back(formatNumber(v));
  return joined(texts, ",");
}

/// "[0.01, 1000] s" or "(0, 3600] s".
std::string rangeText(const Option& o) {
  return (o.lo_open ? "(" : "[") + formatNumber(o.lo) + ", " + formatNumber(o.hi) + "]" +
         (o.unit.empty() ? "" : " " + o.unit);
}

bool inRange(const Option& o, double v) {
  return std::isfinite(v) && (o.lo_open ? v > o.lo : v >= o.lo) && v <= o.hi;
}

/// Errors of a sub-command's table say which sub-command they are about ("play: ...").
std::string prefixOf(const Command& c) {
  return c.subcommand.empty() ? std::string() : c.subcommand + ": ";
}

/// An argument that starts with '-' is an option, except "-" itself and a negative number ("-1.5" is a
/// value: joint angles, coordinates).
bool looksLikeOption(const std::string& a) {
  if (a.size() < 2 || a[0] != '-') return false;
  return !(std::isdigit(static_cast<unsigned char>(a[1])) || a[1] == '.');
}

bool isHelp(const std::string& a) {
  return a == "-h" || a == "--help";
}

/// Written in decimal, as the params files' YAML numbers are: strtod alone also takes leading blanks and
/// hexadecimal ("0x10" ran a replay at 16x), strtoll leading blanks.
bool decimalText(const std::string& text) {
  return !text.empty() && text.find_first_not_of("0123456789+-.eE") == std::string::npos;
}

double checkedNumber(const Option& o, const std::string& flag, const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (!decimalText(text) || *end != '\0' || !inRange(o, v)) {
    throw UsageError(flag + ": expected a number in " + rangeText(o) + ", got '" + text + "'");
  }
  return v;
}

Value checkedValue(const Option& o, const std::string& flag, const std::string& text) {
  Value v;
  v.text = text;
  switch (o.kind) {
    case Kind::kFlag:
      break;
    case Kind::kNumber:
      v.number = checkedNumber(o, flag, text);
      break;
    case Kind::kInteger: {
      char* end = nullptr;
      errno = 0;
      const long long n = std::strtoll(text.c_str(), &end, 10);
      if (!decimalText(text) || *end != '\0' || errno == ERANGE || n < o.int_lo || n > o.int_hi) {
        throw UsageError(flag + ": expected a whole number in [" + std::to_string(o.int_lo) + ", " +
                         std::to_string(o.int_hi) + "], got '" + text + "'");
      }
      v.integer = n;
      break;
    }
    case Kind::kText:
      if (text.empty()) throw UsageError(flag + ": expected a non-empty " + o.value_name + ", got ''");
      break;
    case Kind::kPath:
      if (text.empty()) throw UsageError(flag + ": expected a path (" + o.value_name + "), got ''");
      break;
    case Kind::kChoice:
      checkChoices(flag, {text}, o.choices);
      break;
    case Kind::kList:
      v.items = parseList(flag, text);
      if (!o.choices.empty()) checkChoices(flag, v.items, o.choices);
      break;
    case Kind::kNumberList: {
      for (const std::string& item : parseList(flag, text)) v.numbers.push_back(checkedNumber(o, flag, item));
      if (o.count > 0 && v.numbers.size() != o.count) {
        throw UsageError(flag + ": expected " + std::to_string(o.count) + " comma-separated numbers (" +
                         o.value_name + "), got " + std::to_string(v.numbers.size()) + ": '" + text + "'");
      }
      break;
    }
  }
  return v;
}

/// "--output FILE" (with its alias in the help: "-o, --output FILE"); a positional argument: its value name.
std::string label(const Option& o, bool with_alias) {
  if (o.name.empty()) return o.value_name + (o.may_repeat ? "..." : "");
  std::string l = (with_alias && !o.short_name.empty() ? o.short_name + ", " : "") + o.name;
  return o.value_name.empty() ? l : l + " " + o.value_name;
}

/// What the help adds to an option's own text: its kind's rule, required, exclusions, repetition, default.
std::string details(const Command& c, const Option& o) {
  std::vector<std::string> parts;
  switch (o.kind) {
    case Kind::kNumber:
      parts.push_back("a number in " + rangeText(o));
      break;
    case Kind::kInteger:
      parts.push_back("a whole number in [" + std::to_string(o.int_lo) + ", " + std::to_string(o.int_hi) +
                      "]");
      break;
    case Kind::kChoice:
      parts.push_back("one of: " + joined(o.choices, ", "));
      break;
    case Kind::kList:
      parts.push_back(o.choices.empty() ? "comma-separated"
                                        : "comma-separated, each one of: " + joined(o.choices, ", "));
      break;
    case Kind::kNumberList:
      parts.push_back((o.count > 0 ? std::to_string(o.count) + " comma-separated numbers in "
                                   : std::string("comma-separated numbers in ")) +
                      rangeText(o));
      break;
    case Kind::kFlag:
    case Kind::kText:
    case Kind::kPath:
      break;
  }
  if (!o.name.empty() && o.must_be_given && o.exclusive_group.empty()) parts.push_back("required");
  if (!o.exclusive_group.empty()) {
    std::vector<std::string> others;
    for (const Option& other : c.options) {
      if (&other != &o && other.exclusive_group == o.exclusive_group) others.push_back(other.name);
    }
    if (!others.empty()) parts.push_back("not with " + joined(others, ", "));
  }
  if (!o.name.empty() && o.may_repeat) parts.push_back("may be repeated");
  if (o.name.empty() && !o.must_be_given) parts.push_back("optional");
  if (!o.default_text.empty()) parts.push_back("default " + o.default_text);
  return parts.empty() ? std::string() : "(" + joined(parts, "; ") + ")";
}

/// Wraps `pieces` (words; a synopsis's options) to kLineWidth, separated by spaces: the first line after
/// `first`, the others after `indent` spaces. A piece is never split.
std::string wrapped(const std::string& first, const std::vector<std::string>& pieces, size_t indent) {
  std::string out = first;
  size_t column = first.size();
  bool line_empty = true;
  for (const std::string& piece : pieces) {
    if (!line_empty && column + 1 + piece.size() > kLineWidth) {
      out += "\n" + std::string(indent, ' ');
      column = indent;
      line_empty = true;
    }
    if (!line_empty) {
      out += " ";
      ++column;
    }
    out += piece;
    column += piece.size();
    line_empty = false;
  }
  return out + "\n";
}

std::vector<std::string> words(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string word; in >> word;) out.push_back(word);
  return out;
}

std::vector<std::string> synopsis(const Command& c) {
  std::vector<std::string> pieces;
  std::vector<std::string> groups_done;
  for (const Option& o : c.options) {
    std::string piece;
    if (!o.exclusive_group.empty()) {
      if (std::find(groups_done.begin(), groups_done.end(), o.exclusive_group) != groups_done.end()) continue;
      groups_done.push_back(o.exclusive_group);
      std::vector<std::string> members;
      bool required = false;
      for (const Option& m : c.options) {
        if (m.exclusive_group != o.exclusive_group) continue;
        members.push_back(label(m, false));
        required = required || m.must_be_given;
      }
      piece = (required ? "(" : "[") + joined(members, " | ") + (required ? ")" : "]");
    } else {
      piece = label(o, false);
      if (!o.must_be_given) piece = "[" + piece + "]";
      if (!o.name.empty() && o.may_repeat) piece += "...";
    }
    pieces.push_back(piece);
  }
  return pieces;
}

std::string commandName(const Command& c) {
  return c.program + (c.subcommand.empty() ? "" : " " + c.subcommand);
}

}  // namespace

std::string formatNumber(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

Option& Option::excludingLo() {
  lo_open = true;
  if (kind == Kind::kNumber && default_text == formatNumber(lo)) default_text.clear();
  return *this;
}

Option flag(std::string name, bool* target, std::string help) {
  Option o = valueOption(std::move(name), "", Kind::kFlag, std::move(help));
  o.store = [target](const Value&) { *target = true; };
  return o;
}

Option number(std::string name, std::string value_name, double* target, double lo, double hi,
              std::string unit, std::string help) {
  Option o = valueOption(std::move(name), std::move(value_name), Kind::kNumber, std::move(help));
  o.lo = lo;
  o.hi = hi;
  o.unit = std::move(unit);
  if (inRange(o, *target)) o.default_text = formatNumber(*target);
  o.store = [target](const Value& v) { *target = v.number; };
  return o;
}

Option integerOption(std::string name, std::string value_name, long long lo, long long hi, std::string help) {
  Option o = valueOption(std::move(name), std::move(value_name), Kind::kInteger, std::move(help));
  o.int_lo = lo;
  o.int_hi = hi;
  return o;
}

Option text(std::string name, std::string value_name, std::string* target, std::string help) {
  Option o = valueOption(std::move(name), std::move(value_name), Kind::kText, std::move(help));
  o.default_text = *target;
  o.store = [target](const Value& v) { *target = v.text; };
  return o;
}

Option path(std::string name, std::string value_name, std::string* target, std::string help) {
  Option o = text(std::move(name), std::move(value_name), target, std::move(help));
  o.kind = Kind::kPath;
  return o;
}

Option choice(std::string name, std::string value_name, std::string* target, std::vector<std::string> choices,
              std::string help) {
  Option o = text(std::move(name), std::move(value_name), target, std::move(help));
  o.kind = Kind::kChoice;
  if (std::find(choices.begin(), choices.end(), o.default_text) == choices.end()) o.default_text.clear();
  o.choices = std::move(choices);
  return o;
}

Option list(std::string name, std::string value_name, std::vector<std::string>* target, std::string help,
            std::vector<std::string> choices) {
  Option o = valueOption(std::move(name), std::move(value_name), Kind::kList, std::move(help));
  o.choices = std::move(choices);
  o.default_text = joined(*target, ",");
  o.store = [target](const Value& v) { *target = v.items; };
  return o;
}

Option numbers(std::string name, std::string value_name, std::vector<double>* target, double lo, double hi,
               std::string unit, std::string help, size_t count) {
  Option o = valueOption(std::move(name), std::move(value_name), Kind::kNumberList, std::move(help));
  o.lo = lo;
  o.hi = hi;
  o.unit = std::move(unit);
  o.count = count;
  o.default_text = joinedNumbers(*target);
  o.store = [target](const Value& v) { *target = v.numbers; };
  return o;
}

Option arguments(std::string value_name, std::vector<std::string>* target, std::string help) {
  Option o = valueOption("", std::move(value_name), Kind::kText, std::move(help));
  o.may_repeat = true;
  o.store = [target](const Value& v) { target->push_back(v.text); };
  return o;
}

bool parse(const Command& command, const std::vector<std::string>& args, std::ostream& help_out) {
  const std::string prefix = prefixOf(command);
  std::vector<size_t> given(command.options.size(), 0);
  std::vector<size_t> positionals;
  for (size_t k = 0; k < command.options.size(); ++k) {
    if (command.options[k].name.empty()) positionals.push_back(k);
  }
  auto find = [&](const std::string& name) -> int {
    for (size_t k = 0; k < command.options.size(); ++k) {
      const Option& o = command.options[k];
      if (!name.empty() && !o.name.empty() && (o.name == name || o.short_name == name)) {
        return static_cast<int>(k);
      }
    }
    return -1;
  };
  size_t next_positional = 0;
  bool options_ended = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (!options_ended && a == "--") {
      options_ended = true;
      continue;
    }
    if (options_ended || !looksLikeOption(a)) {
      if (next_positional >= positionals.size()) throw UsageError(prefix + "unexpected argument '" + a + "'");
      const size_t k = positionals[next_positional];
      const Option& o = command.options[k];
      o.store(checkedValue(o, prefix + o.value_name, a));
      ++given[k];
      if (!o.may_repeat) ++next_positional;
      continue;
    }
    if (isHelp(a)) {
      help_out << help(command);
      return false;
    }
    // --name=value
    const size_t equals = a.rfind("--", 0) == 0 ? a.find('=') : std::string::npos;
    const std::string flag = a.substr(0, equals);
    const bool inline_value = equals != std::string::npos;
    const std::string inline_text = inline_value ? a.substr(equals + 1) : std::string();
    auto nextValue = [&](const std::string& value_name) -> std::string {
      if (inline_value) return inline_text;
      // "--params --pair x" is a forgotten value, not a file named "--pair".
      if (i + 1 >= args.size() || find(args[i + 1]) >= 0 || isHelp(args[i + 1])) {
        throw UsageError(prefix + flag + ": missing value" + (value_name.empty() ? "" : " " + value_name));
      }
      return args[++i];
    };
    const int found = find(flag);
    if (found < 0) {
      std::vector<std::string> valid;
      for (const Option& o : command.options) {
        if (!o.name.empty()) valid.push_back(o.name);
      }
      valid.push_back("--help");
      throw UsageError(prefix + "unknown option '" + flag + "' (valid: " + joined(valid, ", ") + ")");
    }
    const size_t k = static_cast<size_t>(found);
    const Option& o = command.options[k];
    if (given[k] > 0 && !o.may_repeat) {
      throw UsageError(prefix + o.name + ": given more than once" +
                       (o.kind == Kind::kFlag ? std::string() : " (it takes one value)"));
    }
    if (o.kind == Kind::kFlag) {
      if (inline_value) throw UsageError(prefix + o.name + ": takes no value, got '" + a + "'");
      o.store(Value{});
    } else {
      o.store(checkedValue(o, prefix + flag, nextValue(o.value_name)));
    }
    ++given[k];
  }
  std::map<std::string, std::vector<size_t>> groups;
  for (size_t k = 0; k < command.options.size(); ++k) {
    const Option& o = command.options[k];
    if (!o.exclusive_group.empty()) {
      groups[o.exclusive_group].push_back(k);
    } else if (o.must_be_given && given[k] == 0) {
      throw UsageError(prefix +
                       (o.name.empty() ? "missing " + o.value_name : label(o, false) + " is required"));
    }
  }
  for (const auto& [group, members] : groups) {
    std::vector<std::string> used, all;
    bool required = false;
    for (size_t k : members) {
      const Option& o = command.options[k];
      if (given[k] > 0) used.push_back(o.name);
      all.push_back(label(o, false));
      required = required || o.must_be_given;
    }
    if (used.size() > 1) throw UsageError(prefix + joined(used, " and ") + " exclude each other");
    if (used.empty() && required) throw UsageError(prefix + "give one of " + joined(all, " and "));
  }
  return true;
}

namespace {
/// argv[1..argc): everything after the program's name (nothing if the system passed no name either).
std::vector<std::string> argumentsOf(int argc, char** argv) {
  return argc > 1 ? std::vector<std::string>(argv + 1, argv + argc) : std::vector<std::string>();
}
}  // namespace

bool parse(const Command& command, int argc, char** argv) {
  return parse(command, argumentsOf(argc, argv), std::cout);
}

const Command* parse(const Program& program, const std::vector<std::string>& args, std::ostream& help_out) {
  std::vector<std::string> names;
  const Command* default_command = nullptr;
  for (const Command& c : program.commands) {
    names.push_back(c.subcommand);
    if (c.subcommand == program.default_command) default_command = &c;
  }
  if (!program.default_command.empty() && !default_command) {
    throw std::logic_error(program.name + ": the default command '" + program.default_command +
                           "' is not one of its commands");
  }
  const std::string valid = "(valid: " + joined(names, ", ") + ")";
  if (!args.empty() && isHelp(args[0])) {
    help_out << help(program);
    return nullptr;
  }
  if (args.empty() || looksLikeOption(args[0]) || args[0] == "--") {
    if (!default_command) {
      throw UsageError(args.empty() ? "missing COMMAND " + valid
                                    : "expected a COMMAND before '" + args[0] + "' " + valid);
    }
    return parse(*default_command, args, help_out) ? default_command : nullptr;
  }
  for (const Command& c : program.commands) {
    if (c.subcommand == args[0]) {
      return parse(c, std::vector<std::string>(args.begin() + 1, args.end()), help_out) ? &c : nullptr;
    }
  }
  throw UsageError("unknown command '" + args[0] + "' " + valid);
}

const Command* parse(const Program& program, int argc, char** argv) {
  return parse(program, argumentsOf(argc, argv), std::cout);
}

std::string help(const Command& command) {
  const std::string head = "usage: " + commandName(command) + " ";
  std::string out = wrapped(head, synopsis(command), head.size());
  if (!command.description.empty()) {
    std::istringstream lines(command.description);
    std::string line;
    while (std::getline(lines, line)) out += (line.empty() ? "" : "  " + line) + "\n";
  }
  size_t width = std::string("-h, --help").size();
  for (const Option& o : command.options)
    width = std::max(width, std::min(label(o, true).size(), kMaxLabelWidth));
  auto row = [&](const std::string& l, const std::string& text) {
    const std::string first = "  " + l + std::string(l.size() < width ? width - l.size() : 0, ' ') + "  ";
    out += wrapped(first, words(text), width + 4);
  };
  for (const Option& o : command.options) {
    const std::string d = details(command, o);
    row(label(o, true), o.help + (o.help.empty() || d.empty() ? "" : " ") + d);
  }
  row("-h, --help", "print this help and exit");
  return out;
}

std::string help(const Program& program) {
  std::vector<std::string> names;
  for (const Command& c : program.commands) names.push_back(c.subcommand);
  std::string out = "usage: " + program.name + " " +
                    (program.default_command.empty() ? "COMMAND" : "[COMMAND]") +
                    " ...   (COMMAND: " + joined(names, ", ") +
                    (program.default_command.empty() ? "" : "; default " + program.default_command) + ")\n";
  if (!program.description.empty()) {
    std::istringstream lines(program.description);
    std::string line;
    while (std::getline(lines, line)) out += (line.empty() ? "" : "  " + line) + "\n";
  }
  for (const Command& c : program.commands) out += "\n" + help(c);
  return out;
}

}  // namespace vpsc::cli
