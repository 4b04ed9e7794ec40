// MCAP writer/reader, the OMG IDL parser and the CDR decoder (components/bag), without DDS.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <iterator>
#include <map>
#include <random>

#include "bag_file.hpp"
#include "known_types.hpp"
#include "mcap.hpp"
#include "omgidl.hpp"

using namespace vpsc::bag;

namespace {

std::string tempPath(const std::string& name) {
  return ::testing::TempDir() + "/vpsc_test_mcap_" + std::to_string(::getpid()) + "_" + name;
}

std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

std::string corrupt(const std::string& name) {
  return std::string(VPSC_TEST_DATA_DIR) + "/bags/corrupt/" + name;
}

/// Expects readMcap(path) to throw with every part of `parts` in its message.
void expectError(const std::string& path, const std::vector<std::string>& parts) {
  try {
    readMcap(path);
    ADD_FAILURE() << path << ": read without error";
  } catch (const McapError& e) {
    for (const std::string& p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
  }
}

constexpr const char* kIdl = R"(
module demo {
  const uint32 N = 3;
  enum Color { RED, GREEN, @value(7) BLUE };
  @final struct Inner { int16 a; double b; };
  @final struct Msg {
    @key string<15> name;
    boolean flag;
    Color color;
    Inner inner[2];
    sequence<uint64, N> counts;
    sequence<string> words;
    float f;
    int8 i8;
  };
  @appendable struct Later { int32 x; };
};
)";

/// XCDR1 little-endian of demo::Msg{"ab", true, BLUE, {{-2, 0.5}, {3, -1.25}}, {1, 2}, {"x"}, 1.5f, -3}.
std::string msgBytes() {
  std::string b("\x00\x01\x00\x00", 4);
  auto align = [&](size_t n) {
    while ((b.size() - 4) % n) b.push_back('\0');
  };
  auto put = [&](const void* p, size_t n) {
    align(n);
    b.append(static_cast<const char*>(p), n);
  };
  auto u32 = [&](uint32_t v) { put(&v, 4); };
  u32(3);
  b += std::string("ab\0", 3);
  b.push_back('\x01');
  u32(7);
  const int16_t a0 = -2, a1 = 3;
  const double b0 = 0.5, b1 = -1.25;
  put(&a0, 2);
  put(&b0, 8);
  put(&a1, 2);
  put(&b1, 8);
  u32(2);
  const uint64_t c0 = 1, c1 = 2;
  put(&c0, 8);
  put(&c1, 8);
  u32(1);
  u32(2);
  b += std::string("x\0", 2);
  const float f = 1.5f;
  put(&f, 4);
  b.push_back('\xfd');
  return b;
}

}  // namespace

TEST(Mcap, Crc32MatchesTheStandardCheckValue) {
  const char* s = "123456789";
  EXPECT_EQ(crc32(reinterpret_cast<const uint8_t*>(s), 9), 0xCBF43926u);
  // Incremental = one shot.
  const uint32_t part = crc32(reinterpret_cast<const uint8_t*>(s), 4);
  EXPECT_EQ(crc32(reinterpret_cast<const uint8_t*>(s) + 4, 5, part), 0xCBF43926u);
}

