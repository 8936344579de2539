#include "io/pickle.h"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <limits>
#include <unordered_map>

#include "io/format_error.h"

namespace hocap::io {
namespace {

using Kind = PickleValue::Kind;

void appendUtf8(std::string& out, std::uint32_t cp) {
  if (cp < 0x80) {
    out += static_cast<char>(cp);
  } else if (cp < 0x800) {
    out += static_cast<char>(0xC0 | (cp >> 6));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else if (cp < 0x10000) {
    out += static_cast<char>(0xE0 | (cp >> 12));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  } else {
    out += static_cast<char>(0xF0 | (cp >> 18));
    out += static_cast<char>(0x80 | ((cp >> 12) & 0x3F));
    out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F));
    out += static_cast<char>(0x80 | (cp & 0x3F));
  }
}

std::string latin1ToUtf8(std::string_view bytes) {
  std::string out;
  out.reserve(bytes.size());
  for (char c : bytes) appendUtf8(out, static_cast<unsigned char>(c));
  return out;
}

// The inverse, as Python's str.encode('latin1'); false if a character is above U+00FF.
bool utf8ToLatin1(std::string_view text, std::string& out) {
  out.clear();
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      out += static_cast<char>(c);
      ++i;
    } else if ((c & 0xE0) == 0xC0 && i + 1 < text.size()) {
      const unsigned cp = ((c & 0x1Fu) << 6) | (static_cast<unsigned char>(text[i + 1]) & 0x3Fu);
      if (cp > 0xFF) return false;
      out += static_cast<char>(cp);
      i += 2;
    } else {
      return false;
    }
  }
  return true;
}

bool isNumpyModule(const std::string& module, std::string_view rest) {
  // numpy 1.x pickles name numpy.core.*, numpy 2.x numpy._core.*
  return module == "numpy.core." + std::string(rest) || module == "numpy._core." + std::string(rest);
}

bool isChumpy(const PickleValue& v) {
  return v.kind == Kind::Object && (v.module == "chumpy" || v.module.rfind("chumpy.", 0) == 0);
}

std::string shapeText(const std::vector<std::size_t>& shape) {
  NpyArray a;
  a.shape = shape;
  return a.shapeString();
}

constexpr std::size_t kMaxDTypeCode = 16;
constexpr std::ptrdiff_t kMaxItemsize = std::numeric_limits<std::int32_t>::max();

// What parsing may spend, in bytes copied or allocated (values, strings, arrays, list items,
// stack, memo). A few bytes of BINGET and REDUCE can otherwise copy a memoised megabyte again
// and again; the budget grows with the input, so real model files (a MANO pickle is ~4 MB and
// needs ~10 MB) stay far below it, and is capped so that no input takes more than ~1 GiB.
constexpr std::size_t kBudgetBase = std::size_t{64} << 20;
constexpr std::size_t kBudgetPerInputByte = 64;
constexpr std::size_t kMaxBudget = std::size_t{1} << 30;
// A dense matrix made from a sparse one has no bytes in the file to bound it: 128 MiB of doubles.
constexpr std::size_t kMaxDenseCells = std::size_t{1} << 24;

// A dict key as Python compares it, for a hash index: text by its characters, bytes, numbers and
// None by value, anything else by identity. `text` points into a value or a cached conversion.
struct DictKey {
  int tag = 0;
  std::string_view text;
  std::uint64_t bits = 0;
  bool operator==(const DictKey&) const = default;
};
struct DictKeyHash {
  std::size_t operator()(const DictKey& k) const {
    return std::hash<std::string_view>{}(k.text) ^ (std::hash<std::uint64_t>{}(k.bits) * 31u) ^ static_cast<std::size_t>(k.tag);
  }
};

struct DTypeInfo {
  DType type = DType::Float64;
  std::size_t itemsize = 8;
  bool bigEndian = false;
};

// A numpy dtype object: dtype('f8', False, True) plus BUILD state (3, '<', ..., elsize, ...).
bool readDType(const PickleValue* d, DTypeInfo& out) {
  if (!d || d->kind != Kind::Object || d->module != "numpy" || d->name != "dtype") return false;
  if (!d->args || d->args->kind != Kind::Tuple || d->args->items.empty() || !d->args->items[0]->isText()) return false;
  // A dtype code is a few characters ('f8', 'U13'); a memoised megabyte is not converted again
  // and again for every array that names it.
  if (d->args->items[0]->bytes.size() > kMaxDTypeCode) return false;
  const std::string code = d->args->items[0]->text();
  if (code.empty()) return false;
  const char kind = code[0];
  std::size_t count = 0;
  const auto* first = code.data() + 1;
  const auto* last = code.data() + code.size();
  if (first != last && std::from_chars(first, last, count).ptr != last) return false;
  std::ptrdiff_t elsize = -1;
  char endian = '|';
  if (d->state && d->state->kind == Kind::Tuple && d->state->items.size() >= 2) {
    const auto& st = d->state->items;
    if (st[1]->isText() && st[1]->bytes.size() == 1) endian = st[1]->bytes[0];
    if (st.size() >= 6 && st[5]->kind == Kind::Int) elsize = static_cast<std::ptrdiff_t>(st[5]->integer);
  }
  out.bigEndian = endian == '>';
  switch (kind) {
    case 'b': if (count != 1) return false; out.type = DType::Bool; out.itemsize = 1; return true;
    case 'i': case 'u': {
      const bool s = kind == 'i';
      switch (count) {
        case 1: out.type = s ? DType::Int8 : DType::UInt8; break;
        case 2: out.type = s ? DType::Int16 : DType::UInt16; break;
        case 4: out.type = s ? DType::Int32 : DType::UInt32; break;
        case 8: out.type = s ? DType::Int64 : DType::UInt64; break;
        default: return false;
      }
      out.itemsize = count;
      return true;
    }
    case 'f':
      switch (count) {
        case 2: out.type = DType::Float16; break;
        case 4: out.type = DType::Float32; break;
        case 8: out.type = DType::Float64; break;
        default: return false;
      }
      out.itemsize = count;
      return true;
    case 'U':
      // numpy's item sizes fit an int; 'U0' (no room for a character) holds nothing, and an array
      // of it with a huge shape would pass every size check with 0 bytes of data.
      if (elsize > kMaxItemsize || (elsize <= 0 && count > static_cast<std::size_t>(kMaxItemsize / 4))) return false;
      out.type = DType::Unicode;
      out.itemsize = elsize > 0 ? static_cast<std::size_t>(elsize) : count * 4;
      return out.itemsize > 0 && out.itemsize % 4 == 0;
    default:
      return false;  // object, bytes, complex, datetime... stay opaque
  }
}

