#include "omgidl.hpp"

#include <cctype>
#include <cmath>
#include <cstring>
#include <sstream>

namespace vpsc::bag::idl {

namespace {

struct Token {
  enum Kind { kIdent, kNumber, kString, kSymbol, kEnd } kind = kEnd;
  std::string text;
  int line = 0;
};

std::vector<Token> tokenize(const std::string& s, const std::string& source) {
  std::vector<Token> out;
  int line = 1;
  size_t i = 0;
  auto fail = [&](const std::string& msg) {
    throw IdlError(source + ": line " + std::to_string(line) + ": " + msg);
  };
  bool line_start = true;
  while (i < s.size()) {
    const char c = s[i];
    if (c == '\n') {
      ++line;
      ++i;
      line_start = true;
      continue;
    }
    if (std::isspace(static_cast<unsigned char>(c))) {
      ++i;
      continue;
    }
    if (line_start && c == '#') {  // preprocessor line (#include, #pragma): nothing for us
      while (i < s.size() && s[i] != '\n') ++i;
      continue;
    }
    line_start = false;
    if (c == '/' && i + 1 < s.size() && s[i + 1] == '/') {
      while (i < s.size() && s[i] != '\n') ++i;
      continue;
    }
    if (c == '/' && i + 1 < s.size() && s[i + 1] == '*') {
      const size_t end = s.find("*/", i + 2);
      if (end == std::string::npos) fail("unterminated /* comment");
      for (size_t k = i; k < end; ++k) line += s[k] == '\n';
      i = end + 2;
      continue;
    }
    Token t;
    t.line = line;
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      size_t j = i;
      while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '_')) ++j;
      t.kind = Token::kIdent;
      t.text = s.substr(i, j - i);
      i = j;
    } else if (std::isdigit(static_cast<unsigned char>(c)) ||
               (c == '-' && i + 1 < s.size() && std::isdigit(static_cast<unsigned char>(s[i + 1])))) {
      size_t j = i + 1;
      while (j < s.size() && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '.')) ++j;
      t.kind = Token::kNumber;
      t.text = s.substr(i, j - i);
      i = j;
    } else if (c == '"') {
      size_t j = i + 1;
      while (j < s.size() && s[j] != '"') j += s[j] == '\\' ? 2 : 1;
      if (j >= s.size()) fail("unterminated string literal");
      t.kind = Token::kString;
      t.text = s.substr(i + 1, j - i - 1);
      i = j + 1;
    } else if (c == ':' && i + 1 < s.size() && s[i + 1] == ':') {
      t.kind = Token::kSymbol;
      t.text = "::";
      i += 2;
    } else if (std::strchr("{}<>[]();,=@:", c)) {
      t.kind = Token::kSymbol;
      t.text = std::string(1, c);
      ++i;
    } else {
      fail(std::string("unexpected character '") + c + "'");
    }
    out.push_back(t);
  }
  Token end;
  end.line = line;
  out.push_back(end);
  return out;
}

struct Primitive {
  const char* name;
  Kind kind;
};
constexpr Primitive kPrimitives[] = {
    {"boolean", Kind::kBool},
    {"octet", Kind::kOctet},
    {"char", Kind::kChar},
    {"int8", Kind::kInt8},
    {"uint8", Kind::kUInt8},
    {"int16", Kind::kInt16},
    {"uint16", Kind::kUInt16},
    {"int32", Kind::kInt32},
    {"uint32", Kind::kUInt32},
    {"int64", Kind::kInt64},
    {"uint64", Kind::kUInt64},
    {"float", Kind::kFloat},
    {"double", Kind::kDouble},
    {"short", Kind::kInt16},
    {"long", Kind::kInt32},
    {"long long", Kind::kInt64},
    {"unsigned short", Kind::kUInt16},
    {"unsigned long", Kind::kUInt32},
    {"unsigned long long", Kind::kUInt64},
    {"string", Kind::kString},
};

}  // namespace

class Parser {
 public:
  Parser(const std::string& text, const std::string& source, Definitions* defs)
      : toks_(tokenize(text, source)), source_(source), defs_(defs) {
    for (const Primitive& p : kPrimitives) primitive(p.name, p.kind);
  }

