#include "geosph/core/io/probe_csv.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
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

std::string header_line(const std::vector<std::string>& columns) {
  std::string header;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    if (i) header += ',';
    header += csv_quoted(columns[i]);
  }
  return header + '\n';
}

std::string read_text(const std::filesystem::path& p) {
  std::string text;
  std::FILE* f = std::fopen(p.c_str(), "rb");
  if (!f) return text;
  char buf[65536];
  for (std::size_t got; (got = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, got);
  std::fclose(f);
  return text;
}

}  // namespace

ProbeCsv::ProbeCsv(std::filesystem::path path, std::vector<std::string> columns)
    : file_(std::move(path)), columns_(columns.size()) {
  // Throwing here destroys file_, which removes the .partial: nothing is left behind.
  if (columns.empty())
    throw std::invalid_argument(fmt::format("probe file '{}': no columns", file_.path().string()));
  file_.write(header_line(columns));
  file_.flush();
}

ProbeCsv ProbeCsv::continuing(std::filesystem::path path, std::vector<std::string> columns, std::int64_t step) {
  // The earlier run's rows, read before the new .partial truncates the old one. A killed run
  // left only the .partial; a finished one the final file (a .partial beside it is a later,
  // interrupted attempt, and newer).
  std::error_code ec;
  const std::filesystem::path partial = partial_path(path);
  const std::filesystem::path source = std::filesystem::exists(partial, ec) ? partial : path;
  const std::string text = read_text(source);
  std::string kept;
  std::int64_t last = -1;
  if (!text.empty()) {
    const std::string header = header_line(columns);
    const std::size_t eol = text.find('\n');
    const std::string was = eol == std::string::npos ? text : text.substr(0, eol + 1);
    if (was != header) {
      // The first column that differs, for the message (a header is one line of names; quoting
      // aside, which only a name with a comma needs, a split at commas names it).
      std::vector<std::string> old_cols;
      std::size_t at = 0;
      const std::string line = was.substr(0, was.find_last_not_of("\r\n") + 1);
      while (at <= line.size()) {
        const std::size_t comma = std::min(line.find(',', at), line.size());
        old_cols.push_back(line.substr(at, comma - at));
        at = comma + 1;
      }
      std::size_t k = 0;
      while (k < old_cols.size() && k < columns.size() && old_cols[k] == csv_quoted(columns[k])) ++k;
      throw std::invalid_argument(fmt::format(
          "probe file '{}': its columns differ from this run's (column {}: '{}' there, '{}' here), so the resumed run "
          "cannot continue it; resume into another --out", source.string(), k + 1,
          k < old_cols.size() ? old_cols[k] : "(none)", k < columns.size() ? columns[k] : "(none)"));
    }
    // Rows up to `step`: the second field of each line is the step (written with %.17g).
    for (std::size_t at = was.size(); at < text.size();) {
      const std::size_t end = text.find('\n', at);
      if (end == std::string::npos) break;  // a row the kill cut short
      const std::size_t comma = text.find(',', at);
      if (comma == std::string::npos || comma > end) break;
      const double s = std::strtod(text.c_str() + comma + 1, nullptr);
      if (!(s >= 0 && s <= double(step))) break;  // later, or not a step (a damaged row): not kept
      kept.append(text, at, end + 1 - at);
      last = std::int64_t(s);
      at = end + 1;
    }
  }
  // A killed run's .partial is the only copy of its rows: moved aside while the new file is
  // written, restored if that fails, removed once the kept rows are safely in the new one.
  const std::filesystem::path aside = path.string() + ".resuming";
  const bool moved = source == partial && !text.empty();
  if (moved) std::filesystem::rename(partial, aside);
  try {
    ProbeCsv csv(path, std::move(columns));
    csv.file_.write(kept);
    csv.file_.flush();
    csv.last_step_ = last;
    if (moved) std::filesystem::remove(aside, ec);
    return csv;
  } catch (...) {
    if (moved) std::filesystem::rename(aside, partial, ec);
    throw;
  }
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
  if (values.size() > 1) last_step_ = std::int64_t(values[1]);
}

void ProbeCsv::close() {
  if (file_.is_open()) file_.commit();
}

}  // namespace geosph::io
