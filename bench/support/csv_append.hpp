#pragma once
// What every benchmark does with its results: append rows to a CSV file under bench/results,
// writing the header only when the file is new, each row stamped with the UTC time (the rows of one
// run share it). The machine, revision and precision columns are each benchmark's own.
#include <ctime>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace geosph::bench {

/// The current UTC time as 2026-12-24T05:15:41Z.
inline std::string utc_now() {
  char date[32];
  const std::time_t now = std::time(nullptr);
  std::strftime(date, sizeof date, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  return date;
}

/// Appends `rows` (each one line, no newline) to `path`, with `header` first when the file does not
/// exist yet. False when the file cannot be opened for appending.
inline bool append_csv(const std::string& path, const std::string& header, const std::vector<std::string>& rows) {
  const bool is_new = !std::filesystem::exists(path);
  std::ofstream out(path, std::ios::app);
  if (!out) return false;
  if (is_new) out << header << '\n';
  for (const auto& r : rows) out << r << '\n';
  return bool(out);
}

}  // namespace geosph::bench
