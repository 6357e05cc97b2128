#pragma once
// Typed reader of TOML case files (geosph::config).
//
// Every kind of bad input becomes a ConfigError whose what() names the place, the key path and
// the expected form:
//   case.toml:12:5: bodies[0].density: expected a number > 0, got -3
//   case.toml:3:1: output.evry: unknown key (known keys here: every, fields, directory)
//   case.toml:7:1: run.dt: missing key (expected a number > 0, e.g. dt = 1.0)
//   --set run.dt=abc: run.dt: expected a number, got string "abc"
//
// Usage:
//   auto doc = config::Document::load("case.toml", {"run.dt=1e-6"});   // overrides: --set
//   config::Node run = doc.root().table("run");
//   double dt = run.get("dt", config::Bound<double>::positive());
//   int steps = run.get_or("steps", 100);
//   for (const config::Node& body : doc.root().tables("bodies")) { ... }
//   doc.check_no_unknown_keys();   // after everything the program understands was read
//
// Locations: a wrong value is reported at the value, an unknown key at the key, a missing key at
// the table that should hold it. Values set by overrides are reported as `--set key=value`.
// The implementation (toml++) is hidden: this header does not include toml++.
#include <array>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace geosph::config {

/// Where a value came from. line > 0: a position in `file` (1-based line and column).
/// line 0: no position; `file` then holds either the text of an override ("--set run.dt=1") or
/// the name of a file that could not be read.
struct Location {
  std::string file;
  int line = 0;
  int column = 0;
};

/// "case.toml:12:5", or for line 0 the bare `file` text ("--set bodies[0].density=3").
std::string to_string(const Location& where);
/// True for the Location of a value set by an override (`--set key=value`).
bool is_override(const Location& where);

class ConfigError : public std::runtime_error {
 public:
  /// what() = "<to_string(where)>: <key_path>: <message>" (the key part is left out when empty).
  ConfigError(Location where, std::string key_path, std::string message);
  const Location& where() const { return where_; }
  const std::string& key() const { return key_; }
  /// The message alone, without location and key path.
  const std::string& message() const { return message_; }

 private:
  Location where_;
  std::string key_;
  std::string message_;
};

namespace detail {
struct DocumentState;

template <class T>
struct type_identity {
  using type = T;
};
template <class T>
using non_deduced_t = typename type_identity<T>::type;

template <class T>
inline constexpr bool is_number_v = std::is_same_v<T, double> || std::is_same_v<T, float> ||
                                    std::is_same_v<T, std::int64_t> || std::is_same_v<T, int>;
template <class T>
inline constexpr bool is_value_v =
    is_number_v<T> || std::is_same_v<T, bool> || std::is_same_v<T, std::string> ||
    std::is_same_v<T, std::vector<double>> || std::is_same_v<T, std::vector<std::int64_t>> ||
    std::is_same_v<T, std::vector<std::string>> || std::is_same_v<T, std::array<double, 2>> ||
    std::is_same_v<T, std::array<double, 3>>;

/// Shortest text that reads back to the same value ("1e-6", "0.25", "3").
std::string format_real(double value, bool single_precision = false);
std::string format_integer(std::int64_t value);
template <class T>
std::string format_number(T value) {
  if constexpr (std::is_integral_v<T>) {
    return format_integer(static_cast<std::int64_t>(value));
  } else {
    return format_real(static_cast<double>(value), std::is_same_v<T, float>);
  }
}
}  // namespace detail

/// Accepted interval of a number; describe() is printed in error messages ("> 0", "in [0, 1]").
/// T is double, float, std::int64_t or int.
template <class T>
struct Bound {
  static_assert(detail::is_number_v<T>, "Bound<T>: T must be double, float, std::int64_t or int");
  enum class Kind { any, greater_than, at_least, less_than, at_most, closed, open };
  Kind kind = Kind::any;
  T lo{};
  T hi{};

  static Bound any() { return Bound{}; }
  static Bound positive() { return greater_than(T(0)); }
  static Bound non_negative() { return at_least(T(0)); }
  static Bound at_least(T v) { return make(Kind::at_least, v, v); }
  static Bound greater_than(T v) { return make(Kind::greater_than, v, v); }
  static Bound at_most(T v) { return make(Kind::at_most, v, v); }
  static Bound less_than(T v) { return make(Kind::less_than, v, v); }
  /// lo <= x <= hi
  static Bound in(T lo, T hi) { return make(Kind::closed, lo, hi); }
  /// lo < x < hi
  static Bound in_open(T lo, T hi) { return make(Kind::open, lo, hi); }

  bool ok(T x) const {
    switch (kind) {
      case Kind::any: return true;
      case Kind::greater_than: return x > lo;
      case Kind::at_least: return x >= lo;
      case Kind::less_than: return x < hi;
      case Kind::at_most: return x <= hi;
      case Kind::closed: return lo <= x && x <= hi;
      case Kind::open: return lo < x && x < hi;
    }
    return false;
  }
  /// "" for any, "> 0", ">= 1", "< 5", "<= 5", "in [0, 1]", "in (0, 1)".
  std::string describe() const {
    using detail::format_number;
    switch (kind) {
      case Kind::any: return {};
      case Kind::greater_than: return "> " + format_number(lo);
      case Kind::at_least: return ">= " + format_number(lo);
      case Kind::less_than: return "< " + format_number(hi);
      case Kind::at_most: return "<= " + format_number(hi);
      case Kind::closed: return "in [" + format_number(lo) + ", " + format_number(hi) + "]";
      case Kind::open: return "in (" + format_number(lo) + ", " + format_number(hi) + ")";
    }
    return {};
  }

