// Foxglove's message schemas (the ones vpsc's derived channels use), as plain C++ structs with their CDR
// encoding. The OMG IDL they encode against is the project's own foxglove_schemas.idl (written from the
// schemas' documented fields, https://docs.foxglove.dev/docs/visualization/message-schemas), compiled in as
// foxgloveSchemaIdl(): the schema text a Foxglove client or an MCAP reader decodes these bytes with.
//
// Encoding: XCDR1 little-endian (encapsulation header 00 01 00 00), the types @final, alignment relative to the
// end of the header -- what Cyclone DDS writes for the graph's own types, and what Foxglove's
// @foxglove/omgidl-serialization reads for schemaEncoding "omgidl", encoding "cdr".
// Units: metres, radians (quaternions x, y, z, w), seconds; colours r, g, b, a in [0, 1].
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace vpsc::foxglove {

/// foxglove_schemas.idl as compiled in: every type below, module `foxglove` (and std_msgs::msg::String).
const std::string& foxgloveSchemaIdl();

struct Time {
  uint32_t sec = 0;
  uint32_t nsec = 0;
  static Time fromNanoseconds(uint64_t ns) {
    return Time{static_cast<uint32_t>(ns / 1000000000ull), static_cast<uint32_t>(ns % 1000000000ull)};
  }
};
struct Duration {
  int32_t sec = 0;
  uint32_t nsec = 0;
};
struct Vector3 {
  double x = 0, y = 0, z = 0;
};
struct Point3 {
  double x = 0, y = 0, z = 0;
};
struct Quaternion {
  double x = 0, y = 0, z = 0, w = 1;
};
struct Pose {
  Vector3 position;
  Quaternion orientation;
};
struct Color {
  double r = 1, g = 1, b = 1, a = 1;
};

// ---- foxglove::FrameTransform(s): the 3D panel's frame tree ----
struct FrameTransform {
  Time timestamp;
  std::string parent_frame_id;
  std::string child_frame_id;
  Vector3 translation;   ///< of the child frame's origin, in the parent frame
  Quaternion rotation;   ///< the child frame's orientation in the parent frame
};
struct FrameTransforms {
  std::vector<FrameTransform> transforms;
};

// ---- foxglove::SceneUpdate and its primitives ----
struct ArrowPrimitive {
  Pose pose;  ///< the arrow points along the pose's +x
  double shaft_length = 0, shaft_diameter = 0, head_length = 0, head_diameter = 0;
  Color color;
};
struct CubePrimitive {
  Pose pose;     ///< of the centre
  Vector3 size;  ///< full extents along x, y, z
  Color color;
};
struct SpherePrimitive {
  Pose pose;
  Vector3 size;  ///< diameters along x, y, z
  Color color;
};
struct CylinderPrimitive {
  Pose pose;     ///< of the centre; the axis is the pose's +z
  Vector3 size;  ///< x, y: diameters at the widest; z: height
  double bottom_scale = 1, top_scale = 1;  ///< 0 for a cone's tip
  Color color;
};
enum class LineType : uint32_t { kLineStrip = 0, kLineLoop = 1, kLineList = 2 };
struct LinePrimitive {
  LineType type = LineType::kLineStrip;
  Pose pose;
  double thickness = 0.01;  ///< m (or px when scale_invariant)
  bool scale_invariant = false;
  std::vector<Point3> points;
  Color color;
  std::vector<Color> colors;      ///< per point; empty: `color`
  std::vector<uint32_t> indices;  ///< empty: points in order
};
struct TriangleListPrimitive {
  Pose pose;
  std::vector<Point3> points;  ///< three per triangle (or indexed)
  Color color;
  std::vector<Color> colors;
  std::vector<uint32_t> indices;
};
struct TextPrimitive {
  Pose pose;
  bool billboard = true;
  double font_size = 12;
  bool scale_invariant = true;
  Color color;
  std::string text;
};
struct ModelPrimitive {
  Pose pose;
  Vector3 scale{1, 1, 1};
  Color color;
  bool override_color = false;
  std::string url;
  std::string media_type;
  std::string data;  ///< bytes
};
struct KeyValuePair {
  std::string key, value;
};
struct SceneEntity {
  Time timestamp;
  std::string frame_id;
  std::string id;      ///< replaces an entity with the same id on the same topic
  Duration lifetime;   ///< zero: until replaced or deleted
  bool frame_locked = false;
  std::vector<KeyValuePair> metadata;
  std::vector<ArrowPrimitive> arrows;
  std::vector<CubePrimitive> cubes;
  std::vector<SpherePrimitive> spheres;
  std::vector<CylinderPrimitive> cylinders;
  std::vector<LinePrimitive> lines;
  std::vector<TriangleListPrimitive> triangles;
  std::vector<TextPrimitive> texts;
  std::vector<ModelPrimitive> models;
};
enum class SceneEntityDeletionType : uint32_t { kMatchingId = 0, kAll = 1 };
struct SceneEntityDeletion {
  Time timestamp;
  SceneEntityDeletionType type = SceneEntityDeletionType::kMatchingId;
  std::string id;
};
struct SceneUpdate {
  std::vector<SceneEntityDeletion> deletions;
  std::vector<SceneEntity> entities;
};

// ---- foxglove::CompressedImage, foxglove::CameraCalibration: the image panel ----
struct CompressedImage {
  Time timestamp;
  std::string frame_id;
  std::string data;    ///< the compressed bytes
  std::string format;  ///< "jpeg" or "png"
};
struct CameraCalibration {
  Time timestamp;
  std::string frame_id;
  uint32_t width = 0, height = 0;  ///< px
  std::string distortion_model;    ///< "plumb_bob" (with D empty: none)
  std::vector<double> D;
  std::array<double, 9> K{};   ///< row-major 3x3 intrinsics, px
  std::array<double, 9> R{};   ///< rectification rotation (identity for a monocular camera)
  std::array<double, 12> P{};  ///< row-major 3x4 projection, px
};

// ---- foxglove::Log: the log panel ----
enum class LogLevel : uint32_t { kUnknown = 0, kDebug = 1, kInfo = 2, kWarning = 3, kError = 4, kFatal = 5 };
struct Log {
  Time timestamp;
  LogLevel level = LogLevel::kInfo;
  std::string message;
  std::string name;  ///< the component
  std::string file;
  uint32_t line = 0;
};

// ---- std_msgs::msg::String: /robot_description in recordings (Foxglove's URDF layer reads it) ----
struct StringMessage {
  std::string data;
};

// Each returns the message's CDR bytes, encapsulation header included. The schema name to advertise/record
// with is the IDL's qualified name (kSchemaName below).
std::string encode(const FrameTransforms& message);
std::string encode(const SceneUpdate& message);
std::string encode(const CompressedImage& message);
std::string encode(const CameraCalibration& message);
std::string encode(const Log& message);
std::string encode(const StringMessage& message);

inline constexpr const char* kFrameTransformsSchema = "foxglove::FrameTransforms";
inline constexpr const char* kSceneUpdateSchema = "foxglove::SceneUpdate";
inline constexpr const char* kCompressedImageSchema = "foxglove::CompressedImage";
inline constexpr const char* kCameraCalibrationSchema = "foxglove::CameraCalibration";
inline constexpr const char* kLogSchema = "foxglove::Log";
inline constexpr const char* kStringSchema = "std_msgs::msg::String";

}  // namespace vpsc::foxglove
