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

namespace {

class CdrDecoder {
 public:
  CdrDecoder(const uint8_t* data, size_t size, std::vector<Field>* out)
      : data_(data), size_(size), out_(out) {}

  void message(const Type& type) {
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
    value(type, "", 0);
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
  void emit(const std::string& path, std::string text, bool numeric) {
    out_->push_back(Field{path, std::move(text), numeric});
  }
  static std::string num(double v) {
    std::ostringstream os;
    os.precision(17);
    os << v;
    return os.str();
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

  void value(const Type& t, const std::string& path, int depth) {
    if (depth > 64) fail(path, "nesting deeper than 64");
    switch (t.kind) {
      case Kind::kBool: {
        const uint64_t v = raw(1, path);
        if (v > 1) fail(path, "boolean byte " + std::to_string(v) + " (must be 0 or 1)");
        emit(path, v ? "1" : "0", true);
        return;
      }
      case Kind::kOctet:
      case Kind::kUInt8:
      case Kind::kChar:
        emit(path, std::to_string(raw(1, path)), true);
        return;
      case Kind::kInt8:
        emit(path, std::to_string(static_cast<int8_t>(raw(1, path))), true);
        return;
      case Kind::kInt16:
        emit(path, std::to_string(static_cast<int16_t>(raw(2, path))), true);
        return;
      case Kind::kUInt16:
        emit(path, std::to_string(raw(2, path)), true);
        return;
      case Kind::kInt32:
        emit(path, std::to_string(static_cast<int32_t>(raw(4, path))), true);
        return;
      case Kind::kUInt32:
        emit(path, std::to_string(raw(4, path)), true);
        return;
      case Kind::kInt64:
        emit(path, std::to_string(static_cast<int64_t>(raw(8, path))), true);
        return;
      case Kind::kUInt64:
        emit(path, std::to_string(raw(8, path)), true);
        return;
      case Kind::kFloat: {
        const uint32_t bits = static_cast<uint32_t>(raw(4, path));
        float f;
        std::memcpy(&f, &bits, 4);
        emit(path, num(f), true);
        return;
      }
      case Kind::kDouble: {
        const uint64_t bits = raw(8, path);
        double d;
        std::memcpy(&d, &bits, 8);
        emit(path, num(d), true);
        return;
      }
      case Kind::kString: {
        const uint32_t n = length(path, t.bound == 0 ? 0 : t.bound + 1, 1, "string length");
        if (n == 0) fail(path, "string length 0 (CDR strings carry their terminating NUL)");
        if (data_[pos_ + n - 1] != 0) fail(path, "string is not NUL-terminated");
        emit(path, std::string(reinterpret_cast<const char*>(data_ + pos_), n - 1), false);
        pos_ += n;
        return;
      }
      case Kind::kEnum: {
        const int64_t v = static_cast<int32_t>(raw(4, path));
        for (const auto& [name, ev] : t.enumerators) {
          if (ev == v) {
            emit(path, name, false);
            return;
          }
        }
        fail(path, "value " + std::to_string(v) + " is not an enumerator of " + t.name);
      }
      case Kind::kSequence: {
        const uint32_t n = length(path, t.bound, 1, "sequence length");
        for (uint32_t i = 0; i < n; ++i) value(*t.element, path + "[" + std::to_string(i) + "]", depth + 1);
        return;
      }
      case Kind::kAlias:
        array(*t.element, t.alias_dims, 0, path, depth);
        return;
      case Kind::kStruct:
        if (t.extensibility != "final") {
          fail(path, "type " + t.name + " is @" + t.extensibility +
                         ": only @final types (plain XCDR1) are decoded");
        }
        for (const Member& m : t.members) {
          array(*m.type, m.array_dims, 0, path.empty() ? m.name : path + "." + m.name, depth + 1);
        }
        return;
    }
  }
  void array(const Type& t, const std::vector<uint32_t>& dims, size_t d, const std::string& path, int depth) {
    if (d == dims.size()) {
      value(t, path, depth);
      return;
    }
    for (uint32_t i = 0; i < dims[d]; ++i) array(t, dims, d + 1, path + "[" + std::to_string(i) + "]", depth);
  }

  const uint8_t* data_;
  size_t size_;
  size_t pos_ = 0;
  bool little_ = true;
  std::vector<Field>* out_;
};

}  // namespace

std::vector<Field> decodeCdr(const Type& type, const uint8_t* data, size_t size) {
  std::vector<Field> out;
  CdrDecoder(data, size, &out).message(type);
  return out;
}

const Field* findField(const std::vector<Field>& fields, const std::string& path) {
  for (const Field& f : fields) {
    if (f.path == path) return &f;
  }
  return nullptr;
}

}  // namespace vpsc::bag::idl
