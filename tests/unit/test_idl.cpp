// idl/vpsc_msgs.idl passes other vendors' IDL compilers: no identifier is an IDL 4 keyword (Fast DDS's
// fastddsgen refused the `component` members), and no member name equals a type name up to case (IDL
// identifiers are case-insensitive to those generators). The Fast DDS subscriber test compiles the IDL with
// fastddsgen itself; the reference MCAP reader test parses it with Foxglove's parser.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <functional>
#include <random>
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
static_assert(
    vpsc::CameraPosture::MaxRowsAtCompileTime == vpsc_msgs_MAX_CAMERA_POSTURE_JOINTS,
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

// ---- decodeValue: the Value tree (and decodeCdr, which flattens the same walk) ----

namespace {

namespace idl = vpsc::bag::idl;
using Kind = idl::Value::Kind;

// Every kind the decoder reads, nested structs, a bounded sequence of structs, a typedef of a 2-D array, 2-D
// arrays, and the byte strings (sequence<octet>, uint8[3], sequence<int8>, a sequence of a typedef of uint8,
// a 2-D uint8 array: one byte string per innermost row).
constexpr const char* kAllKindsIdl = R"(
module t {
  const uint32 TRAIL_MAX = 3;
  enum Mode { @value(2) SLOW, FAST };
  typedef double Mat2[2][2];
  typedef uint8 Byte;
  @final struct Point { double x; double y; };
  @final struct Inner { int16 id; Point at; sequence<Point, TRAIL_MAX> trail; };
  @final struct All {
    boolean b; octet o; char c; int8 i8; uint8 u8; int16 i16; uint16 u16; int32 i32; uint32 u32;
    int64 i64; uint64 u64; float f; double d; string s; string<4> short_text; Mode mode;
    Inner inner; Mat2 m; int32 grid[2][3]; sequence<Inner> inners; sequence<octet> blob;
    uint8 fixed_bytes[3]; sequence<int8> signed_bytes; sequence<Byte> aliased; uint8 planes[2][2];
    sequence<string> words;
  };
  @final struct Image { uint32 width; uint32 height; string encoding; sequence<uint8> data; };
};
)";

/// XCDR1 little-endian bytes written by hand, independently of the decoder: alignment relative to the byte
/// after the 4-byte header.
class Bytes {
 public:
  template <typename T>
  Bytes& put(T v) {
    while ((b_.size() - 4) % sizeof(T) != 0) b_.push_back('\0');
    char raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    b_.append(raw, sizeof(T));
    return *this;
  }
  Bytes& str(const std::string& s) {
    put<uint32_t>(static_cast<uint32_t>(s.size() + 1));
    b_.append(s);
    b_.push_back('\0');
    return *this;
  }
  Bytes& raw(const std::string& bytes) {
    b_.append(bytes);
    return *this;
  }
  const std::string& bytes() const { return b_; }

 private:
  std::string b_{"\x00\x01\x00\x00", 4};
};

Bytes& putInner(Bytes& b, int16_t id, double x, double y,
                const std::vector<std::pair<double, double>>& trail) {
  b.put<int16_t>(id).put(x).put(y).put<uint32_t>(static_cast<uint32_t>(trail.size()));
  for (const auto& [tx, ty] : trail) b.put(tx).put(ty);
  return b;
}

/// An All with every member set to a value that tells it apart (negative signed, above-int range unsigned,
/// odd-length strings before 8-byte members: alignment).
std::string allKindsBytes() {
  Bytes b;
  b.put<uint8_t>(1).put<uint8_t>(0xfe).put<char>('q').put<int8_t>(-5).put<uint8_t>(200);
  b.put<int16_t>(-300).put<uint16_t>(60000).put<int32_t>(-70000).put<uint32_t>(4000000000u);
  b.put<int64_t>(-5000000000ll).put<uint64_t>(18000000000000000000ull).put(1.5f).put(-0.1);
  b.str("abc").str("four").put<int32_t>(3);                              // mode FAST = 3
  putInner(b, -7, 0.25, -0.5, {{1, 2}, {3, 4}});                         // inner
  b.put(11.0).put(12.0).put(21.0).put(22.0);                             // m[2][2]
  for (int32_t i = 0; i < 6; ++i) b.put<int32_t>(10 * (i / 3) + i % 3);  // grid[r][c] = 10 r + c
  b.put<uint32_t>(2);                                                    // inners
  putInner(b, 1, 5, 6, {});
  putInner(b, 2, 7, 8, {{9, 10}});
  b.put<uint32_t>(4).raw(std::string("\x00\xff\x10\x7f", 4));  // blob
  b.raw(std::string("\x01\x02\x03", 3));                       // fixed_bytes
  b.put<uint32_t>(2).raw(std::string("\xff\x80", 2));          // signed_bytes: -1, -128
  b.put<uint32_t>(1).raw("A");                                 // aliased
  b.raw(std::string("\x0a\x0b\x0c\x0d", 4));                   // planes[2][2]
  b.put<uint32_t>(2).str("x").str("yz");                       // words
  return b.bytes();
}

const idl::Definitions& allKindsDefinitions() {
  static const idl::Definitions d = idl::Definitions::parse(kAllKindsIdl, "all-kinds test IDL");
  return d;
}

idl::Value decodeAll(const std::string& b) {
  return idl::decodeValue(*allKindsDefinitions().find("t::All"), reinterpret_cast<const uint8_t*>(b.data()),
                          b.size());
}

std::string decodeError(const idl::Type& t, const std::string& b, bool flat) {
  try {
    const auto* p = reinterpret_cast<const uint8_t*>(b.data());
    if (flat)
      idl::decodeCdr(t, p, b.size());
    else
      idl::decodeValue(t, p, b.size());
  } catch (const idl::DecodeError& e) {
    return e.what();
  }
  return "no error";
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const idl::DecodeError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(DecodeValue, EveryKindDecodesToItsValueKind) {
  const idl::Value v = decodeAll(allKindsBytes());
  ASSERT_EQ(v.kind, Kind::kStruct);
  EXPECT_EQ(v["b"].kind, Kind::kBool);
  EXPECT_TRUE(v["b"].boolean);
  EXPECT_EQ(v["o"].kind, Kind::kUInt);
  EXPECT_EQ(v["o"].uint_value, 0xfeu);
  EXPECT_EQ(v["c"].uint_value, static_cast<uint64_t>('q'));
  EXPECT_EQ(v["i8"].kind, Kind::kInt);
  EXPECT_EQ(v["i8"].int_value, -5);
  EXPECT_EQ(v["u8"].uint_value, 200u);
  EXPECT_EQ(v["i16"].int_value, -300);
  EXPECT_EQ(v["u16"].uint_value, 60000u);
  EXPECT_EQ(v["i32"].int_value, -70000);
  EXPECT_EQ(v["u32"].uint_value, 4000000000u);
  EXPECT_EQ(v["i64"].int_value, -5000000000ll);
  EXPECT_EQ(v["u64"].kind, Kind::kUInt);
  EXPECT_EQ(v["u64"].uint_value, 18000000000000000000ull);
  EXPECT_EQ(v["f"].kind, Kind::kFloat);
  EXPECT_EQ(v["f"].float_value, 1.5);
  EXPECT_EQ(v["d"].float_value, -0.1);
  EXPECT_EQ(v["s"].kind, Kind::kString);
  EXPECT_EQ(v["s"].str(), "abc");
  EXPECT_EQ(v["short_text"].str(), "four");
  EXPECT_EQ(v["mode"].kind, Kind::kEnum);
  EXPECT_EQ(v["mode"].str(), "FAST");  // the enumerator after @value(2): 3
  EXPECT_EQ(v["mode"].int_value, 3);
  EXPECT_EQ(v["mode"].number(), 3.0);
  EXPECT_EQ(v["b"].number(), 1.0);
  EXPECT_EQ(v["i64"].number(), -5e9);
  // Members keep their declaration order.
  ASSERT_EQ(v.members.size(), 26u);
  EXPECT_EQ(v.members.front().first, "b");
  EXPECT_EQ(v.members.back().first, "words");
}

TEST(DecodeValue, NestedStructsArraysAndSequencesOfStructs) {
  const idl::Value v = decodeAll(allKindsBytes());
  const idl::Value& inner = v["inner"];
  EXPECT_EQ(inner["id"].int_value, -7);
  EXPECT_EQ(inner["at"]["x"].number(), 0.25);
  EXPECT_EQ(inner["at"]["y"].number(), -0.5);
  ASSERT_EQ(inner["trail"].kind, Kind::kArray);
  ASSERT_EQ(inner["trail"].size(), 2u);
  EXPECT_EQ(inner["trail"].at(1)["x"].number(), 3.0);
  EXPECT_EQ(inner["trail"].at(1)["y"].number(), 4.0);
  // A typedef of a 2-D array and a 2-D member array: arrays of arrays, outer index first.
  ASSERT_EQ(v["m"].size(), 2u);
  EXPECT_EQ(v["m"].at(0).at(1).number(), 12.0);
  EXPECT_EQ(v["m"].at(1).at(0).number(), 21.0);
  ASSERT_EQ(v["grid"].size(), 2u);
  for (size_t r = 0; r < 2; ++r) {
    ASSERT_EQ(v["grid"].at(r).size(), 3u);
    for (size_t c = 0; c < 3; ++c)
      EXPECT_EQ(v["grid"].at(r).at(c).int_value, static_cast<int64_t>(10 * r + c));
  }
  const idl::Value& inners = v["inners"];
  ASSERT_EQ(inners.size(), 2u);
  EXPECT_EQ(inners.at(0)["id"].int_value, 1);
  EXPECT_EQ(inners.at(0)["trail"].size(), 0u);  // an empty sequence of structs
  EXPECT_EQ(inners.at(1)["at"]["y"].number(), 8.0);
  EXPECT_EQ(inners.at(1)["trail"].at(0)["y"].number(), 10.0);
  ASSERT_EQ(v["words"].size(), 2u);
  EXPECT_EQ(v["words"].at(1).str(), "yz");
}

TEST(DecodeValue, ByteSequencesAndArraysAreOneByteString) {
  const idl::Value v = decodeAll(allKindsBytes());
  EXPECT_EQ(v["blob"].kind, Kind::kBytes);
  EXPECT_EQ(v["blob"].str(), std::string("\x00\xff\x10\x7f", 4));
  EXPECT_TRUE(v["blob"].elements.empty());
  EXPECT_EQ(v["fixed_bytes"].kind, Kind::kBytes);
  EXPECT_EQ(v["fixed_bytes"].str(), "\x01\x02\x03");
  EXPECT_EQ(v["signed_bytes"].kind, Kind::kBytes);
  EXPECT_EQ(v["signed_bytes"].str(), "\xff\x80");
  EXPECT_EQ(v["aliased"].kind, Kind::kBytes);  // sequence<Byte>, Byte a typedef of uint8
  EXPECT_EQ(v["aliased"].str(), "A");
  ASSERT_EQ(v["planes"].kind, Kind::kArray);  // uint8 planes[2][2]: two rows, each one byte string
  ASSERT_EQ(v["planes"].size(), 2u);
  EXPECT_EQ(v["planes"].at(1).kind, Kind::kBytes);
  EXPECT_EQ(v["planes"].at(1).str(), "\x0c\x0d");
}

TEST(DecodeValue, AnImageOfHdSizeIsOneByteStringOfItsPixels) {
  const uint32_t width = 1280, height = 720;
  std::string pixels(size_t{width} * height * 3, '\0');
  std::mt19937 rng(20);
  for (char& p : pixels) p = static_cast<char>(rng());
  Bytes b;
  b.put(width).put(height).str("rgb8").put<uint32_t>(static_cast<uint32_t>(pixels.size())).raw(pixels);
  const std::string& bytes = b.bytes();
  const idl::Value v = idl::decodeValue(*allKindsDefinitions().find("t::Image"),
                                        reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size());
  EXPECT_EQ(v["width"].number(), 1280.0);
  EXPECT_EQ(v["encoding"].str(), "rgb8");
  ASSERT_EQ(v["data"].kind, Kind::kBytes);
  EXPECT_TRUE(v["data"].elements.empty());  // no per-byte Values
  EXPECT_EQ(v["data"].size(), pixels.size());
  EXPECT_TRUE(v["data"].str() == pixels);
}

TEST(DecodeValue, DecodeCdrIsTheFlattenedTreeOfTheSameWalk) {
  const std::string b = allKindsBytes();
  const idl::Type& t = *allKindsDefinitions().find("t::All");
  const auto fields = idl::decodeCdr(t, reinterpret_cast<const uint8_t*>(b.data()), b.size());
  auto text = [&](const std::string& path) {
    const idl::Field* f = idl::findField(fields, path);
    return f ? f->text : std::string("<missing>");
  };
  EXPECT_EQ(text("b"), "1");
  EXPECT_EQ(text("o"), "254");
  EXPECT_EQ(text("i8"), "-5");
  EXPECT_EQ(text("u64"), "18000000000000000000");
  EXPECT_EQ(text("f"), "1.5");
  EXPECT_EQ(text("d"), "-0.10000000000000001");  // 17 significant digits
  EXPECT_EQ(text("mode"), "FAST");
  EXPECT_EQ(text("inner.trail[1].y"), "4");
  EXPECT_EQ(text("m[1][0]"), "21");
  EXPECT_EQ(text("grid[1][2]"), "12");
  EXPECT_EQ(text("inners[1].trail[0].x"), "9");
  // Byte strings: one field per byte, int8 signed.
  EXPECT_EQ(text("blob[1]"), "255");
  EXPECT_EQ(text("fixed_bytes[2]"), "3");
  EXPECT_EQ(text("signed_bytes[0]"), "-1");
  EXPECT_EQ(text("signed_bytes[1]"), "-128");
  EXPECT_EQ(text("aliased[0]"), "65");
  EXPECT_EQ(text("planes[1][0]"), "12");
  EXPECT_EQ(text("words[1]"), "yz");
  // 16 scalars; inner: id, at 2, trail 2 x 2; m 4; grid 6; inners: 3, 3 + 1 x 2; blob 4; fixed_bytes 3;
  // signed_bytes 2; aliased 1; planes 4; words 2.
  EXPECT_EQ(fields.size(), 16u + 7 + 4 + 6 + 8 + 4 + 3 + 2 + 1 + 4 + 2);
  // Every prefix of the message: both outputs refuse it with the same error, or both accept it.
  for (size_t n = 0; n < b.size(); ++n) {
    const std::string prefix = b.substr(0, n);
    EXPECT_EQ(decodeError(t, prefix, true), decodeError(t, prefix, false)) << n << " bytes";
  }
}

TEST(DecodeValue, BoundsAndTruncationErrorsNameTheField) {
  const idl::Type& t = *allKindsDefinitions().find("t::All");
  auto error = [&](const std::string& b) { return decodeError(t, b, false); };
  EXPECT_EQ(error(allKindsBytes()), "no error");
  {
    // inner.trail of 4 points: beyond its bound TRAIL_MAX = 3.
    Bytes b;
    b.put<uint8_t>(1).put<uint8_t>(0).put<char>('a').put<int8_t>(0).put<uint8_t>(0).put<int16_t>(0);
    b.put<uint16_t>(0).put<int32_t>(0).put<uint32_t>(0).put<int64_t>(0).put<uint64_t>(0).put(0.f).put(0.0);
    b.str("").str("").put<int32_t>(2);
    putInner(b, 0, 0, 0, {{0, 0}, {0, 0}, {0, 0}, {0, 0}});
    const std::string e = error(b.bytes());
    EXPECT_NE(e.find("field 'inner.trail': sequence length of 4 exceeds its bound 3"), std::string::npos)
        << e;
  }
  {
    // short_text of 5 characters: string<4> holds 4 and the NUL.
    Bytes b;
    b.put<uint8_t>(1).put<uint8_t>(0).put<char>('a').put<int8_t>(0).put<uint8_t>(0).put<int16_t>(0);
    b.put<uint16_t>(0).put<int32_t>(0).put<uint32_t>(0).put<int64_t>(0).put<uint64_t>(0).put(0.f).put(0.0);
    b.str("").str("fives");
    const std::string e = error(b.bytes());
    EXPECT_NE(e.find("field 'short_text': string length of 6 exceeds its bound 5"), std::string::npos) << e;
  }
  {
    // mode 7: no such enumerator.
    Bytes b;
    b.put<uint8_t>(1).put<uint8_t>(0).put<char>('a').put<int8_t>(0).put<uint8_t>(0).put<int16_t>(0);
    b.put<uint16_t>(0).put<int32_t>(0).put<uint32_t>(0).put<int64_t>(0).put<uint64_t>(0).put(0.f).put(0.0);
    b.str("").str("").put<int32_t>(7);
    const std::string e = error(b.bytes());
    EXPECT_NE(e.find("field 'mode': value 7 is not an enumerator of t::Mode"), std::string::npos) << e;
  }
  // The message ending inside a fixed byte array names the first missing byte, as element-wise reading does.
  const std::string good = allKindsBytes();
  const size_t fixed_at = good.find(std::string("\x01\x02\x03", 3));
  ASSERT_NE(fixed_at, std::string::npos);
  const std::string e = error(good.substr(0, fixed_at + 1));
  EXPECT_NE(e.find("offset " + std::to_string(fixed_at + 1) + ", field 'fixed_bytes[1]': needs 1 bytes"),
            std::string::npos)
      << e;
  // A blob count beyond the bytes left.
  const size_t blob_at = good.find(std::string("\x04\x00\x00\x00\x00\xff\x10\x7f", 8));
  ASSERT_NE(blob_at, std::string::npos);
  std::string big_blob = good;
  big_blob[blob_at + 3] = 0x10;  // 268435460 bytes
  EXPECT_NE(error(big_blob).find("field 'blob': sequence length of 268435460 does not fit"),
            std::string::npos)
      << error(big_blob);
}

TEST(DecodeValue, AccessorErrorsNameTheMemberAndWhatThereIs) {
  const idl::Value v = decodeAll(allKindsBytes());
  const std::string missing = errorOf([&] { (void)v["inner"]["postion"]; });
  EXPECT_NE(missing.find("no member 'postion'"), std::string::npos) << missing;
  EXPECT_NE(missing.find("its members: id, at, trail"), std::string::npos) << missing;
  const std::string not_struct = errorOf([&] { (void)v["s"]["x"]; });
  EXPECT_NE(not_struct.find("member 'x' of a string"), std::string::npos) << not_struct;
  const std::string range = errorOf([&] { (void)v["words"].at(2); });
  EXPECT_NE(range.find("element 2 is out of range: the array has 2 elements"), std::string::npos) << range;
  const std::string bytes_at = errorOf([&] { (void)v["blob"].at(0); });
  EXPECT_NE(bytes_at.find("element 0 of a byte string"), std::string::npos) << bytes_at;
  const std::string not_number = errorOf([&] { (void)v["s"].number(); });
  EXPECT_NE(not_number.find("not a number: a string"), std::string::npos) << not_number;
  const std::string not_string = errorOf([&] { (void)v["inner"].str(); });
  EXPECT_NE(not_string.find("not a string: a struct"), std::string::npos) << not_string;
}
