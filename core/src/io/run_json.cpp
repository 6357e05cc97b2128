#include "geosph/core/io/run_json.hpp"

#include <cmath>
#include <stdexcept>
#include <utility>
#include <vector>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "geosph/core/io/atomic_file.hpp"

namespace geosph::io {

using Json = nlohmann::ordered_json;  // keys in insertion order: run.json reads top-down

struct RunJson::Impl {
  Json root = Json::object();

  // The value slot for a dotted key, creating the objects on the way. All parts are checked
  // before anything is created, so a rejected key leaves the document as it was.
  Json& slot(const std::string& key) {
    std::vector<std::string> parts(1);
    for (char c : key) {
      if (c == '.')
        parts.emplace_back();
      else
        parts.back() += c;
    }
    for (const std::string& part : parts)
      if (part.empty()) throw std::invalid_argument(fmt::format("run json: key '{}' has an empty part", key));
    Json* node = &root;
    std::string prefix;
    for (const std::string& part : parts) {
      if (node->is_null()) *node = Json::object();  // a fresh intermediate level
      if (!node->is_object())
        throw std::invalid_argument(fmt::format("run json: key '{}': '{}' is not an object", key, prefix));
      node = &(*node)[part];
      prefix += (prefix.empty() ? "" : ".") + part;
    }
    return *node;
  }

  void assign(const std::string& key, Json value) {
    Json& s = slot(key);
    // Replacing {"timings": {...}} by a number would silently drop all its entries.
    if (s.is_object() && !value.is_object())
      throw std::invalid_argument(fmt::format("run json: key '{}' holds an object", key));
    s = std::move(value);
  }
};

RunJson::RunJson() : impl_(std::make_unique<Impl>()) {}
RunJson::~RunJson() = default;
RunJson::RunJson(RunJson&&) noexcept = default;
RunJson& RunJson::operator=(RunJson&&) noexcept = default;
RunJson::RunJson(const RunJson& o) : impl_(std::make_unique<Impl>(*o.impl_)) {}
RunJson& RunJson::operator=(const RunJson& o) {
  if (this != &o) impl_ = std::make_unique<Impl>(*o.impl_);
  return *this;
}

void RunJson::set(const std::string& key, double value) {
  // nlohmann writes non-finite numbers as null too; explicit here so the rule is visible.
  impl_->assign(key, std::isfinite(value) ? Json(value) : Json(nullptr));
}
void RunJson::set(const std::string& key, bool value) { impl_->assign(key, Json(value)); }
void RunJson::set(const std::string& key, const std::string& value) { impl_->assign(key, Json(value)); }
void RunJson::set(const std::string& key, const char* value) {
  impl_->assign(key, value ? Json(value) : Json(nullptr));
}
void RunJson::set_signed(const std::string& key, std::int64_t value) { impl_->assign(key, Json(value)); }
void RunJson::set_unsigned(const std::string& key, std::uint64_t value) { impl_->assign(key, Json(value)); }

void RunJson::set_array(const std::string& key, const std::vector<double>& values) {
  Json a = Json::array();
  for (double v : values) a.push_back(std::isfinite(v) ? Json(v) : Json(nullptr));
  impl_->assign(key, std::move(a));
}

std::string RunJson::dump(int indent) const {
  // `replace`: invalid UTF-8 in a string (a path from the OS, say) must not make the dump throw.
  return impl_->root.dump(indent, ' ', false, Json::error_handler_t::replace);
}

void RunJson::write(const std::filesystem::path& path) const { write_text_atomically(path, dump() + "\n"); }

}  // namespace geosph::io
