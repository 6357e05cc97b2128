#pragma once
// Time series of probe values (one row per output step) as CSV. The first two columns are the
// time and the step (continuing() and last_step() read the step there).
//
// While the run is going the file is `<path>.partial`, flushed after every row, so a killed run
// leaves its data under a name that says it is unfinished; close() renames it onto `path`.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "geosph/core/io/atomic_file.hpp"

namespace geosph::io {

class ProbeCsv {
 public:
  /// Opens `<path>.partial` and writes the header line. Column names containing a comma, quote
  /// or line break are quoted (RFC 4180). Throws std::invalid_argument for no columns.
  ProbeCsv(std::filesystem::path path, std::vector<std::string> columns);
  /// Continues the series an earlier run left at `path` (or the `<path>.partial` a killed run
  /// left; a run resumed in place): its header must name `columns` (std::invalid_argument naming
  /// the first column that differs otherwise), its rows up to and including `step` (the second
  /// column) are kept and the later ones dropped (the earlier run went on past the checkpoint the
  /// resume starts from). With neither file it starts a new series. last_step() tells where the
  /// kept rows end.
  static ProbeCsv continuing(std::filesystem::path path, std::vector<std::string> columns, std::int64_t step);
  /// The step of the last row written or kept, -1 before the first.
  std::int64_t last_step() const { return last_step_; }
  /// Calls close() if the file is still open (errors are reported on stderr, not thrown).
  /// A stop that bypasses destructors (a watchdog calling std::exit or std::quick_exit) must
  /// call close() itself, or the data stays in the .partial file.
  ~ProbeCsv();
  ProbeCsv(ProbeCsv&&) noexcept = default;
  // Assigning over an open series would have to close or drop it silently: not offered.
  ProbeCsv& operator=(ProbeCsv&&) = delete;

  /// One row; values.size() must equal the number of columns (std::invalid_argument naming the
  /// file otherwise). Values are written with 17 significant digits, so they read back exactly.
  void row(const std::vector<double>& values);
  /// Renames the file onto its final name. Idempotent.
  void close();

  bool is_open() const { return file_.is_open(); }
  const std::filesystem::path& path() const { return file_.path(); }
  std::size_t columns() const { return columns_; }

 private:
  AtomicFile file_;
  std::size_t columns_ = 0;
  std::int64_t last_step_ = -1;
};

}  // namespace geosph::io
