// idl/vpsc_msgs.idl passes other vendors' IDL compilers: no identifier is an IDL 4 keyword (Fast DDS's
// fastddsgen refused the `component` members), and no member name equals a type name up to case (IDL
// identifiers are case-insensitive to those generators). The Fast DDS subscriber test compiles the IDL with
// fastddsgen itself; the reference MCAP reader test parses it with Foxglove's parser.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "known_types.hpp"
#include "omgidl.hpp"
#include "vpsc/objectives.hpp"
#include "vpsc_msgs.h"

namespace {

using vpsc::bag::idl::Definitions;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

/// The keywords of OMG IDL 4.2 (section 7.2.4, all building blocks), lower case: an identifier may not
/// equal one of them in any case.
const std::set<std::string>& idl4Keywords() {
  static const std::set<std::string> k = {
      "abstract",  "any",         "alias",     "attribute",  "bitfield",   "bitmask",    "bitset",
      "boolean",   "case",        "char",      "component",  "connector",  "const",      "consumes",
      "context",   "custom",      "default",   "double",     "exception",  "emits",      "enum",
      "eventtype", "factory",     "false",     "finder",     "fixed",      "float",      "getraises",
      "getter",    "home",        "import",    "in",         "inout",      "interface",  "local",
      "long",      "manages",     "map",       "mirrorport", "module",     "multiple",   "native",
      "object",    "octet",       "oneway",    "out",        "primarykey", "private",    "port",
      "porttype",  "provides",    "public",    "publishes",  "raises",     "readonly",   "setraises",
      "setter",    "sequence",    "short",     "string",     "struct",     "supports",   "switch",
      "true",      "truncatable", "typedef",   "typeid",     "typename",   "typeprefix", "unsigned",
      "union",     "uses",        "valuebase", "valuetype",  "void",       "wchar",      "wstring",
      "int8",      "uint8",       "int16",     "int32",      "int64",      "uint16",     "uint32",
      "uint64"};
  return k;
}

std::string shortName(const std::string& qualified) {
  const size_t p = qualified.rfind("::");
  return p == std::string::npos ? qualified : qualified.substr(p + 2);
}

/// Every identifier the IDL text declares that another vendor's compiler would refuse, as readable lines.
std::vector<std::string> portabilityProblems(const std::string& text) {
  const Definitions defs = Definitions::parse(text, "the IDL under test");
  std::vector<std::string> problems;
  auto keyword = [&](const std::string& what, const std::string& name) {
    if (idl4Keywords().count(lower(name))) problems.push_back(what + " is an IDL 4 keyword");
  };
  // Members come from the parser (it resolves them); the names it does not keep -- modules, enums wherever
  // they are used or not, enumerators, typedefs, constants -- from the text, comments removed first.
  const std::string code = std::regex_replace(std::regex_replace(text, std::regex(R"(/\*[\s\S]*?\*/)"), " "),
                                              std::regex(R"(//[^\n]*)"), "");
  auto declared = [&](const char* pattern, const char* what, std::set<std::string>* names) {
    const std::regex re(pattern);
    for (auto it = std::sregex_iterator(code.begin(), code.end(), re); it != std::sregex_iterator(); ++it) {
      const std::string name = (*it)[1].str();
      keyword(std::string(what) + " " + name, name);
      if (names) names->insert(lower(name));
    }
  };
  std::set<std::string> type_names;  // lower case, unqualified
  const char* const id = "([A-Za-z_][A-Za-z0-9_]*)";
  declared((std::string(R"(\bmodule\s+)") + id).c_str(), "module", nullptr);
  declared((std::string(R"(\bstruct\s+)") + id).c_str(), "struct", &type_names);
  declared((std::string(R"(\benum\s+)") + id).c_str(), "enum", &type_names);
  declared((std::string(R"(\btypedef\b[^;]*?)") + id + R"(\s*(\[[^;]*)?;)").c_str(), "typedef", &type_names);
  declared((std::string(R"(\bconst\s+[A-Za-z_][A-Za-z0-9_:]*\s+)") + id + R"(\s*=)").c_str(), "constant",
           nullptr);
  const std::regex enum_body(R"(\benum\s+([A-Za-z_][A-Za-z0-9_]*)\s*\{([^}]*)\})");
  for (auto it = std::sregex_iterator(code.begin(), code.end(), enum_body); it != std::sregex_iterator();
       ++it) {
    const std::string body = std::regex_replace((*it)[2].str(), std::regex(R"(@[A-Za-z_]+(\([^)]*\))?)"), "");
    const std::regex enumerator(R"(([A-Za-z_][A-Za-z0-9_]*))");
    for (auto e = std::sregex_iterator(body.begin(), body.end(), enumerator); e != std::sregex_iterator();
         ++e)
      keyword("enumerator " + (*it)[1].str() + "." + (*e)[1].str(), (*e)[1].str());
  }
  for (const std::string& qualified : defs.structNames()) {
    for (const auto& m : defs.find(qualified)->members)
      keyword("member " + shortName(qualified) + "." + m.name, m.name);
  }
  for (const std::string& qualified : defs.structNames()) {
    for (const auto& m : defs.find(qualified)->members) {
      if (type_names.count(lower(m.name)))
        problems.push_back("member " + shortName(qualified) + "." + m.name +
                           " equals a type name up to case");
    }
  }
  return problems;
}

TEST(ProjectIdl, NoIdentifierIsAnIdl4KeywordOrATypeNameUpToCase) {
  const std::vector<std::string> problems = portabilityProblems(vpsc::bag::projectIdlText());
  std::string all;
  for (const std::string& p : problems) all += "\n  " + p;
  EXPECT_TRUE(problems.empty()) << "idl/vpsc_msgs.idl:" << all;
}

TEST(ProjectIdl, TheCheckFindsKeywordsInEveryPositionAndCaseCollisions) {
  const std::string text = R"(
    module vpsc_msgs {
      const uint32 PORT = 1;  // a keyword in upper case is still one
      enum Level { LOCAL, FINE };
      enum Home { A };  /* declared, never used: still refused.  const uint32 MAP = 2;  (commented out) */
      typedef sequence<double, 3> Any3;
      typedef sequence<double, 3> home_pose;
      typedef double Public[2];
      @final struct Time { int32 sec; };
      @final struct Status {
        @key string<47> component;
        Time time;
        sequence<Level, 4> level;
      };
    };)";
  const std::vector<std::string> problems = portabilityProblems(text);
  const std::vector<std::string> expected = {
      "member Status.component is an IDL 4 keyword",
      "enumerator Level.LOCAL is an IDL 4 keyword",
      "constant PORT is an IDL 4 keyword",
      "enum Home is an IDL 4 keyword",
      "typedef Public is an IDL 4 keyword",
      "member Status.time equals a type name up to case",
      "member Status.level equals a type name up to case",
  };
  for (const std::string& e : expected) {
    EXPECT_NE(std::find(problems.begin(), problems.end(), e), problems.end()) << "not reported: " << e;
  }
  EXPECT_EQ(problems.size(), expected.size());
}