class Reader {
 public:
  Reader(std::span<const std::byte> bytes, const std::filesystem::path& source) : b_(bytes), source_(source) {}

  [[noreturn]] void fail(const std::string& what) const {
    throw FormatError(source_, "pickle: " + what + " (at byte " + std::to_string(opStart_) + ")");
  }
  bool atEnd() const { return pos_ >= b_.size(); }
  void markOp() { opStart_ = pos_; }
  std::size_t remaining() const { return b_.size() - pos_; }
  std::size_t size() const { return b_.size(); }

  std::string_view take(std::uint64_t n) {
    if (n > remaining()) fail("truncated: needs " + std::to_string(n) + " more bytes, file has " + std::to_string(remaining()));
    const auto* p = reinterpret_cast<const char*>(b_.data() + pos_);
    pos_ += static_cast<std::size_t>(n);
    return {p, static_cast<std::size_t>(n)};
  }
  std::uint64_t uintLE(std::size_t n) {
    const auto s = take(n);
    std::uint64_t v = 0;
    for (std::size_t i = n; i-- > 0;) v = (v << 8) | static_cast<unsigned char>(s[i]);
    return v;
  }
  std::uint8_t u8() { return static_cast<std::uint8_t>(uintLE(1)); }
  std::string_view line() {
    const auto* start = reinterpret_cast<const char*>(b_.data() + pos_);
    const std::string_view rest(start, remaining());
    const auto nl = rest.find('\n');
    if (nl == std::string_view::npos) fail("truncated: a text argument has no end of line");
    pos_ += nl + 1;
    auto l = rest.substr(0, nl);
    if (!l.empty() && l.back() == '\r') l.remove_suffix(1);
    return l;
  }

 private:
  std::span<const std::byte> b_;
  const std::filesystem::path& source_;
  std::size_t pos_ = 0;
  std::size_t opStart_ = 0;
};

}  // namespace

class PickleParser {
 public:
  PickleParser(std::span<const std::byte> bytes, const std::filesystem::path& source)
      : in_(bytes, source),
        budget_(std::min(kMaxBudget, kBudgetBase + std::min(bytes.size(), kMaxBudget / kBudgetPerInputByte) * kBudgetPerInputByte)) {
    doc_.source_ = source;
  }

  Pickle run() {
    for (;;) {
      if (in_.atEnd()) {
        in_.markOp();
        in_.fail("truncated: the file ends before the STOP opcode");
      }
      in_.markOp();
      const auto op = static_cast<unsigned char>(in_.take(1)[0]);
      if (op == '.') {
        doc_.root_ = pop();
        return std::move(doc_);
      }
      step(op);
    }
  }

 private:
  // Every copy and allocation of the parse goes through here first (see kBudgetBase).
  void charge(std::size_t bytes) {
    if (bytes > budget_ - spent_)
      in_.fail("the pickle expands to more than " + std::to_string(budget_ >> 20) + " MiB of values (" +
               std::to_string(in_.size()) + " bytes of input); not a model file");
    spent_ += bytes;
  }
  void chargeItems(std::size_t n) { charge(n > budget_ / sizeof(void*) ? budget_ + 1 : n * sizeof(void*)); }

  PickleValue* make(Kind kind) {
    charge(sizeof(PickleValue) + 2 * sizeof(void*));
    doc_.values_.push_back(std::make_unique<PickleValue>());
    doc_.values_.back()->kind = kind;
    return doc_.values_.back().get();
  }
  PickleValue* makeInt(std::int64_t v) { auto* p = make(Kind::Int); p->integer = v; return p; }
  PickleValue* makeBytes(std::string_view s, bool latin1) {
    charge(s.size());
    auto* p = make(Kind::Bytes);
    p->bytes.assign(s);
    p->latin1 = latin1;
    return p;
  }
  PickleValue* makeString(std::string s) {
    charge(s.size());
    auto* p = make(Kind::String);
    p->bytes = std::move(s);
    return p;
  }
  // utf8ToLatin1 of a value's text, charged: a memoised string may be converted many times.
  bool latin1Of(const PickleValue* v, std::string& out) {
    charge(v->bytes.size());
    return utf8ToLatin1(v->bytes, out);
  }
  // text() of a value known to be text, charged for the same reason.
  std::string textOf(const PickleValue* v) {
    charge(2 * v->bytes.size());
    return v->text();
  }