TEST(Mcap, WriteThenReadRoundTripsEveryRecordAcrossChunks) {
  const std::string path = tempPath("roundtrip.mcap");
  std::mt19937 rng(7);
  std::vector<std::string> payloads;
  {
    McapWriter w(path, "test", 256);  // small chunks: many of them
    const uint16_t s1 = w.addSchema("demo::Msg", "omgidl", kIdl);
    const uint16_t c1 = w.addChannel(s1, "a", "cdr", {{"reliability", "reliable"}});
    const uint16_t c2 = w.addChannel(0, "b", "cdr", {});
    for (int i = 0; i < 200; ++i) {
      std::string p(rng() % 100, '\0');
      for (char& ch : p) ch = static_cast<char>(rng());
      payloads.push_back(p);
      w.write(i % 3 ? c1 : c2, 1000 + i, 500 + i, reinterpret_cast<const uint8_t*>(p.data()), p.size());
    }
    w.close();
  }
  const McapFile f = readMcap(path);
  EXPECT_TRUE(f.has_summary);
  EXPECT_TRUE(f.has_data_end);
  EXPECT_GT(f.chunk_count, 10u);
  EXPECT_EQ(f.library, "test");
  ASSERT_EQ(f.messages.size(), 200u);
  ASSERT_EQ(f.channels.size(), 2u);
  EXPECT_EQ(f.channels.at(1).metadata.at("reliability"), "reliable");
  EXPECT_EQ(f.channels.at(2).schema_id, 0);
  EXPECT_EQ(f.schemas.at(1).data, kIdl);
  for (int i = 0; i < 200; ++i) {
    EXPECT_EQ(f.messages[i].data, payloads[i]);
    EXPECT_EQ(f.messages[i].log_time_ns, 1000u + i);
    EXPECT_EQ(f.messages[i].publish_time_ns, 500u + i);
    EXPECT_EQ(f.messages[i].channel_id, i % 3 ? 1 : 2);
  }
  std::remove(path.c_str());
}

TEST(Mcap, EveryPrefixOfAFileIsReadOrRefusedWithoutACrash) {
  const std::string path = tempPath("prefix.mcap");
  {
    McapWriter w(path, "test", 128);
    const uint16_t c = w.addChannel(0, "t", "cdr", {});
    for (int i = 0; i < 20; ++i) {
      const std::string p(10 + i, 'x');
      w.write(c, i, i, reinterpret_cast<const uint8_t*>(p.data()), p.size());
      if (i % 5 == 4) w.flush();
    }
  }
  const std::string bytes = readAll(path);
  int readable = 0, refused = 0;
  for (size_t n = 0; n <= bytes.size(); ++n) {
    try {
      const McapFile f = parseMcap(bytes.substr(0, n), "prefix");
      EXPECT_LE(f.messages.size(), 20u);
      ++readable;
    } catch (const McapError& e) {
      EXPECT_NE(std::string(e.what()).find("offset"), std::string::npos) << e.what();
      ++refused;
    }
  }
  EXPECT_GT(readable, 5);  // the prefixes that end on a record boundary (flushes, DataEnd, the summary)
  EXPECT_GT(refused, 100);
  std::remove(path.c_str());
}

TEST(Mcap, RandomByteFlipsNeverCrashTheReader) {
  const std::string bytes = readAll(std::string(VPSC_TEST_DATA_DIR) + "/bags/small.mcap");
  ASSERT_GT(bytes.size(), 1000u);
  std::mt19937 rng(11);
  for (int trial = 0; trial < 300; ++trial) {
    std::string b = bytes;
    for (int k = 0; k < 3; ++k) b[rng() % b.size()] = static_cast<char>(rng());
    try {
      parseMcap(b, "flipped");
    } catch (const McapError&) {
    }
  }
}

TEST(Mcap, InterruptedRecordingIsReadUpToItsLastRecord) {
  const McapFile full = readMcap(std::string(VPSC_TEST_DATA_DIR) + "/bags/small.mcap");
  const McapFile cut = readMcap(corrupt("interrupted.mcap"));
  EXPECT_FALSE(cut.has_summary);
  EXPECT_FALSE(cut.has_data_end);
  EXPECT_EQ(cut.messages.size(), full.messages.size());
  EXPECT_EQ(cut.channels.size(), full.channels.size());
}

TEST(Mcap, CorruptedFilesAreRefusedWithTheOffset) {
  expectError(corrupt("not_mcap.mcap"), {"offset 0", "not an MCAP file"});
  expectError(corrupt("truncated.mcap"), {"truncated Chunk record", "at offset", "bytes are left"});
  expectError(corrupt("bad_chunk_crc.mcap"), {"Chunk CRC mismatch"});
  expectError(corrupt("unknown_opcode.mcap"), {"opcode 0x42", "not a record type of MCAP version 0"});
  expectError(corrupt("channel_without_schema.mcap"), {"refers to schema 99", "does not define"});
  expectError(corrupt("no_such_file.mcap"), {"cannot open"});
}