  void run() {
    while (peek().kind != Token::kEnd) definition();
  }

 private:
  [[noreturn]] void fail(const std::string& msg) const {
    throw IdlError(source_ + ": line " + std::to_string(peek().line) + ": " + msg);
  }
  const Token& peek(size_t ahead = 0) const { return toks_[std::min(pos_ + ahead, toks_.size() - 1)]; }
  bool isSym(const char* s) const { return peek().kind == Token::kSymbol && peek().text == s; }
  bool isWord(const char* s) const { return peek().kind == Token::kIdent && peek().text == s; }
  void expect(const char* s) {
    if (!isSym(s)) fail(std::string("expected '") + s + "', got '" + peek().text + "'");
    ++pos_;
  }
  std::string ident(const char* what) {
    if (peek().kind != Token::kIdent) fail(std::string("expected ") + what + ", got '" + peek().text + "'");
    return toks_[pos_++].text;
  }

  const Type* primitive(const std::string& name, Kind kind) {
    auto t = std::make_unique<Type>();
    t->kind = kind;
    t->name = name;
    const Type* p = t.get();
    defs_->types_.push_back(std::move(t));
    primitives_[name] = p;
    return p;
  }
  Type* newType(Kind kind, const std::string& name) {
    auto t = std::make_unique<Type>();
    t->kind = kind;
    t->name = name;
    Type* p = t.get();
    defs_->types_.push_back(std::move(t));
    return p;
  }
  std::string qualify(const std::string& name) const {
    std::string q;
    for (const std::string& s : scope_) q += s + "::";
    return q + name;
  }
  void declare(const std::string& name, const Type* t) {
    const std::string q = qualify(name);
    if (defs_->by_name_.count(q)) fail("'" + q + "' is defined twice");
    defs_->by_name_[q] = t;
  }

  struct Annotations {
    bool key = false;
    std::string extensibility;
    bool has_value = false;
    int64_t value = 0;
  };
  Annotations annotations() {
    Annotations a;
    while (isSym("@")) {
      ++pos_;
      std::string name = ident("an annotation name");
      while (isSym("::")) {
        ++pos_;
        name = ident("an annotation name");
      }
      std::vector<std::string> args;
      if (isSym("(")) {
        ++pos_;
        int depth = 1;
        while (depth > 0) {
          if (peek().kind == Token::kEnd) fail("unterminated annotation @" + name + "(");
          if (isSym("(")) ++depth;
          if (isSym(")")) --depth;
          if (depth > 0) args.push_back(peek().text);
          ++pos_;
        }
      }
      if (name == "key") a.key = args.empty() || args[0] == "TRUE" || args[0] == "true";
      if (name == "final" || name == "appendable" || name == "mutable") a.extensibility = name;
      if (name == "extensibility" && !args.empty()) {
        std::string e = args[0];
        for (char& ch : e) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
        a.extensibility = e;
      }
      if (name == "value" && !args.empty()) {
        a.has_value = true;
        a.value = constant(args[0]);
      }
    }
    return a;
  }

  int64_t constant(const std::string& text) {
    if (!text.empty() && (std::isdigit(static_cast<unsigned char>(text[0])) || text[0] == '-')) {
      try {
        size_t used = 0;
        const long long v = std::stoll(text, &used, 0);
        if (used != text.size()) fail("not an integer: '" + text + "'");
        return v;
      } catch (const std::logic_error&) {
        fail("not an integer: '" + text + "'");
      }
    }
    auto it = constants_.find(resolveName(text, true));
    if (it == constants_.end()) fail("unknown constant '" + text + "'");
    return it->second;
  }
  std::string resolveName(const std::string& name, bool constant) const {
    if (name.rfind("::", 0) == 0) return name.substr(2);
    for (size_t depth = scope_.size() + 1; depth-- > 0;) {
      std::string q;
      for (size_t i = 0; i < depth; ++i) q += scope_[i] + "::";
      q += name;
      if (constant ? constants_.count(q) > 0 : defs_->by_name_.count(q) > 0) return q;
    }
    return name;
  }

  std::string scopedName() {
    std::string name;
    if (isSym("::")) {
      ++pos_;
      name = "::";
    }
    name += ident("a type name");
    while (isSym("::")) {
      ++pos_;
      name += "::" + ident("a type name");
    }
    return name;
  }