  void push(PickleValue* v) {
    chargeItems(1);
    stack_.push_back(v);
  }
  PickleValue* pop() {
    if (stack_.size() <= floor()) in_.fail("stack underflow");
    auto* v = stack_.back();
    stack_.pop_back();
    return v;
  }
  PickleValue* top() {
    if (stack_.size() <= floor()) in_.fail("stack underflow");
    return stack_.back();
  }
  std::size_t floor() const { return marks_.empty() ? 0 : marks_.back(); }
  // The items pushed since the last MARK, which is removed.
  std::vector<PickleValue*> popMark() {
    if (marks_.empty()) in_.fail("no MARK on the stack");
    const std::size_t m = marks_.back();
    marks_.pop_back();
    std::vector<PickleValue*> items(stack_.begin() + static_cast<std::ptrdiff_t>(m), stack_.end());
    stack_.resize(m);
    return items;
  }

  std::int64_t parseDecimal(std::string_view s) {
    while (!s.empty() && (s.front() == ' ' || s.front() == '+')) s.remove_prefix(1);
    while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
    if (!s.empty() && (s.back() == 'L' || s.back() == 'l')) s.remove_suffix(1);
    std::int64_t v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || r.ec != std::errc{} || r.ptr != s.data() + s.size()) in_.fail("bad integer '" + std::string(s) + "'");
    return v;
  }

  // Two's complement little-endian, as LONG1/LONG4 store it; only what fits in 64 bits.
  std::int64_t parseLong(std::string_view s) {
    if (s.empty()) return 0;
    const bool negative = static_cast<unsigned char>(s.back()) & 0x80;
    for (std::size_t i = 8; i < s.size(); ++i)
      if (static_cast<unsigned char>(s[i]) != (negative ? 0xFF : 0x00)) in_.fail("integer larger than 64 bits");
    std::uint64_t v = negative ? ~std::uint64_t{0} : 0;
    for (std::size_t i = std::min<std::size_t>(s.size(), 8); i-- > 0;) v = (v << 8) | static_cast<unsigned char>(s[i]);
    // Starting from all ones sign-extends a short negative number.
    if (s.size() > 8 && (static_cast<std::int64_t>(v) < 0) != negative) in_.fail("integer larger than 64 bits");
    return static_cast<std::int64_t>(v);
  }

  // Protocol 0 STRING: a Python 2 repr ('...' or "...") with backslash escapes.
  std::string parseQuoted(std::string_view s) {
    if (s.size() < 2 || (s.front() != '\'' && s.front() != '"') || s.back() != s.front()) in_.fail("bad STRING argument");
    s = s.substr(1, s.size() - 2);
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (s[i] != '\\') { out += s[i]; continue; }
      if (++i >= s.size()) in_.fail("bad escape in STRING");
      const char c = s[i];
      switch (c) {
        case 'n': out += '\n'; break;
        case 't': out += '\t'; break;
        case 'r': out += '\r'; break;
        case 'a': out += '\a'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'v': out += '\v'; break;
        case '\\': case '\'': case '"': out += c; break;
        case '\n': break;
        case 'x': {
          if (i + 3 > s.size()) in_.fail("bad \\x escape in STRING");
          unsigned v = 0;
          const auto r = std::from_chars(s.data() + i + 1, s.data() + i + 3, v, 16);
          if (r.ptr != s.data() + i + 3) in_.fail("bad \\x escape in STRING");
          out += static_cast<char>(v);
          i += 2;
          break;
        }
        default:
          if (c >= '0' && c <= '7') {
            unsigned v = 0;
            std::size_t n = 0;
            while (n < 3 && i + n < s.size() && s[i + n] >= '0' && s[i + n] <= '7') v = v * 8 + static_cast<unsigned>(s[i + n++] - '0');
            out += static_cast<char>(v & 0xFF);
            i += n - 1;
          } else {
            out += '\\';
            out += c;
          }
      }
    }
    return out;
  }

  // Protocol 0 UNICODE: raw-unicode-escape (latin1 bytes plus \uXXXX and \UXXXXXXXX).
  std::string parseRawUnicode(std::string_view s) {
    std::string out;
    for (std::size_t i = 0; i < s.size(); ++i) {
      if (s[i] == '\\' && i + 1 < s.size() && (s[i + 1] == 'u' || s[i + 1] == 'U')) {
        const std::size_t n = s[i + 1] == 'u' ? 4 : 8;
        std::uint32_t cp = 0;
        if (i + 2 + n > s.size()) in_.fail("bad \\u escape in UNICODE");
        const auto r = std::from_chars(s.data() + i + 2, s.data() + i + 2 + n, cp, 16);
        if (r.ptr != s.data() + i + 2 + n || cp > 0x10FFFF) in_.fail("bad \\u escape in UNICODE");
        appendUtf8(out, cp);
        i += 1 + n;
      } else {
        appendUtf8(out, static_cast<unsigned char>(s[i]));
      }
    }
    return out;
  }

  PickleValue* makeGlobal(std::string module, std::string name) {
    charge(module.size() + name.size());
    auto* g = make(Kind::Global);
    g->module = std::move(module);
    g->name = std::move(name);
    return g;
  }

  PickleValue* makeObject(const PickleValue& cls, PickleValue* args) {
    charge(cls.module.size() + cls.name.size());
    auto* o = make(Kind::Object);
    o->module = cls.module;
    o->name = cls.name;
    o->args = args;
    return o;
  }

  PickleValue* tupleOf(std::vector<PickleValue*> items) {
    auto* t = make(Kind::Tuple);
    chargeItems(items.size());
    t->items.assign(items.begin(), items.end());
    return t;
  }

  // REDUCE: never calls anything; only a few pure constructors are understood.
  PickleValue* call(PickleValue* callable, PickleValue* args) {
    if (callable->kind != Kind::Global) in_.fail("REDUCE on " + callable->describe() + ", not a class or function");
    if (args->kind != Kind::Tuple) in_.fail("REDUCE arguments are " + args->describe() + ", not a tuple");
    const auto& m = callable->module;
    const auto& n = callable->name;
    const auto& a = args->items;
    // Python 3 writes bytes as _codecs.encode(str, 'latin1') at protocols 0 to 2.
    if (m == "_codecs" && n == "encode" && a.size() == 2 && a[0]->kind == Kind::String && isLatin1Name(a[1])) {
      std::string raw;
      if (latin1Of(a[0], raw)) return makeBytes(raw, false);
    }
    // Empty bytes are bytes(); bytearray is bytearray(bytes) or bytearray(str, 'latin-1').
    if ((m == "__builtin__" || m == "builtins") && (n == "bytes" || n == "bytearray")) {
      if (a.empty()) return makeBytes({}, false);
      if (a.size() == 1 && a[0]->kind == Kind::Bytes) return makeBytes(a[0]->bytes, false);
      std::string raw;
      if (a.size() == 2 && a[0]->kind == Kind::String && isLatin1Name(a[1]) && latin1Of(a[0], raw)) return makeBytes(raw, false);
    }
    if (((m == "copy_reg" || m == "copyreg") && n == "_reconstructor") && !a.empty() && a[0]->kind == Kind::Global)
      return makeObject(*a[0], args);  // protocol 0/1 form of object.__new__(cls)
    if (((m == "__builtin__" || m == "builtins") && (n == "set" || n == "frozenset")) && a.size() <= 1) {
      auto* s = make(Kind::Set);
      if (a.size() == 1 && (a[0]->kind == Kind::List || a[0]->kind == Kind::Tuple)) {
        chargeItems(a[0]->items.size());
        s->items = a[0]->items;
      }
      return s;
    }
    if (m == "collections" && n == "OrderedDict") {
      auto* d = make(Kind::Dict);
      if (a.size() == 1 && a[0]->kind == Kind::List) chargeItems(a[0]->items.size());
      if (a.size() == 1 && a[0]->kind == Kind::List)  // Python 2: OrderedDict([[k, v], ...])
        for (const auto* kv : a[0]->items)
          if ((kv->kind == Kind::List || kv->kind == Kind::Tuple) && kv->items.size() == 2) setItem(d, kv->items[0], kv->items[1]);
      return d;
    }
    auto* o = makeObject(*callable, args);
    if (isNumpyModule(m, "multiarray") && n == "scalar" && a.size() == 2) {
      DTypeInfo dt;
      std::string raw;
      if (readDType(a[0], dt) && (a[1]->kind == Kind::Bytes || (a[1]->kind == Kind::String && latin1Of(a[1], raw)))) {
        if (a[1]->kind == Kind::Bytes) raw = a[1]->bytes;
        toArray(o, dt, {}, false, raw);
      }
    } else if (isNumpyModule(m, "numeric") && n == "_frombuffer" && a.size() == 4) {
      // protocol 5, in-band: _frombuffer(buffer, dtype, shape, order)
      DTypeInfo dt;
      std::vector<std::size_t> shape;
      if (a[0]->kind == Kind::Bytes && readDType(a[1], dt) && readShape(a[2], shape) && a[3]->isText() && a[3]->bytes.size() == 1)
        toArray(o, dt, shape, a[3]->bytes == "F", a[0]->bytes);
    }
    return o;
  }

  // An encoding argument naming latin1, as Python 3 writes bytes at protocols 0 to 2.
  static bool isLatin1Name(const PickleValue* v) {
    if (!v->isText() || v->bytes.size() > 16) return false;
    const std::string enc = v->text();
    return enc == "latin1" || enc == "latin-1" || enc == "iso-8859-1";
  }

  bool readShape(const PickleValue* v, std::vector<std::size_t>& shape) {
    if (!v || v->kind != Kind::Tuple) return false;
    chargeItems(v->items.size());
    shape.clear();
    for (const auto* d : v->items) {
      if (d->kind != Kind::Int || d->integer < 0) return false;
      shape.push_back(static_cast<std::size_t>(d->integer));
    }
    return true;
  }

  // Turns `o` into an Array: checks the size, swaps big-endian data and reorders Fortran data.
  void toArray(PickleValue* o, const DTypeInfo& dt, const std::vector<std::size_t>& shape, bool fortran, std::string_view raw) {
    auto arr = std::make_shared<NpyArray>();
    arr->dtype = dt.type;
    arr->itemsize = dt.itemsize;
    arr->shape = shape;
    std::size_t count = 1;
    for (auto d : shape) {
      if (d != 0 && count > std::numeric_limits<std::size_t>::max() / d / std::max<std::size_t>(dt.itemsize, 1))
        in_.fail("numpy array shape " + shapeText(shape) + " is too large");
      count *= d;
    }
    const std::size_t need = count * dt.itemsize;
    if (raw.size() != need)
      in_.fail("numpy array of shape " + shapeText(shape) + " and dtype " + dtypeName(dt.type, dt.itemsize) + " needs " +
               std::to_string(need) + " bytes of data, the pickle holds " + std::to_string(raw.size()));
    charge(need);
    arr->data.resize(need);
    const auto* src = reinterpret_cast<const std::byte*>(raw.data());
    const std::size_t es = dt.itemsize;
    if (fortran && shape.size() > 1 && count > 0) {
      // Walk C order with a multi-index; the Fortran offset uses first-axis-fastest strides.
      std::vector<std::size_t> stride(shape.size()), idx(shape.size(), 0);
      std::size_t s = 1;
      for (std::size_t k = 0; k < shape.size(); ++k) { stride[k] = s; s *= shape[k]; }
      for (std::size_t c = 0; c < count; ++c) {
        std::size_t off = 0;
        for (std::size_t k = 0; k < shape.size(); ++k) off += idx[k] * stride[k];
        std::memcpy(arr->data.data() + c * es, src + off * es, es);
        for (std::size_t k = shape.size(); k-- > 0;) {
          if (++idx[k] < shape[k]) break;
          idx[k] = 0;
        }
      }
    } else if (need > 0) {
      std::memcpy(arr->data.data(), src, need);
    }
    if (dt.bigEndian) {
      const std::size_t unit = dt.type == DType::Unicode ? 4 : es;
      if (unit > 1)
        for (std::size_t i = 0; i + unit <= need; i += unit) std::reverse(arr->data.begin() + static_cast<std::ptrdiff_t>(i), arr->data.begin() + static_cast<std::ptrdiff_t>(i + unit));
    }
    o->kind = Kind::Array;
    o->array = std::move(arr);
  }

  // BUILD: sets the state; an ndarray made by _reconstruct becomes an Array here.
  void build(PickleValue* obj, PickleValue* st) {
    if (obj->kind != Kind::Object) in_.fail("BUILD on " + obj->describe() + ", not an object");
    obj->state = st;
    if (!(isNumpyModule(obj->module, "multiarray") && obj->name == "_reconstruct")) return;
    // ndarray state: (version, shape, dtype, is_fortran, data), or without the version.
    if (st->kind != Kind::Tuple || (st->items.size() != 5 && st->items.size() != 4)) return;  // e.g. a masked array
    const auto& s = st->items;
    const std::size_t o = s.size() == 5 ? 1 : 0;
    std::vector<std::size_t> shape;
    if (!readShape(s[o], shape)) in_.fail("numpy array state has a bad shape: " + s[o]->describe());
    DTypeInfo dt;
    if (!readDType(s[o + 1], dt)) return;  // object or other dtypes stay opaque
    const auto* data = s[o + 3];
    const auto* f = s[o + 2];
    const bool fortran = (f->kind == Kind::Bool && f->boolean) || (f->kind == Kind::Int && f->integer != 0);
    std::string raw;
    if (data->kind == Kind::Bytes) {
      toArray(obj, dt, shape, fortran, data->bytes);
    } else if (data->kind == Kind::String && latin1Of(data, raw)) {
      toArray(obj, dt, shape, fortran, raw);
    } else {
      in_.fail("numpy array state has " + data->describe() + " where the data bytes belong");
    }
  }

  // The key `k` compares as; a Python 2 str is compared by its latin1 text, converted once.
  DictKey keyOf(const PickleValue* k) {
    DictKey key;
    switch (k->kind) {
      case Kind::String: key.text = k->bytes; break;
      case Kind::Bytes:
        if (!k->latin1) {
          key.tag = 1;
          key.text = k->bytes;
        } else {
          auto [it, fresh] = latin1Text_.try_emplace(k);
          if (fresh) it->second = textOf(k);
          key.text = it->second;
        }
        break;
      case Kind::None: key.tag = 2; break;
      case Kind::Bool: key.tag = 3; key.bits = k->boolean; break;
      case Kind::Int: key.tag = 4; key.bits = static_cast<std::uint64_t>(k->integer); break;
      case Kind::Float:
        if (k->real == k->real) {  // NaN equals nothing, not even itself: identity, below
          const double v = k->real == 0 ? 0.0 : k->real;  // -0.0 == 0.0
          key.tag = 5;
          std::memcpy(&key.bits, &v, sizeof v);
          break;
        }
        [[fallthrough]];
      default: key.tag = 6; key.bits = reinterpret_cast<std::uintptr_t>(k); break;
    }
    charge(key.text.size());  // hashing it reads every character
    return key;
  }

  // A hash index per dict: SETITEMS of n keys is linear, not n^2 comparisons.
  void setItem(PickleValue* d, const PickleValue* key, const PickleValue* value) {
    if (d->kind != Kind::Dict && d->kind != Kind::Object) in_.fail("SETITEM on " + d->describe());
    auto& index = dictIndex_[d];
    const auto [it, inserted] = index.try_emplace(keyOf(key), d->entries.size());
    if (!inserted) {
      d->entries[it->second].second = value;
      return;
    }
    charge(kIndexEntryBytes);
    d->entries.emplace_back(key, value);
  }

  void appendItems(PickleValue* target, const std::vector<PickleValue*>& items) {
    if (target->kind != Kind::List && target->kind != Kind::Object && target->kind != Kind::Set)
      in_.fail("APPEND on " + target->describe());
    chargeItems(items.size());
    target->items.insert(target->items.end(), items.begin(), items.end());
  }

  PickleValue* memoGet(std::uint64_t i) {
    const auto it = memo_.find(i);
    if (it == memo_.end()) in_.fail("memo key " + std::to_string(i) + " was never stored");
    return it->second;
  }

  std::string textArg(PickleValue* v, const char* what) {
    if (!v->isText()) in_.fail(std::string(what) + " is " + v->describe() + ", not a string");
    return textOf(v);
  }

  void memoPut(std::uint64_t i) {
    charge(kIndexEntryBytes);
    memo_[i] = top();
  }

  void step(unsigned char op) {
    switch (op) {
      case 0x80: {  // PROTO
        const auto v = in_.u8();
        if (v > 5) in_.fail("pickle protocol " + std::to_string(v) + " is not supported (0 to 5)");
        break;
      }
      case 0x95: in_.take(8); break;  // FRAME: only a read-ahead hint
      case '(': chargeItems(1); marks_.push_back(stack_.size()); break;
      case '0': pop(); break;
      case '1': popMark(); break;
      case '2': push(top()); break;
      case 'N': push(make(Kind::None)); break;
      case 0x88: case 0x89: { auto* b = make(Kind::Bool); b->boolean = op == 0x88; push(b); break; }
      case 'I': {
        const auto l = in_.line();
        if (l == "00" || l == "01") { auto* b = make(Kind::Bool); b->boolean = l == "01"; push(b); }
        else push(makeInt(parseDecimal(l)));
        break;
      }
      case 'J': push(makeInt(static_cast<std::int32_t>(static_cast<std::uint32_t>(in_.uintLE(4))))); break;
      case 'K': push(makeInt(in_.u8())); break;
      case 'M': push(makeInt(static_cast<std::int64_t>(in_.uintLE(2)))); break;
      case 'L': push(makeInt(parseDecimal(in_.line()))); break;
      case 0x8a: { const auto n = in_.u8(); push(makeInt(parseLong(in_.take(n)))); break; }
      case 0x8b: {
        const auto n = static_cast<std::int32_t>(static_cast<std::uint32_t>(in_.uintLE(4)));
        if (n < 0) in_.fail("negative LONG4 length");
        push(makeInt(parseLong(in_.take(static_cast<std::uint64_t>(n)))));
        break;
      }
      case 'F': {
        auto l = in_.line();
        while (!l.empty() && l.front() == ' ') l.remove_prefix(1);
        double v = 0;
        const auto r = std::from_chars(l.data(), l.data() + l.size(), v);
        if (l.empty() || r.ec != std::errc{} || r.ptr != l.data() + l.size()) in_.fail("bad float '" + std::string(l) + "'");
        auto* f = make(Kind::Float); f->real = v; push(f);
        break;
      }
      case 'G': {  // big-endian IEEE double
        const auto s = in_.take(8);
        std::uint64_t u = 0;
        for (char c : s) u = (u << 8) | static_cast<unsigned char>(c);
        double v;
        std::memcpy(&v, &u, 8);
        auto* f = make(Kind::Float); f->real = v; push(f);
        break;
      }
      case 'S': push(makeBytes(parseQuoted(in_.line()), true)); break;
      case 'T': {
        const auto n = static_cast<std::int32_t>(static_cast<std::uint32_t>(in_.uintLE(4)));
        if (n < 0) in_.fail("negative BINSTRING length");
        push(makeBytes(in_.take(static_cast<std::uint64_t>(n)), true));
        break;
      }
      case 'U': { const auto n = in_.u8(); push(makeBytes(in_.take(n), true)); break; }
      case 'B': { const auto n = in_.uintLE(4); push(makeBytes(in_.take(n), false)); break; }
      case 'C': { const auto n = in_.u8(); push(makeBytes(in_.take(n), false)); break; }
      case 0x8e: case 0x96: { const auto n = in_.uintLE(8); push(makeBytes(in_.take(n), false)); break; }
      case 'V': push(makeString(parseRawUnicode(in_.line()))); break;
      case 'X': { const auto n = in_.uintLE(4); push(makeString(std::string(in_.take(n)))); break; }
      case 0x8c: { const auto n = in_.u8(); push(makeString(std::string(in_.take(n)))); break; }
      case 0x8d: { const auto n = in_.uintLE(8); push(makeString(std::string(in_.take(n)))); break; }
      case ')': push(make(Kind::Tuple)); break;
      case 't': push(tupleOf(popMark())); break;
      case 0x85: { auto* a = pop(); push(tupleOf({a})); break; }
      case 0x86: { auto* b = pop(); auto* a = pop(); push(tupleOf({a, b})); break; }
      case 0x87: { auto* c = pop(); auto* b = pop(); auto* a = pop(); push(tupleOf({a, b, c})); break; }
      case ']': push(make(Kind::List)); break;
      case 'l': { auto* l = make(Kind::List); const auto items = popMark(); chargeItems(items.size()); l->items.assign(items.begin(), items.end()); push(l); break; }
      case 'a': { auto* v = pop(); appendItems(top(), {v}); break; }
      case 'e': { const auto items = popMark(); appendItems(top(), items); break; }
      case '}': push(make(Kind::Dict)); break;
      case 'd': {
        const auto items = popMark();
        if (items.size() % 2) in_.fail("DICT with an odd number of items");
        auto* d = make(Kind::Dict);
        for (std::size_t i = 0; i < items.size(); i += 2) setItem(d, items[i], items[i + 1]);
        push(d);
        break;
      }
      case 's': { auto* v = pop(); auto* k = pop(); setItem(top(), k, v); break; }
      case 'u': {
        const auto items = popMark();
        if (items.size() % 2) in_.fail("SETITEMS with an odd number of items");
        auto* d = top();
        for (std::size_t i = 0; i < items.size(); i += 2) setItem(d, items[i], items[i + 1]);
        break;
      }
      case 0x8f: push(make(Kind::Set)); break;
      case 0x90: { const auto items = popMark(); appendItems(top(), items); break; }
      case 0x91: { auto* s = make(Kind::Set); const auto items = popMark(); chargeItems(items.size()); s->items.assign(items.begin(), items.end()); push(s); break; }
      case 'g': push(memoGet(static_cast<std::uint64_t>(parseDecimal(in_.line())))); break;
      case 'h': push(memoGet(in_.u8())); break;
      case 'j': push(memoGet(in_.uintLE(4))); break;
      case 'p': memoPut(static_cast<std::uint64_t>(parseDecimal(in_.line()))); break;
      case 'q': memoPut(in_.u8()); break;
      case 'r': memoPut(in_.uintLE(4)); break;
      case 0x94: memoPut(memo_.size()); break;
      case 'c': {
        std::string module(in_.line());
        std::string name(in_.line());
        push(makeGlobal(std::move(module), std::move(name)));
        break;
      }
      case 0x93: {
        auto* n = pop();
        auto* m = pop();
        push(makeGlobal(textArg(m, "STACK_GLOBAL module"), textArg(n, "STACK_GLOBAL name")));
        break;
      }
      case 'R': { auto* args = pop(); auto* f = pop(); push(call(f, args)); break; }
      case 0x81: {
        auto* args = pop();
        auto* cls = pop();
        if (cls->kind != Kind::Global) in_.fail("NEWOBJ on " + cls->describe() + ", not a class");
        push(makeObject(*cls, args));
        break;
      }
      case 0x92: {
        pop();  // kwargs
        auto* args = pop();
        auto* cls = pop();
        if (cls->kind != Kind::Global) in_.fail("NEWOBJ_EX on " + cls->describe() + ", not a class");
        push(makeObject(*cls, args));
        break;
      }
      case 'i': {
        std::string module(in_.line());
        std::string name(in_.line());
        auto* cls = makeGlobal(std::move(module), std::move(name));
        push(makeObject(*cls, tupleOf(popMark())));
        break;
      }
      case 'o': {
        auto items = popMark();
        if (items.empty() || items[0]->kind != Kind::Global) in_.fail("OBJ without a class");
        auto* cls = items[0];
        items.erase(items.begin());
        push(makeObject(*cls, tupleOf(std::move(items))));
        break;
      }
      case 'b': { auto* st = pop(); build(top(), st); break; }
      case 0x98: top(); break;  // READONLY_BUFFER: no effect on a value we only read
      case 'P': case 'Q': in_.fail("persistent ids are not supported");
      case 0x82: case 0x83: case 0x84: in_.fail("extension registry codes are not supported");
      case 0x97: in_.fail("out-of-band buffers are not supported");
      default: {
        static const char* hex = "0123456789abcdef";
        in_.fail(std::string("unknown opcode 0x") + hex[op >> 4] + hex[op & 15] + " (not a pickle, or a damaged one)");
      }
    }
  }

  static constexpr std::size_t kIndexEntryBytes = 64;  // one hash map node, roughly

  Reader in_;
  Pickle doc_;
  std::vector<PickleValue*> stack_;
  std::vector<std::size_t> marks_;
  std::unordered_map<std::uint64_t, PickleValue*> memo_;
  std::unordered_map<const PickleValue*, std::unordered_map<DictKey, std::size_t, DictKeyHash>> dictIndex_;
  std::unordered_map<const PickleValue*, std::string> latin1Text_;
  const std::size_t budget_;
  std::size_t spent_ = 0;
};