TEST(Mcap, ADirectoryIsRefusedNamingItsPath) {
  // Reading a directory used to escape as the standard library's "basic_filebuf::underflow error reading
  // the file: Is a directory", naming no path and not an McapError (vpsc-bag: exit 1, not 3).
  const std::string dir = std::string(VPSC_TEST_DATA_DIR) + "/bags/corrupt";
  expectError(dir, {dir + ": a directory, not an MCAP file"});
}

TEST(OmgIdl, ParsesAndDecodesEveryConstruct) {
  const idl::Definitions d = idl::Definitions::parse(kIdl, "demo");
  const idl::Type* t = d.find("demo::Msg");
  ASSERT_NE(t, nullptr);
  EXPECT_TRUE(t->members[0].key);
  const std::string b = msgBytes();
  const auto fields = idl::decodeCdr(*t, reinterpret_cast<const uint8_t*>(b.data()), b.size());
  auto value = [&](const std::string& p) {
    const idl::Field* f = idl::findField(fields, p);
    return f ? f->text : std::string("<missing>");
  };
  EXPECT_EQ(value("name"), "ab");
  EXPECT_EQ(value("flag"), "1");
  EXPECT_EQ(value("color"), "BLUE");
  EXPECT_EQ(value("inner[0].a"), "-2");
  EXPECT_EQ(value("inner[0].b"), "0.5");
  EXPECT_EQ(value("inner[1].a"), "3");
  EXPECT_EQ(value("inner[1].b"), "-1.25");
  EXPECT_EQ(value("counts[1]"), "2");
  EXPECT_EQ(value("words[0]"), "x");
  EXPECT_EQ(value("f"), "1.5");
  EXPECT_EQ(value("i8"), "-3");
  EXPECT_EQ(fields.size(), 12u);
}

