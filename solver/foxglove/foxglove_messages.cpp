// The encode() functions of foxglove_messages.hpp: each writes the members in the order of
// foxglove_schemas.idl (the order is the wire format: XCDR1 carries no member names), through CdrWriter.
#include "foxglove_messages.hpp"

#include "cdr_writer.hpp"

namespace vpsc::foxglove {

namespace {

void put(CdrWriter& w, const Time& t) {
  w.u32(t.sec);
  w.u32(t.nsec);
}
void put(CdrWriter& w, const Duration& d) {
  w.i32(d.sec);
  w.u32(d.nsec);
}
void put(CdrWriter& w, const Vector3& v) {
  w.f64(v.x);
  w.f64(v.y);
  w.f64(v.z);
}
void put(CdrWriter& w, const Point3& p) {
  w.f64(p.x);
  w.f64(p.y);
  w.f64(p.z);
}
void put(CdrWriter& w, const Quaternion& q) {
  w.f64(q.x);
  w.f64(q.y);
  w.f64(q.z);
  w.f64(q.w);
}
void put(CdrWriter& w, const Pose& p) {
  put(w, p.position);
  put(w, p.orientation);
}
void put(CdrWriter& w, const Color& c) {
  w.f64(c.r);
  w.f64(c.g);
  w.f64(c.b);
  w.f64(c.a);
}
void put(CdrWriter& w, uint32_t v) {
  w.u32(v);
}
// Declared before putSequence: a template's unqualified put() sees only the overloads declared before it
// (argument-dependent lookup at instantiation searches vpsc::foxglove, not this unnamed namespace).
void put(CdrWriter& w, const FrameTransform& t);
void put(CdrWriter& w, const ArrowPrimitive& a);
void put(CdrWriter& w, const CubePrimitive& c);
void put(CdrWriter& w, const SpherePrimitive& s);
void put(CdrWriter& w, const CylinderPrimitive& c);
void put(CdrWriter& w, const LinePrimitive& l);
void put(CdrWriter& w, const TriangleListPrimitive& t);
void put(CdrWriter& w, const TextPrimitive& t);
void put(CdrWriter& w, const ModelPrimitive& m);
void put(CdrWriter& w, const KeyValuePair& kv);
void put(CdrWriter& w, const SceneEntity& e);
void put(CdrWriter& w, const SceneEntityDeletion& d);

template <typename T>
void putSequence(CdrWriter& w, const std::vector<T>& elements) {
  w.count(elements.size());
  for (const T& e : elements) put(w, e);
}

void put(CdrWriter& w, const FrameTransform& t) {
  put(w, t.timestamp);
  w.string(t.parent_frame_id);
  w.string(t.child_frame_id);
  put(w, t.translation);
  put(w, t.rotation);
}
void put(CdrWriter& w, const ArrowPrimitive& a) {
  put(w, a.pose);
  w.f64(a.shaft_length);
  w.f64(a.shaft_diameter);
  w.f64(a.head_length);
  w.f64(a.head_diameter);
  put(w, a.color);
}
void put(CdrWriter& w, const CubePrimitive& c) {
  put(w, c.pose);
  put(w, c.size);
  put(w, c.color);
}
void put(CdrWriter& w, const SpherePrimitive& s) {
  put(w, s.pose);
  put(w, s.size);
  put(w, s.color);
}
void put(CdrWriter& w, const CylinderPrimitive& c) {
  put(w, c.pose);
  put(w, c.size);
  w.f64(c.bottom_scale);
  w.f64(c.top_scale);
  put(w, c.color);
}
void put(CdrWriter& w, const LinePrimitive& l) {
  w.u32(static_cast<uint32_t>(l.type));  // an IDL enum is 32 bits in XCDR1
  put(w, l.pose);
  w.f64(l.thickness);
  w.boolean(l.scale_invariant);
  putSequence(w, l.points);
  put(w, l.color);
  putSequence(w, l.colors);
  putSequence(w, l.indices);
}
void put(CdrWriter& w, const TriangleListPrimitive& t) {
  put(w, t.pose);
  putSequence(w, t.points);
  put(w, t.color);
  putSequence(w, t.colors);
  putSequence(w, t.indices);
}
void put(CdrWriter& w, const TextPrimitive& t) {
  put(w, t.pose);
  w.boolean(t.billboard);
  w.f64(t.font_size);
  w.boolean(t.scale_invariant);
  put(w, t.color);
  w.string(t.text);
}
void put(CdrWriter& w, const ModelPrimitive& m) {
  put(w, m.pose);
  put(w, m.scale);
  put(w, m.color);
  w.boolean(m.override_color);
  w.string(m.url);
  w.string(m.media_type);
  w.bytes(m.data);
}
void put(CdrWriter& w, const KeyValuePair& kv) {
  w.string(kv.key);
  w.string(kv.value);
}
void put(CdrWriter& w, const SceneEntity& e) {
  put(w, e.timestamp);
  w.string(e.frame_id);
  w.string(e.id);
  put(w, e.lifetime);
  w.boolean(e.frame_locked);
  putSequence(w, e.metadata);
  putSequence(w, e.arrows);
  putSequence(w, e.cubes);
  putSequence(w, e.spheres);
  putSequence(w, e.cylinders);
  putSequence(w, e.lines);
  putSequence(w, e.triangles);
  putSequence(w, e.texts);
  putSequence(w, e.models);
}
void put(CdrWriter& w, const SceneEntityDeletion& d) {
  put(w, d.timestamp);
  w.u32(static_cast<uint32_t>(d.type));
  w.string(d.id);
}
template <size_t N>
void putArray(CdrWriter& w, const std::array<double, N>& a) {
  for (double v : a) w.f64(v);  // a fixed IDL array: the elements only, no count
}

}  // namespace

std::string encode(const FrameTransforms& message) {
  CdrWriter w;
  putSequence(w, message.transforms);
  return std::move(w).take();
}

std::string encode(const SceneUpdate& message) {
  CdrWriter w;
  putSequence(w, message.deletions);
  putSequence(w, message.entities);
  return std::move(w).take();
}

std::string encode(const CompressedImage& message) {
  CdrWriter w;
  // One allocation for the image: the header, the frame id, the format and their lengths and padding.
  w.reserve(message.data.size() + message.frame_id.size() + message.format.size() + 32);
  put(w, message.timestamp);
  w.string(message.frame_id);
  w.bytes(message.data);
  w.string(message.format);
  return std::move(w).take();
}

std::string encode(const CameraCalibration& message) {
  CdrWriter w;
  put(w, message.timestamp);
  w.string(message.frame_id);
  w.u32(message.width);
  w.u32(message.height);
  w.string(message.distortion_model);
  w.count(message.D.size());
  for (double d : message.D) w.f64(d);
  putArray(w, message.K);
  putArray(w, message.R);
  putArray(w, message.P);
  return std::move(w).take();
}

std::string encode(const Log& message) {
  CdrWriter w;
  put(w, message.timestamp);
  w.u32(static_cast<uint32_t>(message.level));
  w.string(message.message);
  w.string(message.name);
  w.string(message.file);
  w.u32(message.line);
  return std::move(w).take();
}

std::string encode(const StringMessage& message) {
  CdrWriter w;
  w.string(message.data);
  return std::move(w).take();
}

}  // namespace vpsc::foxglove