std::string PickleValue::text() const {
  if (kind == Kind::String) return bytes;
  if (kind == Kind::Bytes) return latin1ToUtf8(bytes);
  return {};
}

const PickleValue* PickleValue::find(std::string_view key) const {
  if (kind != Kind::Dict) return nullptr;
  for (const auto& [k, v] : entries)
    if (k->isText() && k->text() == key) return v;
  return nullptr;
}

std::string PickleValue::describe() const {
  switch (kind) {
    case Kind::None: return "None";
    case Kind::Bool: return "a bool";
    case Kind::Int: return "an int";
    case Kind::Float: return "a float";
    case Kind::Bytes: return latin1 ? "a str" : "bytes";
    case Kind::String: return "a str";
    case Kind::Tuple: return "a tuple of " + std::to_string(items.size());
    case Kind::List: return "a list of " + std::to_string(items.size());
    case Kind::Set: return "a set";
    case Kind::Dict: return "a dict";
    case Kind::Global: return "the class " + qualifiedName();
    case Kind::Object:
      if (isNumpyModule(module, "multiarray") && name == "_reconstruct") return "a numpy array of a dtype that is not read (object, bytes, complex...)";
      return "an object " + qualifiedName();
    case Kind::Array: return "a numpy array " + array->dtypeString() + " " + array->shapeString();
  }
  return "?";
}

