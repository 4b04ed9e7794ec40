// The Foxglove messages' CDR encoder against the schema it is published with: foxgloveSchemaIdl() parses with
// the project's own OMG IDL parser, and every encode() decodes back through decodeValue with that schema,
// field by field (tests/foxglove-check/schemas_check.mjs checks the same IDL against Foxglove's own schema
// definitions and parser). Values are chosen so a field read from the wrong place cannot match: distinct
// numbers, odd-length strings before 8-byte members (alignment), empty and non-empty sequences, every
// enumerator.
#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "foxglove_messages.hpp"
#include "omgidl.hpp"

namespace {

namespace fg = vpsc::foxglove;
namespace idl = vpsc::bag::idl;

const idl::Definitions& schema() {
  static const idl::Definitions d = idl::Definitions::parse(fg::foxgloveSchemaIdl(), "foxglove_schemas.idl");
  return d;
}

/// The message decoded with its schema; also checks that the decoder needs every byte the encoder wrote
/// (the encoder writes no padding after the last member, so one byte less must fail).
idl::Value decode(const char* schema_name, const std::string& bytes) {
  const idl::Type* t = schema().find(schema_name);
  if (t == nullptr) throw std::runtime_error(std::string("no type ") + schema_name + " in the schema");
  const auto* p = reinterpret_cast<const uint8_t*>(bytes.data());
  EXPECT_THROW(idl::decodeValue(*t, p, bytes.size() - 1), idl::DecodeError) << schema_name;
  return idl::decodeValue(*t, p, bytes.size());
}

// Field-by-field comparisons; `what` names the field in failures.
void expectTime(const idl::Value& v, const fg::Time& t, const std::string& what) {
  EXPECT_EQ(v["sec"].uint_value, t.sec) << what;
  EXPECT_EQ(v["nsec"].uint_value, t.nsec) << what;
}
void expectXyz(const idl::Value& v, double x, double y, double z, const std::string& what) {
  EXPECT_EQ(v["x"].number(), x) << what;
  EXPECT_EQ(v["y"].number(), y) << what;
  EXPECT_EQ(v["z"].number(), z) << what;
}
void expectVector(const idl::Value& v, const fg::Vector3& e, const std::string& what) {
  expectXyz(v, e.x, e.y, e.z, what);
}
void expectPoint(const idl::Value& v, const fg::Point3& e, const std::string& what) {
  expectXyz(v, e.x, e.y, e.z, what);
}
void expectQuaternion(const idl::Value& v, const fg::Quaternion& q, const std::string& what) {
  expectXyz(v, q.x, q.y, q.z, what);
  EXPECT_EQ(v["w"].number(), q.w) << what;
}
void expectPose(const idl::Value& v, const fg::Pose& p, const std::string& what) {
  expectVector(v["position"], p.position, what + ".position");
  expectQuaternion(v["orientation"], p.orientation, what + ".orientation");
}
void expectColor(const idl::Value& v, const fg::Color& c, const std::string& what) {
  EXPECT_EQ(v["r"].number(), c.r) << what;
  EXPECT_EQ(v["g"].number(), c.g) << what;
  EXPECT_EQ(v["b"].number(), c.b) << what;
  EXPECT_EQ(v["a"].number(), c.a) << what;
}
void expectColors(const idl::Value& v, const std::vector<fg::Color>& c, const std::string& what) {
  ASSERT_EQ(v.size(), c.size()) << what;
  for (size_t i = 0; i < c.size(); ++i) expectColor(v.at(i), c[i], what + "[" + std::to_string(i) + "]");
}
void expectPoints(const idl::Value& v, const std::vector<fg::Point3>& p, const std::string& what) {
  ASSERT_EQ(v.size(), p.size()) << what;
  for (size_t i = 0; i < p.size(); ++i) expectPoint(v.at(i), p[i], what + "[" + std::to_string(i) + "]");
}
void expectIndices(const idl::Value& v, const std::vector<uint32_t>& idx, const std::string& what) {
  ASSERT_EQ(v.size(), idx.size()) << what;
  for (size_t i = 0; i < idx.size(); ++i) EXPECT_EQ(v.at(i).uint_value, idx[i]) << what << "[" << i << "]";
}

// Distinct values from a counter: every number a message carries is different, so a field decoded from
// another field's bytes fails.
struct Counter {
  double next = 0.5;
  double operator()() { return next += 1.25; }
  fg::Vector3 vector() { return {(*this)(), (*this)(), (*this)()}; }
  fg::Point3 point() { return {(*this)(), (*this)(), (*this)()}; }
  fg::Quaternion quaternion() { return {(*this)(), (*this)(), (*this)(), (*this)()}; }
  fg::Pose pose() { return {vector(), quaternion()}; }
  fg::Color color() { return {(*this)(), (*this)(), (*this)(), (*this)()}; }
};

}  // namespace

