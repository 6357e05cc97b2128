// Document and Node: typed reads of a toml++ tree with source positions, read tracking and
// command-line overrides. See docs/config-reader.md.
#include "geosph/core/config/document.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cerrno>
#include <cfloat>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>
#include <unordered_map>
#include <utility>

namespace geosph::config {

namespace detail {

struct DocumentState {
  struct Reads {
    std::vector<std::string> order;  // keys in the order the program first asked for them
    std::set<std::string, std::less<>> known;
  };

  std::string source_name;
  toml::table root;
  std::set<std::string, std::less<>> override_sources;  // "--set key=value" texts
  std::unordered_map<const toml::table*, Reads> reads;

  void mark(const toml::table* t, std::string_view key) {
    Reads& r = reads[t];
    if (r.known.find(key) == r.known.end()) {
      r.known.emplace(key);
      r.order.emplace_back(key);
    }
  }
  const Reads* reads_of(const toml::table* t) const {
    const auto it = reads.find(t);
    return it == reads.end() ? nullptr : &it->second;
  }
  bool from_override(const toml::source_region& src) const {
    return src.path && override_sources.find(*src.path) != override_sources.end();
  }
  Location location_of(const toml::node& n) const {
    const toml::source_region& src = n.source();
    if (from_override(src)) return Location{*src.path, 0, 0};
    return Location{source_name, static_cast<int>(src.begin.line),
                    static_cast<int>(src.begin.column)};
  }
  /// An unknown key is reported at the key itself, unless an override set it.
  Location location_of_key(const toml::key& k, const toml::node& value) const {
    if (from_override(value.source())) return location_of(value);
    const toml::source_region& src = k.source();
    if (src.begin.line > 0 && !from_override(src)) {
      return Location{source_name, static_cast<int>(src.begin.line),
                      static_cast<int>(src.begin.column)};
    }
    return location_of(value);
  }
};

}  // namespace detail

namespace {

using detail::DocumentState;
using detail::format_real;

constexpr std::string_view kValueKey = "__geosph_override_value";

// ---- text helpers -----------------------------------------------------------------------------

bool is_bare_key(std::string_view k) {
  if (k.empty()) return false;
  for (const char c : k) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

/// A TOML basic string literal: "text" with escapes.
std::string quote_string(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      default:
        if (c < 0x20 || c == 0x7f) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04X", static_cast<unsigned>(c));
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  out += '"';
  return out;
}

std::string format_key(std::string_view k) {
  return is_bare_key(k) ? std::string(k) : quote_string(k);
}

std::string join_path(const std::string& base, std::string_view key) {
  return base.empty() ? format_key(key) : base + "." + format_key(key);
}

std::string index_path(const std::string& base, std::size_t i) {
  return base + "[" + std::to_string(i) + "]";
}

/// A float as TOML would write it: always with a '.', an exponent, inf or nan.
std::string real_literal(double v) {
  std::string t = format_real(v);
  if (t.find_first_of(".eni") == std::string::npos) t += ".0";
  return t;
}

std::string shorten(std::string_view s) {
  constexpr std::size_t limit = 60;
  if (s.size() <= limit) return std::string(s);
  return std::string(s.substr(0, limit)) + "...";
}

template <class V>
std::string stream_text(const V& v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// What a node is, for "got ..." in messages: `string "three"`, `integer 3`, `table`.
std::string describe_node(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::string: return "string " + quote_string(shorten(n.as_string()->get()));
    case toml::node_type::integer: return "integer " + std::to_string(n.as_integer()->get());
    case toml::node_type::floating_point:
      return "floating-point number " + real_literal(n.as_floating_point()->get());
    case toml::node_type::boolean:
      return std::string("boolean ") + (n.as_boolean()->get() ? "true" : "false");
    case toml::node_type::table: return "table";
    case toml::node_type::array: {
      const std::size_t size = n.as_array()->size();
      if (size == 0) return "empty array";
      return "array of " + std::to_string(size) + (size == 1 ? " element" : " elements");
    }
    case toml::node_type::date: return "date " + stream_text(*n.as_date());
    case toml::node_type::time: return "time " + stream_text(*n.as_time());
    case toml::node_type::date_time: return "date-time " + stream_text(*n.as_date_time());
    default: return "nothing";
  }
}

/// The value alone, for range errors ("got -3").
std::string value_text(const toml::node& n) {
  if (const auto* i = n.as_integer()) return std::to_string(i->get());
  if (const auto* f = n.as_floating_point()) return real_literal(f->get());
  return describe_node(n);
}

std::string with_bound(const std::string& expected, const std::string& bound) {
  return bound.empty() ? expected : expected + " " + bound;
}

[[noreturn]] void throw_wrong(const DocumentState& s, const toml::node& n, const std::string& path,
                              const std::string& expected) {
  throw ConfigError(s.location_of(n), path, "expected " + expected + ", got " + describe_node(n));
}

// ---- conversions ------------------------------------------------------------------------------

template <class T>
struct Conv;

template <>
struct Conv<double> {
  static std::string expected() { return "a number"; }
  static std::string example() { return "1.0"; }
  static double from(const DocumentState& s, const toml::node& n, const std::string& path,
                     const std::string& expected) {
    if (const auto* f = n.as_floating_point()) {
      // TOML has inf and nan literals; no quantity of a case is either (issue 26: E = inf passed
      // `check` with a stable dt of 0 s, a NaN initial stress ran to "completed"). Every number,
      // vector and tensor component included, comes through here.
      if (!std::isfinite(f->get()))
        throw ConfigError(s.location_of(n), path, "expected " + expected + " (finite), got " + value_text(n));
      return f->get();
    }
    if (const auto* i = n.as_integer()) return static_cast<double>(i->get());
    throw_wrong(s, n, path, expected);
  }
};

template <>
struct Conv<float> {
  static std::string expected() { return "a number"; }
  static std::string example() { return "1.0"; }
  static float from(const DocumentState& s, const toml::node& n, const std::string& path,
                    const std::string& expected) {
    const double d = Conv<double>::from(s, n, path, expected);
    if (std::isfinite(d) && std::fabs(d) > static_cast<double>(FLT_MAX)) {
      throw ConfigError(s.location_of(n), path,
                        "expected " + expected + " within single precision (|x| <= " +
                            format_real(FLT_MAX, true) + "), got " + value_text(n));
    }
    return static_cast<float>(d);
  }
};

template <>
struct Conv<std::int64_t> {
  static std::string expected() { return "an integer"; }
  static std::string example() { return "1"; }
  static std::int64_t from(const DocumentState& s, const toml::node& n, const std::string& path,
                           const std::string& expected) {
    if (const auto* i = n.as_integer()) return i->get();
    throw_wrong(s, n, path, expected);
  }
};

template <>
struct Conv<int> {
  static std::string expected() { return "an integer"; }
  static std::string example() { return "1"; }
  static int from(const DocumentState& s, const toml::node& n, const std::string& path,
                  const std::string& expected) {
    const std::int64_t v = Conv<std::int64_t>::from(s, n, path, expected);
    if (v < INT_MIN || v > INT_MAX) {
      throw ConfigError(s.location_of(n), path,
                        "expected " + expected + " in the 32-bit range [" +
                            std::to_string(INT_MIN) + ", " + std::to_string(INT_MAX) + "], got " +
                            value_text(n));
    }
    return static_cast<int>(v);
  }
};

template <>
struct Conv<bool> {
  static std::string expected() { return "a boolean (true or false)"; }
  static std::string example() { return "true"; }
  static bool from(const DocumentState& s, const toml::node& n, const std::string& path,
                   const std::string& expected) {
    if (const auto* b = n.as_boolean()) return b->get();
    throw_wrong(s, n, path, expected);
  }
};

template <>
struct Conv<std::string> {
  static std::string expected() { return "a string"; }
  static std::string example() { return "\"...\""; }
  static std::string from(const DocumentState& s, const toml::node& n, const std::string& path,
                          const std::string& expected) {
    if (const auto* str = n.as_string()) return str->get();
    throw_wrong(s, n, path, expected);
  }
};

template <class E>
struct ElementWords;
template <>
struct ElementWords<double> {
  static constexpr const char* plural = "numbers";
  static constexpr const char* example = "[1.0, 2.0]";
};
template <>
struct ElementWords<std::int64_t> {
  static constexpr const char* plural = "integers";
  static constexpr const char* example = "[1, 2]";
};
template <>
struct ElementWords<std::string> {
  static constexpr const char* plural = "strings";
  static constexpr const char* example = "[\"a\", \"b\"]";
};

template <class E>
struct Conv<std::vector<E>> {
  static std::string expected() { return std::string("an array of ") + ElementWords<E>::plural; }
  static std::string example() { return ElementWords<E>::example; }
  static std::vector<E> from(const DocumentState& s, const toml::node& n, const std::string& path,
                             const std::string& expected) {
    const auto* arr = n.as_array();
    if (!arr) throw_wrong(s, n, path, expected);
    std::vector<E> out;
    out.reserve(arr->size());
    for (std::size_t i = 0; i < arr->size(); ++i) {
      out.push_back(Conv<E>::from(s, *arr->get(i), index_path(path, i), Conv<E>::expected()));
    }
    return out;
  }
};

template <std::size_t N>
struct Conv<std::array<double, N>> {
  static std::string expected() { return "an array of " + std::to_string(N) + " numbers"; }
  static std::string example() {
    std::string t = "[";
    for (std::size_t i = 0; i < N; ++i) t += i ? ", 0.0" : "0.0";
    return t + "]";
  }
  static std::array<double, N> from(const DocumentState& s, const toml::node& n,
                                    const std::string& path, const std::string& expected) {
    const auto* arr = n.as_array();
    if (!arr || arr->size() != N) throw_wrong(s, n, path, expected);
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) {
      out[i] = Conv<double>::from(s, *arr->get(i), index_path(path, i), Conv<double>::expected());
    }
    return out;
  }
};

/// A value inside the bound, for "e.g. key = ..." in missing-key messages.
template <class T>
T example_value(const Bound<T>& b) {
  using K = typename Bound<T>::Kind;
  constexpr T one = T(1);
  switch (b.kind) {
    case K::any: return one;
    case K::at_least: return b.lo;
    case K::at_most: return b.hi;
    case K::closed: return b.lo;
    case K::greater_than:
      if constexpr (std::is_integral_v<T>) {
        return b.lo < std::numeric_limits<T>::max() ? T(b.lo + 1) : b.lo;
      } else {
        return b.lo > 0 ? T(2 * b.lo) : T(b.lo + one);
      }
    case K::less_than:
      if constexpr (std::is_integral_v<T>) {
        return b.hi > std::numeric_limits<T>::min() ? T(b.hi - 1) : b.hi;
      } else {
        return b.hi < 0 ? T(2 * b.hi) : T(b.hi - one);
      }
    case K::open:
      if constexpr (std::is_integral_v<T>) {
        return T(b.lo + 1);
      } else {
        return T(b.lo + (b.hi - b.lo) / 2);
      }
  }
  return one;
}

template <class T>
std::string example_literal(T v) {
  if constexpr (std::is_integral_v<T>) {
    return std::to_string(v);
  } else {
    std::string t = detail::format_real(static_cast<double>(v), std::is_same_v<T, float>);
    if (t.find_first_of(".eni") == std::string::npos) t += ".0";
    return t;
  }
}

std::string missing_message(std::string_view key, const std::string& expected,
                            const std::string& example) {
  return "missing key (expected " + expected + ", e.g. " + format_key(key) + " = " + example + ")";
}

std::string choice_list(std::initializer_list<std::string_view> choices) {
  std::string t;
  for (const auto c : choices) {
    if (!t.empty()) t += ", ";
    t += quote_string(c);
  }
  return t;
}

/// (override?, line, column): source order, override-created entries last.
struct SourceOrder {
  bool override_ = false;
  int line = 0;
  int column = 0;
  bool operator<(const SourceOrder& o) const {
    if (override_ != o.override_) return !override_;
    if (line != o.line) return line < o.line;
    return column < o.column;
  }
};
SourceOrder order_of(const Location& l) { return SourceOrder{is_override(l), l.line, l.column}; }

const toml::table& table_at(const void* p) { return *static_cast<const toml::table*>(p); }

// ---- overrides --------------------------------------------------------------------------------

struct PathPart {
  std::string name;
  bool indexed = false;
  std::size_t index = 0;
};

bool parse_override_path(std::string_view text, std::vector<PathPart>& parts) {
  parts.clear();
  std::size_t pos = 0;
  while (true) {
    PathPart part;
    const std::size_t start = pos;
    while (pos < text.size() && text[pos] != '.' && text[pos] != '[') ++pos;
    part.name = std::string(text.substr(start, pos - start));
    if (!is_bare_key(part.name)) return false;
    if (pos < text.size() && text[pos] == '[') {
      const std::size_t close = text.find(']', pos);
      if (close == std::string_view::npos || close == pos + 1) return false;
      const std::string_view digits = text.substr(pos + 1, close - pos - 1);
      if (digits.size() > 9) return false;
      std::size_t value = 0;
      for (const char c : digits) {
        if (c < '0' || c > '9') return false;
        value = value * 10 + static_cast<std::size_t>(c - '0');
      }
      part.indexed = true;
      part.index = value;
      pos = close + 1;
    }
    parts.push_back(std::move(part));
    if (pos == text.size()) return true;
    if (text[pos] != '.') return false;
    ++pos;
  }
}

std::string_view trim(std::string_view s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string_view::npos) return {};
  const auto e = s.find_last_not_of(" \t");
  return s.substr(b, e - b + 1);
}

/// Parse `value` as a TOML value (else as a bare string), with the override text as its source.
toml::table parse_override_value(std::string_view value, const Location& where,
                                 const std::string& key_path) {
  const std::string_view source(where.file);
  try {
    toml::table t = toml::parse(std::string(kValueKey) + " = " + std::string(value), source);
    const toml::node* n = t.get(kValueKey);
    const bool date_like = n && (n->is_date() || n->is_time() || n->is_date_time());
    if (t.size() == 1 && n && !date_like) return t;
  } catch (const toml::parse_error&) {
    // not a TOML value: taken as a bare string below
  }
  try {
    return toml::parse(std::string(kValueKey) + " = " + quote_string(value), source);
  } catch (const toml::parse_error& e) {
    throw ConfigError(where, key_path,
                      "cannot use the value as a string: " + std::string(e.description()));
  }
}

void apply_override(DocumentState& s, const std::string& text) {
  const Location where{"--set " + text, 0, 0};
  s.override_sources.insert(where.file);
  const auto eq = text.find('=');
  if (eq == std::string::npos) {
    throw ConfigError(where, "",
                      "expected key.path=value (e.g. run.dt=1e-6 or bodies[0].density=2500)");
  }
  const std::string key_path(trim(std::string_view(text).substr(0, eq)));
  const std::string_view value = trim(std::string_view(text).substr(eq + 1));
  std::vector<PathPart> parts;
  if (!parse_override_path(key_path, parts)) {
    throw ConfigError(where, key_path,
                      "bad key path (expected bare keys separated by '.', each optionally "
                      "followed by [index], e.g. run.dt=1e-6 or bodies[0].density=2500)");
  }
  toml::table parsed = parse_override_value(value, where, key_path);
  toml::node& new_value = *parsed.get(kValueKey);

  toml::table* cur = &s.root;
  std::string prefix;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    const PathPart& part = parts[i];
    const bool last = i + 1 == parts.size();
    const std::string name_path = join_path(prefix, part.name);
    toml::node* n = cur->get(part.name);
    if (part.indexed) {
      const std::string elem_path = index_path(name_path, part.index);
      if (!n) {
        throw ConfigError(where, key_path,
                          "cannot set " + elem_path + ": " + name_path +
                              " is not set (an override can only address existing array "
                              "elements)");
      }
      toml::array* arr = n->as_array();
      if (!arr) {
        throw ConfigError(where, key_path,
                          "cannot set " + elem_path + ": " + name_path + " holds " +
                              describe_node(*n) + ", not an array");
      }
      if (part.index >= arr->size()) {
        throw ConfigError(where, key_path,
                          "index " + std::to_string(part.index) + " is out of range (" + name_path +
                              " has " + std::to_string(arr->size()) +
                              (arr->size() == 1 ? " element)" : " elements)"));
      }
      if (last) {
        const auto pos = arr->cbegin() + static_cast<std::ptrdiff_t>(part.index);
        new_value.visit([&](auto& v) { arr->replace(pos, std::move(v)); });
        return;
      }
      toml::node* elem = arr->get(part.index);
      if (!elem->is_table()) {
        throw ConfigError(where, key_path,
                          "cannot set " + key_path + ": " + elem_path + " holds " +
                              describe_node(*elem) + ", not a table");
      }
      cur = elem->as_table();
      prefix = elem_path;
      continue;
    }
    if (last) {
      new_value.visit([&](auto& v) { cur->insert_or_assign(part.name, std::move(v)); });
      return;
    }
    if (!n) {
      toml::table fresh =
          toml::parse(std::string(kValueKey) + " = {}", std::string_view(where.file));
      toml::table* t = fresh.get(kValueKey)->as_table();
      t->is_inline(false);
      cur->insert_or_assign(part.name, std::move(*t));
      n = cur->get(part.name);
    } else if (!n->is_table()) {
      throw ConfigError(where, key_path,
                        "cannot set " + key_path + ": " + name_path + " holds " +
                            describe_node(*n) + ", not a table");
    }
    cur = n->as_table();
    prefix = name_path;
  }
}