Pickle parsePickle(std::span<const std::byte> bytes, const std::filesystem::path& source) {
  return PickleParser(bytes, source).run();
}

Pickle readPickle(const std::filesystem::path& path) {
  const auto bytes = readFileBytes(path);
  return parsePickle(bytes, path);
}

const NpyArray& pickleArray(const PickleValue& value, const std::filesystem::path& source, const std::string& what) {
  const PickleValue* v = &value;
  // A Ch wraps its array under 'x' (chumpy's Ch.__getstate__ returns its __dict__); Ch
  // subclasses that wrap another Ch keep it under 'a'. Bounded, as cycles are possible.
  for (int depth = 0; depth < 16 && isChumpy(*v); ++depth) {
    const PickleValue* inner = v->state ? v->state->find("x") : nullptr;
    if (!inner && v->state) {
      inner = v->state->find("a");
      // Binary ops (add, multiply...) hold 'a' and 'b': their value is not 'a', so refuse.
      if (inner && v->state->find("b"))
        throw FormatError(source, "'" + what + "' is a chumpy " + v->name + " computed from several arrays, not a wrapped array");
    }
    if (!inner) throw FormatError(source, "'" + what + "' is a chumpy " + v->name + " without a wrapped array ('x' or 'a')");
    v = inner;
  }
  if (v->kind == PickleValue::Kind::Object && isNumpyModule(v->module, "multiarray") && v->name == "_reconstruct")
    throw FormatError(source, "'" + what + "' is " + v->describe());
  if (v->kind != PickleValue::Kind::Array)
    throw FormatError(source, "'" + what + "' is " + v->describe() + ", expected a numpy array");
  return *v->array;
}