TEST(FoxgloveSchemaIdl, ParsesWithTheProjectParserWithEveryEncodedType) {
  for (const char* name : {fg::kFrameTransformsSchema, fg::kSceneUpdateSchema, fg::kCompressedImageSchema,
                           fg::kCameraCalibrationSchema, fg::kLogSchema, fg::kStringSchema}) {
    const idl::Type* t = schema().find(name);
    ASSERT_NE(t, nullptr) << name;
    EXPECT_EQ(t->kind, idl::Kind::kStruct) << name;
    EXPECT_EQ(t->extensibility, "final") << name;  // XCDR1, what the encoder writes
  }
  // Every struct of the schema is @final (nested ones too: a non-final member type would not decode).
  for (const std::string& name : schema().structNames())
    EXPECT_EQ(schema().find(name)->extensibility, "final") << name;
  // The enums with Foxglove's documented values.
  auto enumerators = [](const char* name) {
    const idl::Type* t = schema().find(name);
    return t == nullptr ? std::vector<std::pair<std::string, int64_t>>{} : t->enumerators;
  };
  using E = std::vector<std::pair<std::string, int64_t>>;
  EXPECT_EQ(enumerators("foxglove::LineType"), (E{{"LINE_STRIP", 0}, {"LINE_LOOP", 1}, {"LINE_LIST", 2}}));
  EXPECT_EQ(enumerators("foxglove::SceneEntityDeletionType"), (E{{"MATCHING_ID", 0}, {"ALL", 1}}));
  EXPECT_EQ(enumerators("foxglove::LogLevel"),
            (E{{"UNKNOWN", 0}, {"DEBUG", 1}, {"INFO", 2}, {"WARNING", 3}, {"ERROR", 4}, {"FATAL", 5}}));
}

TEST(FoxgloveMessages, FrameTransformsHaveTheXcdr1LayoutByteForByte) {
  // Written out by hand: a string of odd length ("bcd" + NUL = 4 bytes, ending at body offset 28) before the
  // doubles, so the translation starts after 4 bytes of padding, at body offset 32.
  fg::FrameTransforms m;
  m.transforms.push_back({{7, 9}, "a", "bcd", {1, 2, 3}, {0, 0, 0, 1}});
  std::string expected("\x00\x01\x00\x00", 4);
  auto u32 = [&](uint32_t v) { expected.append(reinterpret_cast<const char*>(&v), 4); };
  auto f64 = [&](double v) { expected.append(reinterpret_cast<const char*>(&v), 8); };
  u32(1);                                        // body 0: transforms count
  u32(7);                                        // 4: timestamp.sec
  u32(9);                                        // 8: timestamp.nsec
  u32(2);                                        // 12: parent_frame_id length, NUL included
  expected.append("a\0", 2);                     // 16
  expected.append(2, '\0');                      // 18: pad to 4
  u32(4);                                        // 20: child_frame_id length
  expected.append("bcd\0", 4);                   // 24
  expected.append(4, '\0');                      // 28: pad to 8 for the doubles
  for (double v : {1.0, 2.0, 3.0}) f64(v);       // 32: translation
  for (double v : {0.0, 0.0, 0.0, 1.0}) f64(v);  // 56: rotation
  EXPECT_EQ(fg::encode(m), expected);
}