// ---- unknown keys -----------------------------------------------------------------------------

void collect_unknown(const DocumentState& s, const toml::table& t, const std::string& path,
                     std::vector<ConfigError>& out) {
  const DocumentState::Reads* reads = s.reads_of(&t);
  for (auto&& [k, v] : t) {
    const std::string p = join_path(path, k.str());
    if (!reads || reads->known.find(k.str()) == reads->known.end()) {
      std::string message = "unknown key (";
      if (!reads || reads->order.empty()) {
        message += "no keys are known here)";
      } else {
        message += "known keys here: ";
        for (std::size_t i = 0; i < reads->order.size(); ++i) {
          if (i) message += ", ";
          message += format_key(reads->order[i]);
        }
        message += ")";
      }
      out.emplace_back(s.location_of_key(k, v), p, std::move(message));
      continue;
    }
    if (const auto* sub = v.as_table()) {
      collect_unknown(s, *sub, p, out);
    } else if (const auto* arr = v.as_array()) {
      for (std::size_t i = 0; i < arr->size(); ++i) {
        if (const auto* e = arr->get(i)->as_table()) collect_unknown(s, *e, index_path(p, i), out);
      }
    }
  }
}

using Entry = std::pair<const toml::key*, const toml::node*>;

/// The entries of a table in source order (override-created ones last, in key order).
std::vector<Entry> entries_in_source_order(const DocumentState& s, const toml::table& t) {
  std::vector<std::pair<SourceOrder, Entry>> tmp;
  tmp.reserve(t.size());
  for (auto&& [k, v] : t) tmp.emplace_back(order_of(s.location_of_key(k, v)), Entry{&k, &v});
  std::stable_sort(tmp.begin(), tmp.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<Entry> out;
  out.reserve(tmp.size());
  for (const auto& e : tmp) out.push_back(e.second);
  return out;
}

// ---- TOML output ------------------------------------------------------------------------------
// toml++'s formatter writes floats with 17 digits (1e-6 -> 9.9999999999999995e-07); this writer
// uses the shortest text that reads back to the same double, so the dump is exact and readable.

bool is_array_of_tables(const toml::node& n) {
  const auto* arr = n.as_array();
  if (!arr || arr->empty()) return false;
  for (const auto& e : *arr) {
    if (!e.is_table() || e.as_table()->is_inline()) return false;
  }
  return true;
}

bool is_section(const toml::node& n) {
  return (n.is_table() && !n.as_table()->is_inline()) || is_array_of_tables(n);
}

void write_value(const DocumentState& s, const toml::node& n, std::string& out) {
  switch (n.type()) {
    case toml::node_type::string: out += quote_string(n.as_string()->get()); break;
    case toml::node_type::integer: out += std::to_string(n.as_integer()->get()); break;
    case toml::node_type::floating_point: out += real_literal(n.as_floating_point()->get()); break;
    case toml::node_type::boolean: out += n.as_boolean()->get() ? "true" : "false"; break;
    case toml::node_type::date: out += stream_text(*n.as_date()); break;
    case toml::node_type::time: out += stream_text(*n.as_time()); break;
    case toml::node_type::date_time: out += stream_text(*n.as_date_time()); break;
    case toml::node_type::array: {
      out += "[";
      bool first = true;
      for (const auto& e : *n.as_array()) {
        out += first ? "" : ", ";
        first = false;
        write_value(s, e, out);
      }
      out += "]";
      break;
    }
    case toml::node_type::table: {
      const auto& t = *n.as_table();
      if (t.empty()) {
        out += "{}";
        break;
      }
      out += "{ ";
      bool first = true;
      for (const auto& [k, v] : entries_in_source_order(s, t)) {
        out += first ? "" : ", ";
        first = false;
        out += format_key(k->str());
        out += " = ";
        write_value(s, *v, out);
      }
      out += " }";
      break;
    }
    default: break;
  }
}

/// Writes the key = value lines of `t`, then its sub-tables and arrays of tables as sections.
/// `header` is "" for the root; `element` says `t` is one element of an array of tables.
void write_table(const DocumentState& s, const toml::table& t, const std::string& header,
                 bool element, std::string& out) {
  const std::vector<Entry> entries = entries_in_source_order(s, t);
  bool has_values = false;
  bool has_sections = false;
  for (const auto& [k, v] : entries) (is_section(*v) ? has_sections : has_values) = true;
  if (!header.empty() && (element || has_values || !has_sections)) {
    if (!out.empty()) out += "\n";
    out += element ? "[[" + header + "]]\n" : "[" + header + "]\n";
  }
  for (const auto& [k, v] : entries) {
    if (is_section(*v)) continue;
    out += format_key(k->str());
    out += " = ";
    write_value(s, *v, out);
    out += "\n";
  }
  for (const auto& [k, v] : entries) {
    const std::string sub =
        header.empty() ? format_key(k->str()) : header + "." + format_key(k->str());
    if (is_array_of_tables(*v)) {
      for (const auto& e : *v->as_array()) write_table(s, *e.as_table(), sub, true, out);
    } else if (is_section(*v)) {
      write_table(s, *v->as_table(), sub, false, out);
    }
  }
}

}  // namespace