NpyArray pickleDenseMatrix(const PickleValue& value, const std::filesystem::path& source, const std::string& what,
                           const std::vector<std::size_t>& expectedShape) {
  // The shape is checked before anything is allocated: a sparse matrix's shape has no bytes in
  // the file behind it.
  const auto checkShape = [&](const std::vector<std::size_t>& shape, const std::string& kind) {
    if (!expectedShape.empty() && shape != expectedShape)
      throw FormatError(source, "'" + what + "'" + kind + " has shape " + shapeText(shape) + ", expected " + shapeText(expectedShape));
  };
  const bool sparse = value.kind == PickleValue::Kind::Object && value.module.rfind("scipy.sparse", 0) == 0;
  if (!sparse) {
    const NpyArray& a = pickleArray(value, source, what);
    if (a.shape.size() != 2) throw FormatError(source, "'" + what + "' has shape " + a.shapeString() + ", expected a matrix");
    checkShape(a.shape, "");
    NpyArray out;
    try {
      out = NpyArray::from<double>(a.shape, a.asDoubles());
    } catch (const std::invalid_argument& e) {
      throw FormatError(source, "'" + what + "': " + e.what());
    }
    return out;
  }
  const bool csc = value.name == "csc_matrix" || value.name == "csc_array";
  const bool csr = value.name == "csr_matrix" || value.name == "csr_array";
  auto bad = [&](const std::string& why) -> FormatError {
    return FormatError(source, "'" + what + "' (" + value.qualifiedName() + ") " + why);
  };
  if (!csc && !csr) throw bad("is not a csc or csr sparse matrix");
  const PickleValue* st = value.state;
  if (!st || st->kind != PickleValue::Kind::Dict) throw bad("has no state dict");
  const PickleValue* shapeV = st->find("_shape");
  if (!shapeV) shapeV = st->find("shape");
  if (!shapeV || shapeV->kind != PickleValue::Kind::Tuple || shapeV->items.size() != 2 ||
      shapeV->items[0]->kind != PickleValue::Kind::Int || shapeV->items[1]->kind != PickleValue::Kind::Int ||
      shapeV->items[0]->integer < 0 || shapeV->items[1]->integer < 0)
    throw bad("has no (rows, cols) shape");
  const auto rows = static_cast<std::size_t>(shapeV->items[0]->integer);
  const auto cols = static_cast<std::size_t>(shapeV->items[1]->integer);
  checkShape({rows, cols}, " (" + value.qualifiedName() + ")");
  if (rows != 0 && cols > kMaxDenseCells / rows)
    throw bad("has shape " + shapeText({rows, cols}) + ", more than " + std::to_string(kMaxDenseCells) + " cells to make dense");
  auto field = [&](const char* key) -> const NpyArray& {
    const PickleValue* f = st->find(key);
    if (!f) throw bad(std::string("has no '") + key + "'");
    return pickleArray(*f, source, what + "." + key);
  };
  std::vector<double> data;
  std::vector<double> indices, indptr;
  try {
    data = field("data").asDoubles();
    indices = field("indices").asDoubles();
    indptr = field("indptr").asDoubles();
  } catch (const std::invalid_argument& e) {
    throw bad(e.what());
  }
  const std::size_t outer = csc ? cols : rows, inner = csc ? rows : cols;
  if (indptr.size() != outer + 1) throw bad("has " + std::to_string(indptr.size()) + " indptr entries, expected " + std::to_string(outer + 1));
  if (indices.size() != data.size()) throw bad("has different numbers of indices and data");
  std::vector<double> dense(rows * cols, 0.0);
  for (std::size_t o = 0; o < outer; ++o) {
    const double b = indptr[o], e = indptr[o + 1];
    if (!(b >= 0 && b <= e && e <= static_cast<double>(data.size()))) throw bad("has a bad indptr");
    for (auto k = static_cast<std::size_t>(b); k < static_cast<std::size_t>(e); ++k) {
      const double i = indices[k];
      if (!(i >= 0 && i < static_cast<double>(inner))) throw bad("has an index out of range");
      const auto in = static_cast<std::size_t>(i);
      dense[csc ? in * cols + o : o * cols + in] += data[k];  // duplicates add up, as scipy's toarray()
    }
  }
  return NpyArray::from<double>({rows, cols}, dense);
}

}  // namespace hocap::io