// The solver's fixed-capacity camera posture must hold every posture the message can carry.
static_assert(vpsc::CameraPosture::MaxRowsAtCompileTime == vpsc_msgs_MAX_CAMERA_POSTURE_JOINTS,
              "vpsc::CameraPosture (solver/include/vpsc/objectives.hpp) and the IDL's MAX_CAMERA_POSTURE_JOINTS "
              "must agree");

TEST(ProjectIdl, EverySequenceBoundIsOneOfTheIdlConstantsTheCodeUses) {
  // The constants idlc gives C++ (vpsc_msgs_MAX_*) are the bounds of the sequences the code fills: a bound
  // written as a number in the IDL, or a constant changed without the sequences, shows here.
  const Definitions& defs = vpsc::bag::projectDefinitions();
  struct Bound {
    const char* type;
    const char* member;
    uint32_t bound;
  };
  const Bound bounds[] = {
      {"JointState", "name", vpsc_msgs_MAX_JOINTS},
      {"JointState", "position", vpsc_msgs_MAX_JOINTS},
      {"JointState", "velocity", vpsc_msgs_MAX_JOINTS},
      {"JointState", "effort", vpsc_msgs_MAX_JOINTS},
      {"JointCommand", "name", vpsc_msgs_MAX_JOINTS},
      {"JointCommand", "position", vpsc_msgs_MAX_JOINTS},
      {"JointCommand", "velocity", vpsc_msgs_MAX_JOINTS},
      {"ViewpointGoal", "camera_posture_goal", vpsc_msgs_MAX_CAMERA_POSTURE_JOINTS},
      {"ViewpointGoal", "weights", vpsc_msgs_MAX_OBJECTIVES},
      {"SolverStatus", "objectives", vpsc_msgs_MAX_OBJECTIVES},
      {"ComponentStep", "inputs", vpsc_msgs_MAX_STEP_INPUTS},
  };
  size_t bounded_sequences = 0;
  for (const std::string& name : defs.structNames()) {
    for (const auto& m : defs.find(name)->members) {
      if (m.type->kind == vpsc::bag::idl::Kind::kSequence && m.type->bound > 0) ++bounded_sequences;
    }
  }
  EXPECT_EQ(bounded_sequences, std::size(bounds)) << "a bounded sequence is missing from this list";
  for (const Bound& b : bounds) {
    const auto* type = defs.find(std::string("vpsc_msgs::") + b.type);
    ASSERT_NE(type, nullptr) << b.type;
    const auto member = std::find_if(type->members.begin(), type->members.end(),
                                     [&](const auto& m) { return m.name == b.member; });
    ASSERT_NE(member, type->members.end()) << b.type << "." << b.member;
    ASSERT_EQ(member->type->kind, vpsc::bag::idl::Kind::kSequence) << b.type << "." << b.member;
    EXPECT_EQ(member->type->bound, b.bound) << b.type << "." << b.member;
  }
  // The sequences are declared with the constants, not numbers.
  const std::string& text = vpsc::bag::projectIdlText();
  const std::regex numeric_bound(R"(sequence<[^;]*,\s*[0-9]+\s*>)");
  EXPECT_FALSE(std::regex_search(text, numeric_bound)) << "a sequence bound written as a number in the IDL";
}

}  // namespace