// ---- Node -------------------------------------------------------------------------------------

Node::Node(std::shared_ptr<detail::DocumentState> state, const void* table, std::string path)
    : state_(std::move(state)), table_(table), path_(std::move(path)) {}

std::string Node::path() const { return path_; }

Location Node::location() const {
  Location l = state_->location_of(table_at(table_));
  if (table_ == &state_->root && l.line == 0) {
    l.line = 1;
    l.column = 1;
  }
  return l;
}

Location Node::location(std::string_view key) const {
  const toml::node* n = table_at(table_).get(key);
  return n ? state_->location_of(*n) : location();
}

bool Node::has(std::string_view key) const { return table_at(table_).contains(key); }

std::vector<std::string> Node::keys() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : entries_in_source_order(*state_, table_at(table_))) {
    out.emplace_back(k->str());
  }
  return out;
}

template <class T>
T Node::read(std::string_view key, const T* fallback) const {
  const toml::table& t = table_at(table_);
  state_->mark(&t, key);
  const toml::node* n = t.get(key);
  if (!n) {
    if (fallback) return *fallback;
    throw ConfigError(location(), join_path(path_, key),
                      missing_message(key, Conv<T>::expected(), Conv<T>::example()));
  }
  return Conv<T>::from(*state_, *n, join_path(path_, key), Conv<T>::expected());
}