  const Type* typeSpec() {
    if (isWord("sequence")) {
      ++pos_;
      expect("<");
      const Type* element = typeSpec();
      uint32_t bound = 0;
      if (isSym(",")) {
        ++pos_;
        bound = positive(toks_[pos_++].text, "sequence bound");
      }
      expect(">");
      Type* t = newType(Kind::kSequence, "sequence<" + element->name + ">");
      t->element = element;
      t->bound = bound;
      return t;
    }
    if (isWord("string")) {
      ++pos_;
      if (!isSym("<")) return primitives_.at("string");
      ++pos_;
      Type* t = newType(Kind::kString, "string");
      t->bound = positive(toks_[pos_++].text, "string bound");
      expect(">");
      return t;
    }
    for (const char* unsupported : {"wstring", "wchar", "fixed", "map", "any", "bitset", "bitmask"}) {
      if (isWord(unsupported)) fail(std::string("type '") + unsupported + "' is not supported");
    }
    if (isWord("unsigned")) {
      ++pos_;
      const std::string w = ident("short or long");
      if (w == "long" && isWord("long")) {
        ++pos_;
        return primitives_.at("unsigned long long");
      }
      auto it = primitives_.find("unsigned " + w);
      if (it == primitives_.end()) fail("unknown type 'unsigned " + w + "'");
      return it->second;
    }
    if (isWord("long")) {
      ++pos_;
      if (isWord("long")) {
        ++pos_;
        return primitives_.at("long long");
      }
      if (isWord("double")) fail("type 'long double' is not supported");
      return primitives_.at("long");
    }
    const std::string name = scopedName();
    auto p = primitives_.find(name);
    if (p != primitives_.end()) return p->second;
    const std::string q = resolveName(name, false);
    auto it = defs_->by_name_.find(q);
    if (it == defs_->by_name_.end()) fail("unknown type '" + name + "'");
    return it->second;
  }

  uint32_t positive(const std::string& text, const char* what) {
    const int64_t v = constant(text);
    if (v <= 0 || v > 0x7FFFFFFF) fail(std::string(what) + " must be a positive integer, got " + text);
    return static_cast<uint32_t>(v);
  }

  std::vector<uint32_t> arrayDims() {
    std::vector<uint32_t> dims;
    while (isSym("[")) {
      ++pos_;
      dims.push_back(positive(toks_[pos_++].text, "array size"));
      expect("]");
    }
    return dims;
  }

  void definition() {
    const Annotations a = annotations();
    if (isSym(";")) {
      ++pos_;
      return;
    }
    const std::string word = ident("a definition (module, struct, enum, const, typedef)");
    if (word == "module") {
      scope_.push_back(ident("a module name"));
      expect("{");
      while (!isSym("}")) {
        if (peek().kind == Token::kEnd) fail("module '" + scope_.back() + "' is not closed");
        definition();
      }
      ++pos_;
      if (isSym(";")) ++pos_;
      scope_.pop_back();
    } else if (word == "struct") {
      structDef(a);
    } else if (word == "enum") {
      enumDef();
    } else if (word == "const") {
      const Type* t = typeSpec();
      const std::string name = ident("a constant name");
      expect("=");
      std::string value;
      while (!isSym(";")) {
        if (peek().kind == Token::kEnd) fail("constant '" + name + "' has no ';'");
        value += toks_[pos_++].text;
      }
      ++pos_;
      if (t->kind != Kind::kString && t->kind != Kind::kFloat && t->kind != Kind::kDouble &&
          t->kind != Kind::kBool) {
        constants_[qualify(name)] = constant(value);
      }
    } else if (word == "typedef") {
      const Type* t = typeSpec();
      const std::string name = ident("a typedef name");
      Type* alias = newType(Kind::kAlias, qualify(name));
      alias->element = t;
      alias->alias_dims = arrayDims();
      expect(";");
      declare(name, alias);
    } else if (word == "union") {
      fail("unions are not supported");
    } else {
      fail("unexpected '" + word + "' (expected module, struct, enum, const or typedef)");
    }
  }