 private:
  static Bound make(Kind k, T a, T b) {
    Bound r;
    r.kind = k;
    r.lo = a;
    r.hi = b;
    return r;
  }
};

/// A TOML table inside a Document. Cheap to copy. A Node shares ownership of the document's
/// state, so it stays valid after the Document object that produced it is gone.
///
/// Typed reads: T in {double, float, std::int64_t, int, bool, std::string, std::vector<double>,
/// std::vector<std::int64_t>, std::vector<std::string>, std::array<double,2>,
/// std::array<double,3>}. Integers are accepted where a double is expected; a double is never
/// accepted where an integer is expected. `key` is one key of this table (not a dotted path).
///
/// Read tracking (for Document::check_no_unknown_keys): get, get_or, get_choice(_or), table,
/// optional_table and tables mark the key as known, present or not. has, keys, location and
/// fail do not.
class Node {
 public:
  /// "" for the root, "run", "bodies[0].shape".
  std::string path() const;
  /// Where this table is defined (its [header], its `{`, or the override that created it).
  Location location() const;
  /// Where the value of `key` is, or location() when the key is absent.
  Location location(std::string_view key) const;
  bool has(std::string_view key) const;
  /// Keys of this table in source order (override-created keys last). Does not mark them read.
  std::vector<std::string> keys() const;

  /// Required value; missing or of the wrong form -> ConfigError.
  template <class T>
  T get(std::string_view key) const {
    static_assert(detail::is_value_v<T>, "config::Node::get<T>: unsupported T");
    return read<T>(key, nullptr);
  }
  /// Optional value: `fallback` when the key is absent; present but of the wrong form -> error.
  template <class T>
  T get_or(std::string_view key, T fallback) const {
    static_assert(detail::is_value_v<T>, "config::Node::get_or<T>: unsupported T");
    return read<T>(key, &fallback);
  }
  /// get_or("name", "text") returns a std::string.
  std::string get_or(std::string_view key, const char* fallback) const {
    return get_or<std::string>(key, std::string(fallback));
  }
  /// Range-checked numbers. The fallback of get_or is returned as is (not checked).
  template <class T>
  T get(std::string_view key, Bound<T> bound) const {
    return read_bounded<T>(key, nullptr, bound);
  }
  template <class T>
  T get_or(std::string_view key, detail::non_deduced_t<T> fallback, Bound<T> bound) const {
    return read_bounded<T>(key, &fallback, bound);
  }
  /// A string that must be one of `choices`; the message lists them.
  std::string get_choice(std::string_view key,
                         std::initializer_list<std::string_view> choices) const;
  std::string get_choice_or(std::string_view key, std::string fallback,
                            std::initializer_list<std::string_view> choices) const;

  /// Required sub-table ([key] or key = { ... }).
  Node table(std::string_view key) const;
  std::optional<Node> optional_table(std::string_view key) const;
  /// Array of tables ([[key]] or key = [{...}, ...]); missing -> empty.
  std::vector<Node> tables(std::string_view key) const;

  /// Throws a ConfigError at `key` (at this table when the key is absent) with path path().key.
  [[noreturn]] void fail(std::string_view key, const std::string& message) const;
  /// Throws a ConfigError at this table, with path path().
  [[noreturn]] void fail(const std::string& message) const;

 private:
  friend class Document;
  Node(std::shared_ptr<detail::DocumentState> state, const void* table, std::string path);

  template <class T>
  T read(std::string_view key, const T* fallback) const;
  template <class T>
  T read_bounded(std::string_view key, const T* fallback, const Bound<T>& bound) const;

  std::shared_ptr<detail::DocumentState> state_;
  const void* table_ = nullptr;  // const toml::table*
  std::string path_;
};

/// A parsed case file plus overrides. Copies share the same state.
class Document {
 public:
  /// Parse a file. A TOML syntax error -> ConfigError at toml++'s position; an unreadable file ->
  /// ConfigError with Location{file, 0, 0} naming the reason.
  /// Each override is `key.path=value` (see docs/config-reader.md).
  static Document load(const std::filesystem::path& file,
                       const std::vector<std::string>& overrides = {});
  /// Parse text; `source_name` is used as the file name in locations.
  static Document parse(std::string_view text, std::string source_name,
                        const std::vector<std::string>& overrides = {});

  Node root() const;
  /// Throws a ConfigError for the first (in source order; override-created keys last) key that
  /// was never read. Call once, after the program has read everything it understands.
  void check_no_unknown_keys() const;
  /// All unknown keys, in the order check_no_unknown_keys would report them (empty: none).
  std::vector<ConfigError> unknown_keys() const;
  std::string source_name() const;
  /// The effective configuration after overrides, as TOML (for run metadata).
  std::string dump_toml() const;

 private:
  explicit Document(std::shared_ptr<detail::DocumentState> state);
  std::shared_ptr<detail::DocumentState> state_;
};

}  // namespace geosph::config
