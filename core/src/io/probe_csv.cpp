#include "geosph/core/io/probe_csv.hpp"

#include <cstdio>
#include <iterator>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>

namespace geosph::io {

namespace {

std::string csv_quoted(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) {
    if (c == '"') q += '"';
    q += c;
  }
  q += '"';
  return q;
}

}  // namespace

ProbeCsv::ProbeCsv(std::filesystem::path path, std::vector<std::string> columns)
    : file_(std::move(path)), columns_(columns.size()) {
  // Throwing here destroys file_, which removes the .partial: nothing is left behind.
  if (columns.empty())
    throw std::invalid_argument(fmt::format("probe file '{}': no columns", file_.path().string()));
  std::string header;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) header += ',';
    header += csv_quoted(columns[i]);
  }
  header += '\n';
  file_.write(header);
  file_.flush();
}

ProbeCsv::~ProbeCsv() {
  try {
    close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "geosph: %s\n", e.what());
  }
}

void ProbeCsv::row(const std::vector<double>& values) {
  if (!file_.is_open())
    throw std::logic_error(fmt::format("probe file '{}': row after close", path().string()));
  if (values.size() != columns_)
    throw std::invalid_argument(fmt::format("probe file '{}': row has {} values, the header has {} columns",
                                            path().string(), values.size(), columns_));
  fmt::memory_buffer line;
  for (std::size_t i = 0; i < values.size(); ++i)
    fmt::format_to(std::back_inserter(line), i ? ",{:.17g}" : "{:.17g}", values[i]);
  line.push_back('\n');
  file_.write(std::string_view(line.data(), line.size()));
  file_.flush();
}

void ProbeCsv::close() {
  if (file_.is_open()) file_.commit();
}

}  // namespace geosph::io