template <class T>
T Node::read_bounded(std::string_view key, const T* fallback, const Bound<T>& bound) const {
  const toml::table& t = table_at(table_);
  state_->mark(&t, key);
  const std::string expected = with_bound(Conv<T>::expected(), bound.describe());
  const toml::node* n = t.get(key);
  if (!n) {
    if (fallback) return *fallback;
    throw ConfigError(location(), join_path(path_, key),
                      missing_message(key, expected, example_literal(example_value(bound))));
  }
  const std::string p = join_path(path_, key);
  const T v = Conv<T>::from(*state_, *n, p, expected);
  if (!bound.ok(v)) {
    throw ConfigError(state_->location_of(*n), p,
                      "expected " + expected + ", got " + value_text(*n));
  }
  return v;
}

namespace {
std::string choice_read(const DocumentState& s, const toml::node* n, const std::string& path,
                        const Location& table_location, std::string_view key,
                        const std::string* fallback,
                        std::initializer_list<std::string_view> choices) {
  const std::string expected = "one of " + choice_list(choices);
  if (!n) {
    if (fallback) return *fallback;
    const std::string example = choices.size() ? quote_string(*choices.begin()) : "\"...\"";
    throw ConfigError(table_location, path, missing_message(key, expected, example));
  }
  const auto* str = n->as_string();
  if (!str) throw_wrong(s, *n, path, expected);
  const std::string& v = str->get();
  for (const auto c : choices) {
    if (v == c) return v;
  }
  throw ConfigError(s.location_of(*n), path,
                    "expected " + expected + ", got " + quote_string(shorten(v)));
}
}  // namespace