TEST(FoxgloveMessages, FrameTransformsRoundTripFieldByField) {
  Counter n;
  fg::FrameTransforms m;
  EXPECT_EQ(decode(fg::kFrameTransformsSchema, fg::encode(m))["transforms"].size(), 0u);
  for (int i = 0; i < 3; ++i) {
    m.transforms.push_back({fg::Time::fromNanoseconds(1766000000123456789ull + i),
                            "world" + std::string(i, 'x'), "link_" + std::to_string(i), n.vector(),
                            n.quaternion()});
  }
  const idl::Value v = decode(fg::kFrameTransformsSchema, fg::encode(m));
  ASSERT_EQ(v["transforms"].size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    const idl::Value& t = v["transforms"].at(i);
    const fg::FrameTransform& e = m.transforms[i];
    const std::string what = "transforms[" + std::to_string(i) + "]";
    expectTime(t["timestamp"], e.timestamp, what);
    EXPECT_EQ(t["parent_frame_id"].str(), e.parent_frame_id) << what;
    EXPECT_EQ(t["child_frame_id"].str(), e.child_frame_id) << what;
    expectVector(t["translation"], e.translation, what + ".translation");
    expectQuaternion(t["rotation"], e.rotation, what + ".rotation");
  }
  EXPECT_EQ(m.transforms[2].timestamp.sec, 1766000000u);
  EXPECT_EQ(m.transforms[2].timestamp.nsec, 123456791u);
}

