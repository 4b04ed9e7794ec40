// The option tables every program declares its command line with (solver/base: vpsc/cli.hpp), and the
// components' common options built on them (node::commandLine, node::parseCommonOptions).
#include <gtest/gtest.h>

#include <cstdint>
#include <sstream>

#include "node.hpp"
#include "vpsc/cli.hpp"

using namespace vpsc;

namespace {

/// Everything one table can store, with defaults the help shows.
struct Targets {
  bool loop = false;
  double rate = 1.0;
  double duration_s = 20.0;
  uint32_t sequence = 0;
  std::string to;
  std::string file;
  std::string size = "large";
  std::vector<std::string> topics;
  std::vector<double> radii = {0.4, 0.6};
  std::vector<std::vector<double>> goals;
  std::string input;
  std::vector<std::string> rest;
};

cli::Command table(Targets& t) {
  std::vector<double> goal;  // declared for the table only: each value goes to t.goals
  return {
      "vpsc-test",
      "",
      "A table with one option of every kind.",
      {cli::flag("--loop", &t.loop, "play again and again"),
       cli::number("--rate", "R", &t.rate, 0.01, 1000.0, "", "play R times as fast"),
       cli::number("--duration", "S", &t.duration_s, 0.0, 3600.0, "s", "length of the sweep").excludingLo(),
       cli::integer("--start-sequence", "N", &t.sequence, 0, 4294967295LL, "the first sequence number"),
       cli::text("--to", "HOST:PORT", &t.to, "where to send"),
       cli::path("--output", "FILE", &t.file, "the file to write").alias("-o"),
       cli::choice("--size", "SIZE", &t.size, {"small", "large"}, "the sample size"),
       cli::list("--topics", "T1,T2", &t.topics, "only these topics", {"vpsc/mode", "vpsc/joint_states"}),
       cli::numbers("--radii", "R1,R2", &t.radii, 0.05, 5.0, "m", "sphere radii"),
       cli::numbers("--goal", "X,Y,Z", &goal, -10.0, 10.0, "m", "a position to reach", 3)
           .repeatable()
           .storeWith([&t](const cli::Value& v) { t.goals.push_back(v.numbers); }),
       cli::path("", "INPUT", &t.input, "the input file"),
       cli::arguments("EXTRA", &t.rest, "anything after the input").optional()}};
}

/// Parses `args` into fresh targets; the help, if asked for, goes to *help_text.
Targets parsed(const std::vector<std::string>& args, bool* ran = nullptr, std::string* help_text = nullptr) {
  Targets t;
  const cli::Command c = table(t);
  std::ostringstream help_out;
  const bool run = cli::parse(c, args, help_out);
  if (ran) *ran = run;
  if (help_text) *help_text = help_out.str();
  return t;
}

/// The help with its wrapping undone: every run of spaces and line breaks one space.
std::string flat(const std::string& help) {
  std::string out;
  for (char c : help) {
    const bool space = c == ' ' || c == '\n';
    if (space && (out.empty() || out.back() == ' ')) continue;
    out += space ? ' ' : c;
  }
  return out;
}

/// The UsageError's message for `args` ("" when they parse).
std::string errorOf(const std::vector<std::string>& args) {
  try {
    parsed(args);
  } catch (const cli::UsageError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(CliTable, EveryKindIsParsedIntoItsTarget) {
  const Targets t = parsed({"in.mcap",
                            "--loop",
                            "--rate",
                            "2.5",
                            "--duration",
                            "0.5",
                            "--start-sequence",
                            "4294967295",
                            "--to",
                            "host:9",
                            "-o",
                            "out.csv",
                            "--size",
                            "small",
                            "--topics",
                            "vpsc/mode,vpsc/joint_states",
                            "--radii",
                            "0.1,0.2,0.3",
                            "--goal",
                            "1,2,3",
                            "--goal",
                            "-1,-2,-3",
                            "a",
                            "b"});
  EXPECT_TRUE(t.loop);
  EXPECT_EQ(t.rate, 2.5);
  EXPECT_EQ(t.duration_s, 0.5);
  EXPECT_EQ(t.sequence, 4294967295u);  // the whole uint32 range (a long is 32 bits on Windows)
  EXPECT_EQ(t.to, "host:9");
  EXPECT_EQ(t.file, "out.csv");
  EXPECT_EQ(t.size, "small");
  EXPECT_EQ(t.topics, (std::vector<std::string>{"vpsc/mode", "vpsc/joint_states"}));
  EXPECT_EQ(t.radii, (std::vector<double>{0.1, 0.2, 0.3}));
  ASSERT_EQ(t.goals.size(), 2u);
  EXPECT_EQ(t.goals[1], (std::vector<double>{-1.0, -2.0, -3.0}));
  EXPECT_EQ(t.input, "in.mcap");
  EXPECT_EQ(t.rest, (std::vector<std::string>{"a", "b"}));
}

TEST(CliTable, WhatIsNotGivenKeepsItsDefault) {
  const Targets t = parsed({"in.mcap"});
  EXPECT_FALSE(t.loop);
  EXPECT_EQ(t.rate, 1.0);
  EXPECT_EQ(t.size, "large");
  EXPECT_EQ(t.radii, (std::vector<double>{0.4, 0.6}));
  EXPECT_TRUE(t.goals.empty());
  EXPECT_TRUE(t.rest.empty());
}

TEST(CliTable, NameEqualsValueIsTheSameAsTwoArguments) {
  const Targets t = parsed({"in.mcap", "--rate=3", "--to=a=b:1"});
  EXPECT_EQ(t.rate, 3.0);
  EXPECT_EQ(t.to, "a=b:1");  // only the first '=' splits
  EXPECT_EQ(errorOf({"in.mcap", "--loop=1"}), "--loop: takes no value, got '--loop=1'");
}

TEST(CliTable, NegativeNumbersAreValuesNotOptions) {
  const Targets t = parsed({"-1.5", "-2", "--goal", "-0.1,0,.5"});
  EXPECT_EQ(t.input, "-1.5");
  EXPECT_EQ(t.rest, std::vector<std::string>{"-2"});
  EXPECT_EQ(t.goals.at(0), (std::vector<double>{-0.1, 0.0, 0.5}));
}

TEST(CliTable, DoubleDashEndsTheOptions) {
  const Targets t = parsed({"--", "--loop", "-x"});
  EXPECT_FALSE(t.loop);
  EXPECT_EQ(t.input, "--loop");
  EXPECT_EQ(t.rest, std::vector<std::string>{"-x"});
}

TEST(CliTable, BadNumbersNameTheOptionTheRangeAndTheValue) {
  EXPECT_EQ(errorOf({"in", "--rate", "0"}), "--rate: expected a number in [0.01, 1000], got '0'");
  EXPECT_EQ(errorOf({"in", "--rate", "fast"}), "--rate: expected a number in [0.01, 1000], got 'fast'");
  EXPECT_EQ(errorOf({"in", "--rate", "2x"}), "--rate: expected a number in [0.01, 1000], got '2x'");
  EXPECT_EQ(errorOf({"in", "--rate", "nan"}), "--rate: expected a number in [0.01, 1000], got 'nan'");
  EXPECT_EQ(errorOf({"in", "--rate", ""}), "--rate: expected a number in [0.01, 1000], got ''");
  // Decimal only, as in the params files: strtod alone takes hexadecimal and leading blanks.
  EXPECT_EQ(errorOf({"in", "--rate", "0x10"}), "--rate: expected a number in [0.01, 1000], got '0x10'");
  EXPECT_EQ(errorOf({"in", "--rate", " 5"}), "--rate: expected a number in [0.01, 1000], got ' 5'");
  EXPECT_EQ(errorOf({"in", "--start-sequence", " 7"}),
            "--start-sequence: expected a whole number in [0, 4294967295], got ' 7'");
  EXPECT_EQ(errorOf({"in", "--rate", "1.5e2"}), "");
  // The open end of (0, 3600] and the unit.
  EXPECT_EQ(errorOf({"in", "--duration", "0"}), "--duration: expected a number in (0, 3600] s, got '0'");
  EXPECT_EQ(errorOf({"in", "--duration", "3600.5"}),
            "--duration: expected a number in (0, 3600] s, got '3600.5'");
  EXPECT_EQ(errorOf({"in", "--duration", "3600"}), "");
}

TEST(CliTable, BadIntegersNameTheOptionTheRangeAndTheValue) {
  const std::string range = "--start-sequence: expected a whole number in [0, 4294967295], got ";
  EXPECT_EQ(errorOf({"in", "--start-sequence", "1.5"}), range + "'1.5'");
  EXPECT_EQ(errorOf({"in", "--start-sequence", "-1"}), range + "'-1'");
  EXPECT_EQ(errorOf({"in", "--start-sequence", "4294967296"}), range + "'4294967296'");
  EXPECT_EQ(errorOf({"in", "--start-sequence", "99999999999999999999"}), range + "'99999999999999999999'");
}

TEST(CliTable, UnknownChoicesAndListItemsNameWhatIsValid) {
  EXPECT_EQ(errorOf({"in", "--size", "huge"}), "--size: unknown value 'huge'; valid: small, large");
  EXPECT_EQ(errorOf({"in", "--topics", "vpsc/mode,vpsc/nope"}),
            "--topics: unknown value 'vpsc/nope'; valid: vpsc/mode, vpsc/joint_states");
  EXPECT_EQ(errorOf({"in", "--topics", "vpsc/mode,,vpsc/joint_states"}),
            "--topics: empty item in the comma-separated list 'vpsc/mode,,vpsc/joint_states'");
  EXPECT_EQ(errorOf({"in", "--radii", "0.1,x"}), "--radii: expected a number in [0.05, 5] m, got 'x'");
  EXPECT_EQ(errorOf({"in", "--goal", "1,2"}),
            "--goal: expected 3 comma-separated numbers (X,Y,Z), got 2: '1,2'");
}

TEST(CliTable, EmptyTextAndPathsAreRefused) {
  EXPECT_EQ(errorOf({"in", "--to", ""}), "--to: expected a non-empty HOST:PORT, got ''");
  EXPECT_EQ(errorOf({"in", "-o", ""}), "-o: expected a path (FILE), got ''");  // as typed
}

TEST(CliTable, UnknownOptionsAreRefusedNamingTheValidOnes) {
  EXPECT_EQ(
      errorOf({"in", "--rat", "2"}),
      "unknown option '--rat' (valid: --loop, --rate, --duration, --start-sequence, --to, --output, --size, "
      "--topics, --radii, --goal, --help)");
  EXPECT_NE(errorOf({"in", "-x"}).find("unknown option '-x'"), std::string::npos);
}

TEST(CliTable, MissingValuesAreRefused) {
  EXPECT_EQ(errorOf({"in", "--rate"}), "--rate: missing value R");
  // A value forgotten before the next option: not a file named "--loop".
  EXPECT_EQ(errorOf({"in", "--output", "--loop"}), "--output: missing value FILE");
  EXPECT_EQ(errorOf({"in", "--output", "--help"}), "--output: missing value FILE");
}

TEST(CliTable, AnOptionGivenTwiceIsRefusedUnlessItRepeats) {
  EXPECT_EQ(errorOf({"in", "--rate", "2", "--rate", "3"}),
            "--rate: given more than once (it takes one value)");
  EXPECT_EQ(errorOf({"in", "--loop", "--loop"}), "--loop: given more than once");
  EXPECT_EQ(errorOf({"in", "-o", "a", "--output", "b"}),
            "--output: given more than once (it takes one value)");
  EXPECT_EQ(errorOf({"in", "--goal", "1,2,3", "--goal", "4,5,6"}), "");
}

TEST(CliTable, PositionalArgumentsMissingOrSurplusAreRefused) {
  EXPECT_EQ(errorOf({}), "missing INPUT");
  Targets t;
  cli::Command c = table(t);
  c.options.pop_back();  // without EXTRA... nothing takes a second argument
  std::ostringstream help;
  EXPECT_THROW(
      {
        try {
          cli::parse(c, {"a", "b"}, help);
        } catch (const cli::UsageError& e) {
          EXPECT_STREQ(e.what(), "unexpected argument 'b'");
          throw;
        }
      },
      cli::UsageError);
}

TEST(CliTable, RequiredOptionsAndExclusiveGroups) {
  std::string scenario, csv, to;
  bool all = false;
  std::vector<std::string> topics;
  const cli::Command c{"vpsc-test",
                       "record",
                       "",
                       {cli::text("--to", "HOST:PORT", &to, "where").required(),
                        cli::path("--scenario", "FILE", &scenario, "a scenario").oneOf("source").required(),
                        cli::path("--csv", "FILE", &csv, "a CSV").oneOf("source").required(),
                        cli::list("--topics", "T1,T2", &topics, "these").oneOf("topics"),
                        cli::flag("--all", &all, "every topic").oneOf("topics")}};
  auto error = [&](const std::vector<std::string>& args) -> std::string {
    std::ostringstream help;
    try {
      cli::parse(c, args, help);
    } catch (const cli::UsageError& e) {
      return e.what();
    }
    return "";
  };
  // A sub-command's errors say which one they are about.
  EXPECT_EQ(error({"--csv", "a.csv"}), "record: --to HOST:PORT is required");
  EXPECT_EQ(error({"--to", "h:1"}), "record: give one of --scenario FILE and --csv FILE");
  EXPECT_EQ(error({"--to", "h:1", "--csv", "a", "--scenario", "b"}),
            "record: --scenario and --csv exclude each other");
  EXPECT_EQ(error({"--to", "h:1", "--csv", "a", "--all", "--topics", "x"}),
            "record: --topics and --all exclude each other");
  EXPECT_EQ(error({"--to", "h:1", "--csv", "a", "--all"}), "");
  EXPECT_EQ(error({"--to", "h:1", "--csv", "a", "extra"}), "record: unexpected argument 'extra'");
  // The synopsis shows the groups: one of a required group, at most one of the other.
  const std::string help = flat(cli::help(c));
  EXPECT_NE(
      help.find(
          "usage: vpsc-test record --to HOST:PORT (--scenario FILE | --csv FILE) [--topics T1,T2 | --all]"),
      std::string::npos)
      << help;
  EXPECT_NE(help.find("(not with --csv)"), std::string::npos) << help;
}

TEST(CliTable, HelpStopsTheParseAndListsEveryOptionWithItsRuleAndDefault) {
  bool ran = true;
  std::string wrapped_help;
  const Targets t = parsed({"--rate", "5", "--help", "--rate", "bad"}, &ran, &wrapped_help);
  const std::string help = flat(wrapped_help);
  EXPECT_FALSE(ran);
  EXPECT_EQ(help.rfind("usage: vpsc-test ", 0), 0u) << help;
  EXPECT_NE(help.find("A table with one option of every kind."), std::string::npos);
  for (const char* line : {"--loop ",
                           "play again and again",
                           "--rate R ",
                           "play R times as fast (a number in [0.01, 1000]; default 1)",
                           "--duration S ",
                           "length of the sweep (a number in (0, 3600] s; default 20)",
                           "--start-sequence N ",
                           "(a whole number in [0, 4294967295]; default 0)",
                           "--to HOST:PORT ",
                           "-o, --output FILE ",
                           "the sample size (one of: small, large; default large)",
                           "--topics T1,T2 ",
                           "(comma-separated, each one of: vpsc/mode, vpsc/joint_states)",
                           "--radii R1,R2 ",
                           "(comma-separated numbers in [0.05, 5] m; default 0.4,0.6)",
                           "--goal X,Y,Z ",
                           "(3 comma-separated numbers in [-10, 10] m; may be repeated)",
                           "INPUT ",
                           "the input file",
                           "EXTRA... ",
                           "anything after the input (optional)",
                           "-h, --help "}) {
    EXPECT_NE(help.find(line), std::string::npos) << "'" << line << "' missing from\n" << help;
  }
  // The synopsis: optional options in brackets, a repeated one marked, the positionals.
  EXPECT_NE(help.find("[--goal X,Y,Z]... INPUT [EXTRA...]"), std::string::npos) << help;
  // Long lines wrap at the source width.
  std::istringstream lines(wrapped_help);
  for (std::string line; std::getline(lines, line);) EXPECT_LE(line.size(), 110u) << line;
  EXPECT_EQ(t.rate, 5.0);  // stored before --help; nothing after it
  EXPECT_EQ(parsed({"-h"}, &ran).rate, 1.0);
  EXPECT_FALSE(ran);
}

TEST(CliTable, AnIntegerRangeThatDoesNotFitItsTypeIsAProgrammingError) {
  int32_t small = 0;
  uint16_t port = 0;
  EXPECT_THROW(cli::integer("--n", "N", &small, 0, 4294967295LL, ""), std::logic_error);
  EXPECT_THROW(cli::integer("--port", "N", &port, -1, 100, ""), std::logic_error);
  EXPECT_THROW(cli::integer("--port", "N", &port, 0, 65536, ""), std::logic_error);
  EXPECT_NO_THROW(cli::integer("--port", "N", &port, 0, 65535, ""));
}

TEST(CliTable, ADefaultOutsideTheRangeIsNotShown) {
  double max_fraction = -1.0;  // "not checked"
  const cli::Command c{
      "vpsc-test", "", "", {cli::number("--max-fraction", "F", &max_fraction, 0.0, 1.0, "", "at most F")}};
  EXPECT_EQ(cli::help(c).find("default"), std::string::npos) << cli::help(c);
}

namespace {

struct ProgramTargets {
  std::string file;
  double rate = 1.0;
  long samples = 4000;
};

cli::Program programOf(ProgramTargets& t, const std::string& default_command) {
  return {"vpsc-test",
          "Two sub-commands.",
          {{"vpsc-test",
            "play",
            "Plays FILE.",
            {cli::path("", "FILE", &t.file, "the recording"),
             cli::number("--rate", "R", &t.rate, 0.01, 10.0, "", "speed")}},
           {"vpsc-test",
            "check",
            "Checks.",
            {cli::integer("--samples", "N", &t.samples, 10, 100000, "samples")}}},
          default_command};
}

}  // namespace

TEST(CliProgram, TheFirstArgumentPicksTheSubCommandParsedWithTheRest) {
  ProgramTargets t;
  const cli::Program p = programOf(t, "");
  std::ostringstream help;
  const cli::Command* c = cli::parse(p, {"play", "x.mcap", "--rate", "2"}, help);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->subcommand, "play");
  EXPECT_EQ(t.file, "x.mcap");
  EXPECT_EQ(t.rate, 2.0);
  EXPECT_EQ(help.str(), "");
  // The sub-command's own table: another's option is unknown to it.
  try {
    cli::parse(p, {"play", "x.mcap", "--samples", "20"}, help);
    ADD_FAILURE() << "--samples accepted by play";
  } catch (const cli::UsageError& e) {
    EXPECT_EQ(std::string(e.what()), "play: unknown option '--samples' (valid: --rate, --help)");
  }
}

TEST(CliProgram, MissingAndUnknownCommandsNameTheValidOnes) {
  ProgramTargets t;
  const cli::Program p = programOf(t, "");
  std::ostringstream help;
  auto error = [&](const std::vector<std::string>& args) -> std::string {
    try {
      cli::parse(p, args, help);
    } catch (const cli::UsageError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(error({}), "missing COMMAND (valid: play, check)");
  EXPECT_EQ(error({"ply"}), "unknown command 'ply' (valid: play, check)");
  EXPECT_EQ(error({"--rate", "2"}), "expected a COMMAND before '--rate' (valid: play, check)");
}

TEST(CliProgram, ADefaultCommandTakesArgumentsThatStartWithAnOption) {
  ProgramTargets t;
  const cli::Program p = programOf(t, "check");
  std::ostringstream help;
  const cli::Command* c = cli::parse(p, {"--samples", "20"}, help);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->subcommand, "check");
  EXPECT_EQ(t.samples, 20);
  EXPECT_EQ(cli::parse(p, {}, help)->subcommand, "check");
  EXPECT_THROW(cli::parse(p, {"chek"}, help), cli::UsageError);
}

TEST(CliProgram, HelpOfTheProgramListsEverySubCommandAndASubCommandsHelpOnlyItself) {
  ProgramTargets t;
  const cli::Program p = programOf(t, "");
  std::ostringstream all, one;
  EXPECT_EQ(cli::parse(p, {"--help"}, all), nullptr);
  EXPECT_EQ(all.str().rfind("usage: vpsc-test COMMAND ...", 0), 0u) << all.str();
  for (const char* text : {"Two sub-commands.", "usage: vpsc-test play FILE [--rate R]", "Plays FILE.",
                           "--rate R ", "usage: vpsc-test check [--samples N]", "--samples N "}) {
    EXPECT_NE(flat(all.str()).find(text), std::string::npos) << "'" << text << "' missing from\n"
                                                             << all.str();
  }
  EXPECT_EQ(cli::parse(p, {"check", "-h"}, one), nullptr);
  EXPECT_EQ(one.str(), cli::help(p.commands[1]));
  EXPECT_EQ(one.str().find("play"), std::string::npos);
}

// ---- the components' common options

namespace {

std::vector<char*> argvOf(std::vector<std::string>& args) {
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  return argv;
}

}  // namespace

TEST(NodeCommandLine, CommonOptionsFollowTheComponentsOwn) {
  node::CommonOptions common;
  double duration_s = 0.0;
  const cli::Command own{
      "vpsc-monitor",
      "",
      "Watches.",
      {cli::number("--duration", "S", &duration_s, 0.0, 1e6, "s", "stop after S seconds")}};
  const cli::Command c = node::commandLine(own, node::kUsesPairAndScene, &common);
  std::ostringstream help;
  ASSERT_TRUE(cli::parse(
      c, {"--duration", "5", "--params", "m.yaml", "--pair", "p.yaml", "--scene", "s.yaml"}, help));
  EXPECT_EQ(duration_s, 5.0);
  EXPECT_EQ(common.params_file, "m.yaml");
  EXPECT_EQ(common.pair_file, "p.yaml");
  EXPECT_EQ(common.scene_file, "s.yaml");
  const std::string text = flat(cli::help(c));
  EXPECT_NE(text.find("usage: vpsc-monitor [--duration S] --params FILE [--pair FILE] [--scene FILE]"),
            std::string::npos)
      << text;
  try {
    cli::parse(c, {"--duration", "5"}, help);
    ADD_FAILURE() << "no --params accepted";
  } catch (const cli::UsageError& e) {
    EXPECT_STREQ(e.what(), "--params FILE is required");
  }
}

TEST(NodeCommandLine, AComponentWithoutAPairOrSceneRefusesThem) {
  node::CommonOptions common;
  const cli::Command c = node::commandLine({"vpsc-input-mapper", "", "", {}}, node::kUsesPair, &common);
  std::ostringstream help;
  EXPECT_TRUE(cli::parse(c, {"--params", "m.yaml", "--pair", "p.yaml"}, help));
  EXPECT_THROW(cli::parse(c, {"--params", "m.yaml", "--scene", "s.yaml"}, help), cli::UsageError);
}

TEST(NodeCommandLine, TheTableOverloadParsesOwnAndCommonOptions) {
  bool lockstep = false;
  const cli::Command own{"vpsc-solver", "", "", {cli::flag("--lockstep", &lockstep, "replay")}};
  std::vector<std::string> args = {"vpsc-solver", "--params", "s.yaml", "--lockstep"};
  std::vector<char*> argv = argvOf(args);
  const node::CommonOptions o =
      node::parseCommonOptions(static_cast<int>(argv.size()), argv.data(), own, node::kUsesPairAndScene);
  EXPECT_EQ(o.params_file, "s.yaml");
  EXPECT_TRUE(lockstep);
}