std::string Node::get_choice(std::string_view key,
                             std::initializer_list<std::string_view> choices) const {
  const toml::table& t = table_at(table_);
  state_->mark(&t, key);
  return choice_read(*state_, t.get(key), join_path(path_, key), location(), key, nullptr, choices);
}

std::string Node::get_choice_or(std::string_view key, std::string fallback,
                                std::initializer_list<std::string_view> choices) const {
  const toml::table& t = table_at(table_);
  state_->mark(&t, key);
  return choice_read(*state_, t.get(key), join_path(path_, key), location(), key, &fallback,
                     choices);
}

Node Node::table(std::string_view key) const {
  const toml::table& t = table_at(table_);
  state_->mark(&t, key);
  const std::string p = join_path(path_, key);
  const toml::node* n = t.get(key);
  if (!n) {
    const std::string example =
        p.find('[') == std::string::npos ? "[" + p + "]" : format_key(key) + " = { ... }";
    throw ConfigError(location(), p, "missing key (expected a table, e.g. " + example + ")");
  }
  if (!n->is_table()) throw_wrong(*state_, *n, p, "a table");
  return Node(state_, n->as_table(), p);
}

std::optional<Node> Node::optional_table(std::string_view key) const {
  const toml::table& t = table_at(table_);
  state_->mark(&t, key);
  const toml::node* n = t.get(key);
  if (!n) return std::nullopt;
  const std::string p = join_path(path_, key);
  if (!n->is_table()) throw_wrong(*state_, *n, p, "a table");
  return Node(state_, n->as_table(), p);
}