  void structDef(const Annotations& a) {
    const std::string name = ident("a struct name");
    if (isSym(";")) {  // forward declaration
      ++pos_;
      return;
    }
    if (isSym(":")) fail("struct '" + name + "': inheritance is not supported");
    Type* t = newType(Kind::kStruct, qualify(name));
    t->extensibility = a.extensibility.empty() ? "final" : a.extensibility;
    declare(name, t);  // before the members: a struct may hold a sequence of itself
    expect("{");
    while (!isSym("}")) {
      if (peek().kind == Token::kEnd) fail("struct '" + name + "' is not closed");
      const Annotations ma = annotations();
      const Type* mt = typeSpec();
      for (;;) {
        Member m;
        m.name = ident("a member name");
        m.type = mt;
        m.array_dims = arrayDims();
        m.key = ma.key;
        t->members.push_back(m);
        if (!isSym(",")) break;
        ++pos_;
      }
      expect(";");
    }
    ++pos_;
    expect(";");
  }

  void enumDef() {
    const std::string name = ident("an enum name");
    Type* t = newType(Kind::kEnum, qualify(name));
    declare(name, t);
    expect("{");
    int64_t next = 0;
    while (!isSym("}")) {
      const Annotations a = annotations();
      const std::string e = ident("an enumerator");
      const int64_t v = a.has_value ? a.value : next;
      t->enumerators.emplace_back(e, v);
      constants_[qualify(e)] = v;
      next = v + 1;
      if (isSym(","))
        ++pos_;
      else if (!isSym("}"))
        fail("expected ',' or '}' in enum '" + name + "'");
    }
    ++pos_;
    expect(";");
  }

  std::vector<Token> toks_;
  size_t pos_ = 0;
  std::string source_;
  Definitions* defs_;
  std::vector<std::string> scope_;
  std::map<std::string, const Type*> primitives_;
  std::map<std::string, int64_t> constants_;
};

Definitions Definitions::parse(const std::string& text, const std::string& source) {
  Definitions d;
  Parser(text, source, &d).run();
  return d;
}

const Type* Definitions::find(const std::string& name) const {
  auto it = by_name_.find(name.rfind("::", 0) == 0 ? name.substr(2) : name);
  return it == by_name_.end() ? nullptr : it->second;
}