TEST(FoxgloveMessages, SceneUpdateRoundTripsEveryPrimitiveAndEnumerator) {
  Counter n;
  fg::SceneUpdate m;
  EXPECT_EQ(decode(fg::kSceneUpdateSchema, fg::encode(m))["entities"].size(), 0u);
  m.deletions.push_back({{1, 2}, fg::SceneEntityDeletionType::kMatchingId, "old"});
  m.deletions.push_back({{3, 4}, fg::SceneEntityDeletionType::kAll, ""});

  fg::SceneEntity full;  // every primitive list non-empty
  full.timestamp = {5, 6};
  full.frame_id = "wor";  // odd lengths before the 8-byte members
  full.id = "capsule_1";
  full.lifetime = {-2, 500000000};
  full.frame_locked = true;
  full.metadata = {{"clearance_m", "0.125"}, {"k", ""}};
  full.arrows.push_back({n.pose(), n(), n(), n(), n(), n.color()});
  full.cubes.push_back({n.pose(), n.vector(), n.color()});
  full.cubes.push_back({n.pose(), n.vector(), n.color()});
  full.spheres.push_back({n.pose(), n.vector(), n.color()});
  full.cylinders.push_back({n.pose(), n.vector(), n(), n(), n.color()});
  for (fg::LineType type : {fg::LineType::kLineStrip, fg::LineType::kLineLoop, fg::LineType::kLineList}) {
    fg::LinePrimitive l;
    l.type = type;
    l.pose = n.pose();
    l.thickness = n();
    l.scale_invariant = type == fg::LineType::kLineLoop;
    l.points = {n.point(), n.point()};
    l.color = n.color();
    if (type != fg::LineType::kLineStrip) l.colors = {n.color(), n.color()};  // and empty for the strip
    if (type == fg::LineType::kLineList) l.indices = {1, 0, 7};
    full.lines.push_back(l);
  }
  full.triangles.push_back({n.pose(), {n.point(), n.point(), n.point()}, n.color(), {n.color()}, {2, 1, 0}});
  full.triangles.push_back({n.pose(), {}, n.color(), {}, {}});
  full.texts.push_back({n.pose(), false, n(), true, n.color(), "d = 0.5 m"});
  full.texts.push_back({n.pose(), true, n(), false, n.color(), ""});
  full.models.push_back({n.pose(), n.vector(), n.color(), true, "package://arm/mesh.stl", "model/stl",
                         std::string("\x00\x01\xff", 3)});
  fg::SceneEntity empty;  // every list empty
  empty.id = "e";
  m.entities = {full, empty};

  const idl::Value v = decode(fg::kSceneUpdateSchema, fg::encode(m));
  ASSERT_EQ(v["deletions"].size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const idl::Value& d = v["deletions"].at(i);
    expectTime(d["timestamp"], m.deletions[i].timestamp, "deletions");
    EXPECT_EQ(d["type"].int_value, static_cast<int64_t>(m.deletions[i].type));
    EXPECT_EQ(d["id"].str(), m.deletions[i].id);
  }
  EXPECT_EQ(v["deletions"].at(1)["type"].str(), "ALL");

  ASSERT_EQ(v["entities"].size(), 2u);
  const idl::Value& e = v["entities"].at(0);
  expectTime(e["timestamp"], full.timestamp, "timestamp");
  EXPECT_EQ(e["frame_id"].str(), "wor");
  EXPECT_EQ(e["id"].str(), "capsule_1");
  EXPECT_EQ(e["lifetime"]["sec"].int_value, -2);
  EXPECT_EQ(e["lifetime"]["nsec"].uint_value, 500000000u);
  EXPECT_TRUE(e["frame_locked"].boolean);
  ASSERT_EQ(e["metadata"].size(), 2u);
  EXPECT_EQ(e["metadata"].at(0)["key"].str(), "clearance_m");
  EXPECT_EQ(e["metadata"].at(0)["value"].str(), "0.125");
  EXPECT_EQ(e["metadata"].at(1)["value"].str(), "");

  ASSERT_EQ(e["arrows"].size(), 1u);
  const idl::Value& a = e["arrows"].at(0);
  expectPose(a["pose"], full.arrows[0].pose, "arrow");
  EXPECT_EQ(a["shaft_length"].number(), full.arrows[0].shaft_length);
  EXPECT_EQ(a["shaft_diameter"].number(), full.arrows[0].shaft_diameter);
  EXPECT_EQ(a["head_length"].number(), full.arrows[0].head_length);
  EXPECT_EQ(a["head_diameter"].number(), full.arrows[0].head_diameter);
  expectColor(a["color"], full.arrows[0].color, "arrow");

  ASSERT_EQ(e["cubes"].size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    expectPose(e["cubes"].at(i)["pose"], full.cubes[i].pose, "cube");
    expectVector(e["cubes"].at(i)["size"], full.cubes[i].size, "cube.size");
    expectColor(e["cubes"].at(i)["color"], full.cubes[i].color, "cube");
  }
  ASSERT_EQ(e["spheres"].size(), 1u);
  expectPose(e["spheres"].at(0)["pose"], full.spheres[0].pose, "sphere");
  expectVector(e["spheres"].at(0)["size"], full.spheres[0].size, "sphere.size");
  expectColor(e["spheres"].at(0)["color"], full.spheres[0].color, "sphere");

  ASSERT_EQ(e["cylinders"].size(), 1u);
  const idl::Value& c = e["cylinders"].at(0);
  expectPose(c["pose"], full.cylinders[0].pose, "cylinder");
  expectVector(c["size"], full.cylinders[0].size, "cylinder.size");
  EXPECT_EQ(c["bottom_scale"].number(), full.cylinders[0].bottom_scale);
  EXPECT_EQ(c["top_scale"].number(), full.cylinders[0].top_scale);
  expectColor(c["color"], full.cylinders[0].color, "cylinder");

  ASSERT_EQ(e["lines"].size(), 3u);
  const char* const line_types[] = {"LINE_STRIP", "LINE_LOOP", "LINE_LIST"};
  for (size_t i = 0; i < 3; ++i) {
    const idl::Value& l = e["lines"].at(i);
    const fg::LinePrimitive& x = full.lines[i];
    const std::string what = "lines[" + std::to_string(i) + "]";
    EXPECT_EQ(l["type"].str(), line_types[i]) << what;
    EXPECT_EQ(l["type"].int_value, static_cast<int64_t>(i)) << what;
    expectPose(l["pose"], x.pose, what);
    EXPECT_EQ(l["thickness"].number(), x.thickness) << what;
    EXPECT_EQ(l["scale_invariant"].boolean, x.scale_invariant) << what;
    expectPoints(l["points"], x.points, what + ".points");
    expectColor(l["color"], x.color, what + ".color");
    expectColors(l["colors"], x.colors, what + ".colors");
    expectIndices(l["indices"], x.indices, what + ".indices");
  }

  ASSERT_EQ(e["triangles"].size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const idl::Value& t = e["triangles"].at(i);
    const fg::TriangleListPrimitive& x = full.triangles[i];
    const std::string what = "triangles[" + std::to_string(i) + "]";
    expectPose(t["pose"], x.pose, what);
    expectPoints(t["points"], x.points, what + ".points");
    expectColor(t["color"], x.color, what + ".color");
    expectColors(t["colors"], x.colors, what + ".colors");
    expectIndices(t["indices"], x.indices, what + ".indices");
  }

  ASSERT_EQ(e["texts"].size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const idl::Value& t = e["texts"].at(i);
    const fg::TextPrimitive& x = full.texts[i];
    expectPose(t["pose"], x.pose, "text");
    EXPECT_EQ(t["billboard"].boolean, x.billboard);
    EXPECT_EQ(t["font_size"].number(), x.font_size);
    EXPECT_EQ(t["scale_invariant"].boolean, x.scale_invariant);
    expectColor(t["color"], x.color, "text");
    EXPECT_EQ(t["text"].str(), x.text);
  }

  ASSERT_EQ(e["models"].size(), 1u);
  const idl::Value& md = e["models"].at(0);
  const fg::ModelPrimitive& x = full.models[0];
  expectPose(md["pose"], x.pose, "model");
  expectVector(md["scale"], x.scale, "model.scale");
  expectColor(md["color"], x.color, "model");
  EXPECT_TRUE(md["override_color"].boolean);
  EXPECT_EQ(md["url"].str(), x.url);
  EXPECT_EQ(md["media_type"].str(), x.media_type);
  EXPECT_EQ(md["data"].kind, idl::Value::Kind::kBytes);
  EXPECT_EQ(md["data"].str(), x.data);

  const idl::Value& z = v["entities"].at(1);
  EXPECT_EQ(z["id"].str(), "e");
  EXPECT_FALSE(z["frame_locked"].boolean);
  for (const char* list :
       {"metadata", "arrows", "cubes", "spheres", "cylinders", "lines", "triangles", "texts", "models"})
    EXPECT_EQ(z[list].size(), 0u) << list;
}