std::vector<Node> Node::tables(std::string_view key) const {
  const toml::table& t = table_at(table_);
  state_->mark(&t, key);
  const toml::node* n = t.get(key);
  if (!n) return {};
  const std::string p = join_path(path_, key);
  const auto* arr = n->as_array();
  if (!arr) {
    const std::string hint = n->is_table()
                                 ? " (write [[" + p + "]] for each element, not [" + p + "])"
                                 : " ([[" + p + "]])";
    throw_wrong(*state_, *n, p, "an array of tables" + hint);
  }
  std::vector<Node> out;
  out.reserve(arr->size());
  for (std::size_t i = 0; i < arr->size(); ++i) {
    const toml::node* e = arr->get(i);
    const std::string ep = index_path(p, i);
    if (!e->is_table())
      throw_wrong(*state_, *e, ep, "a table (element of the array of tables " + p + ")");
    out.push_back(Node(state_, e->as_table(), ep));
  }
  return out;
}

void Node::fail(std::string_view key, const std::string& message) const {
  throw ConfigError(location(key), join_path(path_, key), message);
}

void Node::fail(const std::string& message) const { throw ConfigError(location(), path_, message); }

// ---- Document ---------------------------------------------------------------------------------

Document::Document(std::shared_ptr<detail::DocumentState> state) : state_(std::move(state)) {}

