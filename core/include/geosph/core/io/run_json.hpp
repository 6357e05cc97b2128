#pragma once
// Run summary (run.json: configuration echo, timings, counters) built key by key.
//
// Keys are dotted paths: set("timings.neighbours", 1.5) gives {"timings": {"neighbours": 1.5}}.
// Objects keep their keys in insertion order. The JSON library stays in the .cpp, so users of
// geosph::core do not need it.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

namespace geosph::io {

class RunJson {
 public:
  RunJson();
  ~RunJson();
  RunJson(RunJson&&) noexcept;
  RunJson& operator=(RunJson&&) noexcept;
  RunJson(const RunJson&);
  RunJson& operator=(const RunJson&);

  // Setting a key replaces its previous value. std::invalid_argument for an empty key or key
  // part ("a..b"), for a path through a non-object value ("a.b" where "a" is a number) and for
  // replacing an object by a plain value. Non-finite doubles are written as null (JSON has no
  // NaN or infinity).
  void set(const std::string& key, double value);
  void set(const std::string& key, bool value);
  void set(const std::string& key, const std::string& value);
  void set(const std::string& key, const char* value);  // else a literal would pick set(bool)
  template <class T, std::enable_if_t<std::is_integral_v<T> && !std::is_same_v<T, bool>, int> = 0>
  void set(const std::string& key, T value) {
    if constexpr (std::is_signed_v<T>)
      set_signed(key, static_cast<std::int64_t>(value));
    else
      set_unsigned(key, static_cast<std::uint64_t>(value));
  }
  void set_array(const std::string& key, const std::vector<double>& values);

  /// Pretty-printed JSON text (indent spaces per level).
  std::string dump(int indent = 2) const;
  /// dump() plus a newline, written atomically (see atomic_file.hpp).
  void write(const std::filesystem::path& path) const;

 private:
  void set_signed(const std::string& key, std::int64_t value);
  void set_unsigned(const std::string& key, std::uint64_t value);

  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace geosph::io