TEST(FoxgloveMessages, CompressedImageRoundTripsItsBytesUnchanged) {
  fg::CompressedImage m;
  m.timestamp = {1766000000, 999999999};
  m.frame_id = "camera_optical";
  m.format = "jpeg";
  m.data.resize(100003);  // an odd size: the format's length after it is aligned to 4
  for (size_t i = 0; i < m.data.size(); ++i) m.data[i] = static_cast<char>((i * 131) % 251);
  const idl::Value v = decode(fg::kCompressedImageSchema, fg::encode(m));
  expectTime(v["timestamp"], m.timestamp, "timestamp");
  EXPECT_EQ(v["frame_id"].str(), m.frame_id);
  EXPECT_EQ(v["data"].kind, idl::Value::Kind::kBytes);
  EXPECT_TRUE(v["data"].str() == m.data);
  EXPECT_EQ(v["format"].str(), "jpeg");
  m.data.clear();
  EXPECT_EQ(decode(fg::kCompressedImageSchema, fg::encode(m))["data"].size(), 0u);
}

TEST(FoxgloveMessages, CameraCalibrationRoundTripsKRPAndD) {
  Counter n;
  fg::CameraCalibration m;
  m.timestamp = {10, 20};
  m.frame_id = "cam";
  m.width = 1280;
  m.height = 720;
  m.distortion_model = "plumb_bob";
  for (double& k : m.K) k = n();
  for (double& r : m.R) r = n();
  for (double& p : m.P) p = n();
  for (const std::vector<double>& d : {std::vector<double>{}, std::vector<double>{n(), n(), n(), n(), n()}}) {
    m.D = d;
    const idl::Value v = decode(fg::kCameraCalibrationSchema, fg::encode(m));
    expectTime(v["timestamp"], m.timestamp, "timestamp");
    EXPECT_EQ(v["frame_id"].str(), "cam");
    EXPECT_EQ(v["width"].uint_value, 1280u);
    EXPECT_EQ(v["height"].uint_value, 720u);
    EXPECT_EQ(v["distortion_model"].str(), "plumb_bob");
    ASSERT_EQ(v["D"].size(), m.D.size());
    for (size_t i = 0; i < m.D.size(); ++i) EXPECT_EQ(v["D"].at(i).number(), m.D[i]) << "D[" << i << "]";
    ASSERT_EQ(v["K"].size(), 9u);
    ASSERT_EQ(v["R"].size(), 9u);
    ASSERT_EQ(v["P"].size(), 12u);
    for (size_t i = 0; i < 9; ++i) EXPECT_EQ(v["K"].at(i).number(), m.K[i]) << "K[" << i << "]";
    for (size_t i = 0; i < 9; ++i) EXPECT_EQ(v["R"].at(i).number(), m.R[i]) << "R[" << i << "]";
    for (size_t i = 0; i < 12; ++i) EXPECT_EQ(v["P"].at(i).number(), m.P[i]) << "P[" << i << "]";
  }
}