Document Document::parse(std::string_view text, std::string source_name,
                         const std::vector<std::string>& overrides) {
  auto state = std::make_shared<detail::DocumentState>();
  state->source_name = std::move(source_name);
  try {
    state->root = toml::parse(text, std::string_view(state->source_name));
  } catch (const toml::parse_error& e) {
    const auto& src = e.source();
    throw ConfigError(Location{state->source_name, static_cast<int>(src.begin.line),
                               static_cast<int>(src.begin.column)},
                      "", "TOML syntax error: " + std::string(e.description()));
  }
  for (const auto& o : overrides) apply_override(*state, o);
  return Document(std::move(state));
}

Document Document::load(const std::filesystem::path& file,
                        const std::vector<std::string>& overrides) {
  const std::string name = file.string();
  const Location where{name, 0, 0};
  std::error_code ec;
  const auto status = std::filesystem::status(file, ec);
  if (ec || !std::filesystem::exists(status)) {
    const std::string reason = ec ? ec.message() : std::strerror(ENOENT);
    throw ConfigError(where, "", "cannot read the configuration file: " + reason);
  }
  if (std::filesystem::is_directory(status)) {
    throw ConfigError(where, "",
                      "cannot read the configuration file: " + std::string(std::strerror(EISDIR)));
  }
  errno = 0;
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw ConfigError(where, "",
                      "cannot read the configuration file: " +
                          std::string(err ? std::strerror(err) : "cannot open"));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    throw ConfigError(where, "", "cannot read the configuration file: read error");
  }
  return parse(text.str(), name, overrides);
}

