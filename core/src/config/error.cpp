// Locations, ConfigError and number formatting for messages.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "geosph/core/config/document.hpp"

namespace geosph::config {

std::string to_string(const Location& where) {
  if (where.line <= 0) return where.file;
  return where.file + ":" + std::to_string(where.line) + ":" + std::to_string(where.column);
}

bool is_override(const Location& where) {
  return where.line <= 0 && where.file.rfind("--set ", 0) == 0;
}

namespace {
std::string compose(const Location& where, const std::string& key, const std::string& message) {
  std::string text = to_string(where);
  text += ": ";
  if (!key.empty()) {
    text += key;
    text += ": ";
  }
  text += message;
  return text;
}
}  // namespace

ConfigError::ConfigError(Location where, std::string key_path, std::string message)
    : std::runtime_error(compose(where, key_path, message)),
      where_(std::move(where)),
      key_(std::move(key_path)),
      message_(std::move(message)) {}

namespace detail {

std::string format_integer(std::int64_t value) { return std::to_string(value); }

std::string format_real(double value, bool single_precision) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buf[64];
  const int max_digits = single_precision ? 9 : 17;
  for (int digits = 1; digits <= max_digits; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, value);
    const double back = std::strtod(buf, nullptr);
    const bool same =
        single_precision ? static_cast<float>(back) == static_cast<float>(value) : back == value;
    if (same) break;
  }
  // Tidy the exponent: "1e-06" -> "1e-6", "1e+20" -> "1e20".
  std::string text = buf;
  const auto e = text.find('e');
  if (e != std::string::npos) {
    std::string mantissa = text.substr(0, e);
    std::string exponent = text.substr(e + 1);
    std::string sign;
    if (!exponent.empty() && (exponent[0] == '+' || exponent[0] == '-')) {
      if (exponent[0] == '-') sign = "-";
      exponent.erase(0, 1);
    }
    const auto nz = exponent.find_first_not_of('0');
    exponent = nz == std::string::npos ? "0" : exponent.substr(nz);
    text = mantissa + "e" + sign + exponent;
  }
  return text;
}

}  // namespace detail
}  // namespace geosph::config