TEST(FoxgloveMessages, LogRoundTripsEveryLevel) {
  const char* const names[] = {"UNKNOWN", "DEBUG", "INFO", "WARNING", "ERROR", "FATAL"};
  for (uint32_t level = 0; level <= 5; ++level) {
    fg::Log m;
    m.timestamp = {level + 100, level * 1000};
    m.level = static_cast<fg::LogLevel>(level);
    m.message = std::string(level, 'm');  // 0 to 5 characters: every alignment of what follows
    m.name = "vpsc-arbiter";
    m.file = level % 2 ? "arbiter.cpp" : "";
    m.line = 40 + level;
    const idl::Value v = decode(fg::kLogSchema, fg::encode(m));
    expectTime(v["timestamp"], m.timestamp, "timestamp");
    EXPECT_EQ(v["level"].str(), names[level]);
    EXPECT_EQ(v["level"].int_value, static_cast<int64_t>(level));
    EXPECT_EQ(v["message"].str(), m.message);
    EXPECT_EQ(v["name"].str(), m.name);
    EXPECT_EQ(v["file"].str(), m.file);
    EXPECT_EQ(v["line"].uint_value, m.line);
  }
}

TEST(FoxgloveMessages, StringMessageRoundTrips) {
  const std::string urdf = "<robot name=\"arm_a\">\n  <link name=\"base\"/>\n</robot>\n";
  EXPECT_EQ(decode(fg::kStringSchema, fg::encode(fg::StringMessage{urdf}))["data"].str(), urdf);
  EXPECT_EQ(decode(fg::kStringSchema, fg::encode(fg::StringMessage{}))["data"].str(), "");
}