std::vector<std::string> Definitions::structNames() const {
  std::vector<std::string> out;
  for (const auto& [n, t] : by_name_) {
    if (t->kind == Kind::kStruct) out.push_back(n);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------- decoder
//
// One walk of the bytes, CdrDecoder, builds the Value tree; decodeCdr flattens that tree into its fields.
// Every rule and error of the decode lives in the walk, so both outputs accept and refuse the same bytes
// with the same messages.

namespace {

/// The element kind of a byte string (octet, uint8, int8; through typedefs without array dimensions), or
/// kStruct when `t` is not one: sequences and innermost array dimensions of these decode as one kBytes Value.
Kind byteKind(const Type* t) {
  while (t->kind == Kind::kAlias && t->alias_dims.empty()) t = t->element;
  return t->kind == Kind::kOctet || t->kind == Kind::kUInt8 || t->kind == Kind::kInt8 ? t->kind
                                                                                      : Kind::kStruct;
}

class CdrDecoder {
 public:
  CdrDecoder(const uint8_t* data, size_t size) : data_(data), size_(size) {}

  Value message(const Type& type) {
    if (size_ < 4)
      throw DecodeError("message of " + std::to_string(size_) + " bytes: no CDR encapsulation header");
    if (data_[0] != 0 || (data_[1] != 0 && data_[1] != 1)) {
      std::ostringstream os;
      os << "encapsulation " << std::hex << int(data_[0]) << " " << int(data_[1])
         << ": only XCDR1 (00 00 big-endian, 00 01 little-endian) is decoded";
      throw DecodeError(os.str());
    }
    little_ = data_[1] == 1;
    pos_ = 4;
    Value out;
    value(type, "", 0, out);
    return out;
  }

 private:
  [[noreturn]] void fail(const std::string& path, const std::string& msg) const {
    throw DecodeError("offset " + std::to_string(pos_) + ", field '" + (path.empty() ? "<root>" : path) +
                      "': " + msg);
  }
  void align(size_t n) { pos_ = 4 + ((pos_ - 4 + n - 1) / n) * n; }
  uint64_t raw(size_t n, const std::string& path) {
    align(n);
    if (pos_ + n > size_) fail(path, "needs " + std::to_string(n) + " bytes, the message ends");
    uint64_t v = 0;
    for (size_t i = 0; i < n; ++i) {
      const uint64_t b = data_[pos_ + i];
      v |= little_ ? b << (8 * i) : b << (8 * (n - 1 - i));
    }
    pos_ += n;
    return v;
  }
  uint32_t length(const std::string& path, uint32_t bound, size_t min_element, const char* what) {
    const uint32_t n = static_cast<uint32_t>(raw(4, path));
    if (bound != 0 && n > bound)
      fail(path,
           std::string(what) + " of " + std::to_string(n) + " exceeds its bound " + std::to_string(bound));
    if (static_cast<uint64_t>(n) * min_element > size_ - pos_) {
      fail(path, std::string(what) + " of " + std::to_string(n) + " does not fit in the " +
                     std::to_string(size_ - pos_) + " bytes left");
    }
    return n;
  }
  static void setInt(Value& out, int64_t v) {
    out.kind = Value::Kind::kInt;
    out.int_value = v;
  }
  static void setUInt(Value& out, uint64_t v) {
    out.kind = Value::Kind::kUInt;
    out.uint_value = v;
  }
  static void setFloat(Value& out, double v) {
    out.kind = Value::Kind::kFloat;
    out.float_value = v;
  }
  /// `n` bytes (elements of one byte: no alignment) as one kBytes Value. When the message ends inside them,
  /// the error is the one an element-by-element read would give: the offset and index of the first missing
  /// byte.
  void bytes(uint32_t n, const std::string& path, Value& out) {
    if (pos_ + n > size_) {
      const size_t first_missing = size_ - pos_;
      pos_ = size_;
      fail(path + "[" + std::to_string(first_missing) + "]", "needs 1 bytes, the message ends");
    }
    out.kind = Value::Kind::kBytes;
    out.text.assign(reinterpret_cast<const char*>(data_ + pos_), n);
    pos_ += n;
  }

  void value(const Type& t, const std::string& path, int depth, Value& out) {
    if (depth > 64) fail(path, "nesting deeper than 64");
    switch (t.kind) {
      case Kind::kBool: {
        const uint64_t v = raw(1, path);
        if (v > 1) fail(path, "boolean byte " + std::to_string(v) + " (must be 0 or 1)");
        out.kind = Value::Kind::kBool;
        out.boolean = v != 0;
        return;
      }
      case Kind::kOctet:
      case Kind::kUInt8:
      case Kind::kChar:
        setUInt(out, raw(1, path));
        return;
      case Kind::kInt8:
        setInt(out, static_cast<int8_t>(raw(1, path)));
        return;
      case Kind::kInt16:
        setInt(out, static_cast<int16_t>(raw(2, path)));
        return;
      case Kind::kUInt16:
        setUInt(out, raw(2, path));
        return;
      case Kind::kInt32:
        setInt(out, static_cast<int32_t>(raw(4, path)));
        return;
      case Kind::kUInt32:
        setUInt(out, raw(4, path));
        return;
      case Kind::kInt64:
        setInt(out, static_cast<int64_t>(raw(8, path)));
        return;
      case Kind::kUInt64:
        setUInt(out, raw(8, path));
        return;
      case Kind::kFloat: {
        const uint32_t bits = static_cast<uint32_t>(raw(4, path));
        float f;
        std::memcpy(&f, &bits, 4);
        setFloat(out, f);
        return;
      }
      case Kind::kDouble: {
        const uint64_t bits = raw(8, path);
        double d;
        std::memcpy(&d, &bits, 8);
        setFloat(out, d);
        return;
      }
      case Kind::kString: {
        const uint32_t n = length(path, t.bound == 0 ? 0 : t.bound + 1, 1, "string length");
        if (n == 0) fail(path, "string length 0 (CDR strings carry their terminating NUL)");
        if (data_[pos_ + n - 1] != 0) fail(path, "string is not NUL-terminated");
        out.kind = Value::Kind::kString;
        out.text.assign(reinterpret_cast<const char*>(data_ + pos_), n - 1);
        pos_ += n;
        return;
      }
      case Kind::kEnum: {
        const int64_t v = static_cast<int32_t>(raw(4, path));
        for (const auto& [name, ev] : t.enumerators) {
          if (ev == v) {
            out.kind = Value::Kind::kEnum;
            out.int_value = v;
            out.text = name;
            return;
          }
        }
        fail(path, "value " + std::to_string(v) + " is not an enumerator of " + t.name);
      }
      case Kind::kSequence: {
        const uint32_t n = length(path, t.bound, 1, "sequence length");
        if (byteKind(t.element) != Kind::kStruct) {
          bytes(n, path, out);
          return;
        }
        out.kind = Value::Kind::kArray;
        // Not reserved up front: length() checked only that n one-byte elements fit the bytes left, and a
        // Value is far larger than a byte (a bogus count must not allocate hundreds of MB).
        for (uint32_t i = 0; i < n; ++i) {
          value(*t.element, path + "[" + std::to_string(i) + "]", depth + 1, out.elements.emplace_back());
        }
        return;
      }
      case Kind::kAlias:
        array(*t.element, t.alias_dims, 0, path, depth, out);
        return;
      case Kind::kStruct:
        if (t.extensibility != "final") {
          fail(path, "type " + t.name + " is @" + t.extensibility +
                         ": only @final types (plain XCDR1) are decoded");
        }
        out.kind = Value::Kind::kStruct;
        out.members.reserve(t.members.size());
        for (const Member& m : t.members) {
          out.members.emplace_back(m.name, Value{});
          array(*m.type, m.array_dims, 0, path.empty() ? m.name : path + "." + m.name, depth + 1,
                out.members.back().second);
        }
        return;
    }
  }
  void array(const Type& t, const std::vector<uint32_t>& dims, size_t d, const std::string& path, int depth,
             Value& out) {
    if (d == dims.size()) {
      value(t, path, depth, out);
      return;
    }
    if (d + 1 == dims.size() && byteKind(&t) != Kind::kStruct) {
      bytes(dims[d], path, out);
      return;
    }
    out.kind = Value::Kind::kArray;
    // Grown element by element, not sized up front: an IDL array size is the schema's claim, and the bytes
    // may end long before it.
    for (uint32_t i = 0; i < dims[d]; ++i) {
      array(t, dims, d + 1, path + "[" + std::to_string(i) + "]", depth, out.elements.emplace_back());
    }
  }

  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  bool little_ = true;
};

/// decodeCdr's fields from the Value tree of the same message: one leaf per field, byte strings one field per
/// byte, with the type alongside (a byte string's Value does not say whether its bytes are signed).
class Flattener {
 public:
  explicit Flattener(std::vector<Field>* out) : out_(out) {}

  void value(const Type& t, const Value& v, const std::string& path) {
    switch (t.kind) {
      case Kind::kBool:
        emit(path, v.boolean ? "1" : "0", true);
        return;
      case Kind::kOctet:
      case Kind::kUInt8:
      case Kind::kChar:
      case Kind::kUInt16:
      case Kind::kUInt32:
      case Kind::kUInt64:
        emit(path, std::to_string(v.uint_value), true);
        return;
      case Kind::kInt8:
      case Kind::kInt16:
      case Kind::kInt32:
      case Kind::kInt64:
        emit(path, std::to_string(v.int_value), true);
        return;
      case Kind::kFloat:
      case Kind::kDouble:
        emit(path, num(v.float_value), true);
        return;
      case Kind::kString:
      case Kind::kEnum:  // by the enumerator's name
        emit(path, v.text, false);
        return;
      case Kind::kSequence: {
        const Kind bk = byteKind(t.element);
        if (bk != Kind::kStruct) {
          bytes(bk, v, path);
          return;
        }
        for (size_t i = 0; i < v.elements.size(); ++i) {
          value(*t.element, v.elements[i], path + "[" + std::to_string(i) + "]");
        }
        return;
      }
      case Kind::kAlias:
        array(*t.element, t.alias_dims, 0, v, path);
        return;
      case Kind::kStruct:
        for (size_t i = 0; i < t.members.size(); ++i) {
          const Member& m = t.members[i];
          array(*m.type, m.array_dims, 0, v.members[i].second, path.empty() ? m.name : path + "." + m.name);
        }
        return;
    }
  }

 private:
  void array(const Type& t, const std::vector<uint32_t>& dims, size_t d, const Value& v,
             const std::string& path) {
    if (d == dims.size()) {
      value(t, v, path);
      return;
    }
    const Kind bk = byteKind(&t);
    if (d + 1 == dims.size() && bk != Kind::kStruct) {
      bytes(bk, v, path);
      return;
    }
    for (size_t i = 0; i < v.elements.size(); ++i) {
      array(t, dims, d + 1, v.elements[i], path + "[" + std::to_string(i) + "]");
    }
  }
  void bytes(Kind element, const Value& v, const std::string& path) {
    for (size_t i = 0; i < v.text.size(); ++i) {
      const unsigned char b = static_cast<unsigned char>(v.text[i]);
      emit(path + "[" + std::to_string(i) + "]",
           element == Kind::kInt8 ? std::to_string(static_cast<int8_t>(b)) : std::to_string(b), true);
    }
  }
  void emit(const std::string& path, std::string text, bool numeric) {
    out_->push_back(Field{path, std::move(text), numeric});
  }
  static std::string num(double v) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
  }

  std::vector<Field>* out_;
};

const char* kindName(Value::Kind k) {
  switch (k) {
    case Value::Kind::kBool:
      return "a boolean";
    case Value::Kind::kInt:
      return "a signed integer";
    case Value::Kind::kUInt:
      return "an unsigned integer";
    case Value::Kind::kFloat:
      return "a floating-point number";
    case Value::Kind::kString:
      return "a string";
    case Value::Kind::kBytes:
      return "a byte string";
    case Value::Kind::kEnum:
      return "an enumerator";
    case Value::Kind::kStruct:
      return "a struct";
    case Value::Kind::kArray:
      return "an array";
  }
  return "a value";
}

}  // namespace

Value decodeValue(const Type& type, const uint8_t* data, size_t size) {
  return CdrDecoder(data, size).message(type);
}

std::vector<Field> decodeCdr(const Type& type, const uint8_t* data, size_t size) {
  const Value tree = decodeValue(type, data, size);
  std::vector<Field> out;
  Flattener(&out).value(type, tree, "");
  return out;
}

const Value& Value::operator[](const std::string& member) const {
  if (kind != Kind::kStruct)
    throw DecodeError("member '" + member + "' of " + kindName(kind) + ": only a struct has members");
  for (const auto& [name, v] : members) {
    if (name == member) return v;
  }
  std::string there;
  for (const auto& [name, v] : members) there += (there.empty() ? "" : ", ") + name;
  throw DecodeError("no member '" + member +
                    "' in this struct (its members: " + (there.empty() ? std::string("none") : there) + ")");
}

const Value& Value::at(size_t index) const {
  if (kind != Kind::kArray)
    throw DecodeError("element " + std::to_string(index) + " of " + kindName(kind) +
                      ": only a sequence or array has elements (a byte string's bytes are its str())");
  if (index >= elements.size()) {
    throw DecodeError("element " + std::to_string(index) + " is out of range: the array has " +
                      std::to_string(elements.size()) + " elements");
  }
  return elements[index];
}

double Value::number() const {
  switch (kind) {
    case Kind::kBool:
      return boolean ? 1 : 0;
    case Kind::kInt:
    case Kind::kEnum:
      return static_cast<double>(int_value);
    case Kind::kUInt:
      return static_cast<double>(uint_value);
    case Kind::kFloat:
      return float_value;
    default:
      throw DecodeError(std::string("not a number: ") + kindName(kind) +
                        " (numbers: bool, integers, floating point, enumerators)");
  }
}

const std::string& Value::str() const {
  if (kind != Kind::kString && kind != Kind::kBytes && kind != Kind::kEnum)
    throw DecodeError(std::string("not a string: ") + kindName(kind) +
                      " (strings: string, byte sequences and arrays, enumerators by name)");
  return text;
}

const Field* findField(const std::vector<Field>& fields, const std::string& path) {
  for (const Field& f : fields) {
    if (f.path == path) return &f;
  }
  return nullptr;
}

}  // namespace vpsc::bag::idl