TEST(OmgIdl, BadBytesAreDecodeErrorsNamingTheField) {
  const idl::Definitions d = idl::Definitions::parse(kIdl, "demo");
  const idl::Type& t = *d.find("demo::Msg");
  const std::string good = msgBytes();
  auto error = [&](const std::string& b) {
    try {
      idl::decodeCdr(t, reinterpret_cast<const uint8_t*>(b.data()), b.size());
    } catch (const idl::DecodeError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error(good.substr(0, 20)).find("the message ends"), std::string::npos);
  std::string big_seq = good;
  big_seq[4 + 40] = 9;  // counts: 9 > its bound 3
  EXPECT_NE(error(big_seq).find("exceeds its bound 3"), std::string::npos) << error(big_seq);
  std::string no_nul = good;
  no_nul[4 + 6] = 'z';
  EXPECT_NE(error(no_nul).find("not NUL-terminated"), std::string::npos);
  std::string xcdr2 = good;
  xcdr2[1] = 0x07;
  EXPECT_NE(error(xcdr2).find("only XCDR1"), std::string::npos);
  EXPECT_NE(error("ab").find("no CDR encapsulation"), std::string::npos);
  const std::string later("\x00\x01\x00\x00\x01\x00\x00\x00", 8);
  try {
    idl::decodeCdr(*d.find("demo::Later"), reinterpret_cast<const uint8_t*>(later.data()), later.size());
    ADD_FAILURE() << "an @appendable type decoded as XCDR1";
  } catch (const idl::DecodeError& e) {
    EXPECT_NE(std::string(e.what()).find("@appendable"), std::string::npos);
  }
}

TEST(OmgIdl, UnsupportedOrBrokenIdlIsAnErrorWithTheLine) {
  auto error = [](const std::string& text) {
    try {
      idl::Definitions::parse(text, "x.idl");
    } catch (const idl::IdlError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(
      error("module m {\n union U switch (long) { case 1: long a; };\n};").find("x.idl: line 2: unions"),
      std::string::npos);
  EXPECT_NE(error("struct S { Missing m; };").find("unknown type 'Missing'"), std::string::npos);
  EXPECT_NE(error("struct S { long a; ").find("not closed"), std::string::npos);
  EXPECT_NE(error("struct S { wstring w; };").find("'wstring' is not supported"), std::string::npos);
  EXPECT_NE(error("struct S { long a[0]; };").find("array size must be a positive integer"),
            std::string::npos);
}

TEST(OmgIdl, TheProjectIdlParsesWithEveryTopicType) {
  const idl::Definitions& d = projectDefinitions();
  for (const char* name :
       {"vpsc_msgs::JointState", "vpsc_msgs::JointCommand", "vpsc_msgs::ViewpointGoal",
        "vpsc_msgs::SolverStatus", "vpsc_msgs::ComponentStep", "vpsc_msgs::OperatorInput"}) {
    const idl::Type* t = d.find(name);
    ASSERT_NE(t, nullptr) << name;
    EXPECT_NE(compiledDescriptor(name), nullptr) << name;
  }
  EXPECT_TRUE(d.find("vpsc_msgs::JointState")->members[0].key);
}

TEST(BagFile, DecodesEveryMessageOfTheRecordedSession) {
  const BagFile bag(std::string(VPSC_TEST_DATA_DIR) + "/bags/box_session.mcap");
  ASSERT_GT(bag.file().messages.size(), 1000u);
  size_t with_stamp = 0;
  for (size_t i = 0; i < bag.file().messages.size(); ++i) {
    const auto fields = bag.decode(i);
    with_stamp += BagFile::stampOf(fields) > 0;
  }
  EXPECT_EQ(with_stamp, bag.file().messages.size());
  const Channel* js = bag.file().channelOf("vpsc/joint_states");
  ASSERT_NE(js, nullptr);
  EXPECT_TRUE(bag.keyed(js->id));
  EXPECT_FALSE(bag.keyed(bag.file().channelOf("vpsc/ee_goal")->id));
}

TEST(BagFile, CountsPerChannelTheMessagesThatDoNotDecode) {
  // What `vpsc-bag info` reports: per channel with a schema, how many of its messages were tried and how
  // many do not decode, with the first one's error; channels without a schema are not in it.
  const std::string path = tempPath("undecodable.mcap");
  std::string bad_bool = msgBytes();
  bad_bool[4 + 4 + 3] = '\x02';  // `flag`, after the key "ab": a boolean byte must be 0 or 1
  const std::string cut = msgBytes().substr(0, 12);
  {
    McapWriter w(path, "test");
    const uint16_t s = w.addSchema("demo::Msg", "omgidl", kIdl);
    const uint16_t a = w.addChannel(s, "a", "cdr", {});
    const uint16_t b = w.addChannel(0, "b", "cdr", {{"dds_type_name", "demo::Msg"}});
    const uint16_t c = w.addChannel(s, "c", "cdr", {});
    for (const std::string& m : {msgBytes(), bad_bool, msgBytes(), cut})
      w.write(a, 1, 1, reinterpret_cast<const uint8_t*>(m.data()), m.size());
    w.write(b, 2, 2, reinterpret_cast<const uint8_t*>(cut.data()), cut.size());
    w.write(c, 3, 3, reinterpret_cast<const uint8_t*>(msgBytes().data()), msgBytes().size());
    w.close();
  }
  const BagFile bag(path);
  const std::map<uint16_t, BagFile::DecodeCheck> checks = bag.checkDecoding();
  ASSERT_EQ(checks.size(), 2u);  // a and c; b has no schema
  const BagFile::DecodeCheck& a = checks.at(1);
  EXPECT_EQ(a.messages, 4u);
  EXPECT_EQ(a.undecodable, 2u);
  EXPECT_NE(a.first_error.find("message 1 on 'a'"), std::string::npos) << a.first_error;
  EXPECT_NE(a.first_error.find("field 'flag': boolean byte 2"), std::string::npos) << a.first_error;
  EXPECT_EQ(checks.at(3).messages, 1u);
  EXPECT_EQ(checks.at(3).undecodable, 0u);
  EXPECT_TRUE(checks.at(3).first_error.empty());
  std::remove(path.c_str());
}
