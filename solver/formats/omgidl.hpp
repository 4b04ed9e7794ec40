// OMG IDL (the subset DDS topic types use) and a CDR decoder driven by it: what lets vpsc-bag decode a
// recording with only the schemas stored in the file -- `vpsc-bag export`, the lockstep player (it reads each
// input's header stamp and key), and any type another vendor's writer recorded with its IDL.
//
// Parsed: modules, @final structs (other extensibilities are parsed and refused at decode time), enums
// (@value), constants (integer, used as bounds and array sizes), typedefs, the primitive types, string<N>,
// sequence<T, N>, multi-dimensional arrays, annotations (@key recorded, the rest skipped), comments and
// preprocessor lines (skipped). Not supported (a clear error): unions, inheritance, wstring/wchar, fixed,
// long double, maps, bitsets.
// Decoded: XCDR1 (the encapsulation Cyclone DDS uses for final types: 00 01 little-endian, 00 00 big-endian),
// alignment relative to the end of the 4-byte encapsulation header.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace vpsc::bag::idl {

struct IdlError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct DecodeError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

enum class Kind {
  kBool,
  kOctet,
  kChar,
  kInt8,
  kUInt8,
  kInt16,
  kUInt16,
  kInt32,
  kUInt32,
  kInt64,
  kUInt64,
  kFloat,
  kDouble,
  kString,
  kStruct,
  kEnum,
  kSequence,
  kAlias,
};

struct Type;

struct Member {
  std::string name;
  const Type* type = nullptr;
  std::vector<uint32_t> array_dims;  ///< `T x[2][3]` -> {2, 3}
  bool key = false;
};

struct Type {
  Kind kind = Kind::kStruct;
  std::string name;                     ///< fully qualified ("vpsc_msgs::Time"); primitives: their IDL name
  std::string extensibility = "final";  ///< structs: final | appendable | mutable
  std::vector<Member> members;          ///< kStruct
  std::vector<std::pair<std::string, int64_t>> enumerators;  ///< kEnum
  const Type* element = nullptr;     ///< kSequence: element type; kAlias: the aliased type
  std::vector<uint32_t> alias_dims;  ///< kAlias of an array
  uint32_t bound = 0;                ///< kString / kSequence: 0 = unbounded
};

class Definitions {
 public:
  /// Parses IDL text; `source` names it in errors ("file.mcap: schema 'vpsc_msgs::Time'").
  static Definitions parse(const std::string& text, const std::string& source);
  /// A struct/enum/typedef by fully qualified name ("vpsc_msgs::JointState" or "::vpsc_msgs::JointState"),
  /// or nullptr.
  const Type* find(const std::string& qualified_name) const;
  std::vector<std::string> structNames() const;

 private:
  friend class Parser;
  std::vector<std::unique_ptr<Type>> types_;
  std::map<std::string, const Type*> by_name_;
};

/// One decoded leaf value: path like "header.stamp.sec", "position[2]", "controllers[1].pose.position.x".
struct Field {
  std::string path;
  std::string text;  ///< as written in CSV: integers exact, doubles with 17 significant digits, enums by name
  bool numeric = false;
};

/// Decodes one CDR message (with its 4-byte encapsulation header) of `type`. Throws DecodeError naming the
/// byte offset and the field when the bytes do not fit the type (too short, a sequence beyond its bound or
/// the data, a string without its terminating NUL, an unknown encapsulation, trailing garbage is allowed:
/// CDR pads).
std::vector<Field> decodeCdr(const Type& type, const uint8_t* data, size_t size);

/// One decoded message as a tree, for code that reads a few fields of any recorded or received message by
/// name (the Foxglove channels derived from the graph's topics): structs by member name, sequences and arrays
/// as elements, sequences/arrays of octet/uint8/int8 as one byte string (an image's pixels stay one copy).
struct Value {
  enum class Kind { kBool, kInt, kUInt, kFloat, kString, kBytes, kEnum, kStruct, kArray };
  Kind kind = Kind::kStruct;
  bool boolean = false;
  int64_t int_value = 0;    ///< kInt, kEnum (the enumerator's value)
  uint64_t uint_value = 0;  ///< kUInt
  double float_value = 0;   ///< kFloat
  std::string text;         ///< kString, kBytes; kEnum: the enumerator's name
  std::vector<std::pair<std::string, Value>> members;  ///< kStruct, in declaration order
  std::vector<Value> elements;                         ///< kArray

  /// A struct member; throws DecodeError naming the member and the members there are.
  const Value& operator[](const std::string& member) const;
  /// An element; throws DecodeError when out of range.
  const Value& at(size_t index) const;
  size_t size() const { return kind == Kind::kArray ? elements.size() : text.size(); }
  /// Any numeric kind (bool, int, uint, float, enum) as a double; throws DecodeError otherwise.
  double number() const;
  /// kString / kBytes / kEnum's text; throws DecodeError otherwise.
  const std::string& str() const;
};

/// Decodes one CDR message (with its encapsulation header) of `type` into a Value tree; the same rules and
/// errors as decodeCdr.
Value decodeValue(const Type& type, const uint8_t* data, size_t size);

/// The value of a decoded field, or nullptr.
const Field* findField(const std::vector<Field>& fields, const std::string& path);

}  // namespace vpsc::bag::idl