Node Document::root() const { return Node(state_, &state_->root, ""); }

std::vector<ConfigError> Document::unknown_keys() const {
  std::vector<ConfigError> found;
  collect_unknown(*state_, state_->root, "", found);
  std::stable_sort(found.begin(), found.end(), [](const ConfigError& a, const ConfigError& b) {
    return order_of(a.where()) < order_of(b.where());
  });
  return found;
}

void Document::check_no_unknown_keys() const {
  std::vector<ConfigError> found = unknown_keys();
  if (!found.empty()) throw found.front();
}

std::string Document::source_name() const { return state_->source_name; }

std::string Document::dump_toml() const {
  std::string out;
  write_table(*state_, state_->root, "", false, out);
  return out;
}

// ---- explicit instantiations ------------------------------------------------------------------

using Strings = std::vector<std::string>;
using Reals = std::vector<double>;
using Integers = std::vector<std::int64_t>;
using Real2 = std::array<double, 2>;
using Real3 = std::array<double, 3>;

#define GEOSPH_CONFIG_READ(T) template T Node::read<T>(std::string_view, const T*) const;
GEOSPH_CONFIG_READ(double)
GEOSPH_CONFIG_READ(float)
GEOSPH_CONFIG_READ(std::int64_t)
GEOSPH_CONFIG_READ(int)
GEOSPH_CONFIG_READ(bool)
GEOSPH_CONFIG_READ(std::string)
GEOSPH_CONFIG_READ(Reals)
GEOSPH_CONFIG_READ(Integers)
GEOSPH_CONFIG_READ(Strings)
GEOSPH_CONFIG_READ(Real2)
GEOSPH_CONFIG_READ(Real3)
#undef GEOSPH_CONFIG_READ

#define GEOSPH_CONFIG_READ_BOUNDED(T) \
  template T Node::read_bounded<T>(std::string_view, const T*, const Bound<T>&) const;
GEOSPH_CONFIG_READ_BOUNDED(double)
GEOSPH_CONFIG_READ_BOUNDED(float)
GEOSPH_CONFIG_READ_BOUNDED(std::int64_t)
GEOSPH_CONFIG_READ_BOUNDED(int)
#undef GEOSPH_CONFIG_READ_BOUNDED

}  // namespace geosph::config
