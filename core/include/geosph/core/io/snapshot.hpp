#pragma once
// Particle snapshots for visualisation: one HDF5 file per output step plus one XDMF file that
// strings them into a time series ParaView (and VisIt) open directly. Layout, the XDMF choices
// for 2D and the padding rules are documented in docs/output-format.md.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "geosph/core/io/field.hpp"

namespace geosph::io {

class SnapshotSeries {
 public:
  /// Snapshots go to `out_dir/<basename>_NNNNNN.h5`, the series to `out_dir/<basename>.xdmf`.
  /// The directory is created now, so a bad output path fails at start-up, not at the first
  /// output. A new series starts at index 0 and overwrites what an earlier run left under the
  /// same names. std::invalid_argument for dimension not 2 or 3 or a basename with '/' or ':'.
  SnapshotSeries(std::filesystem::path out_dir, std::string basename, int dimension);
  SnapshotSeries(std::filesystem::path out_dir, int dimension);  // basename "particles"

  /// Writes the next snapshot and rewrites the XDMF file, both atomically. `fields` must
  /// contain "x" (Real, `dimension` components); every field must have x's n. Returns the path
  /// of the .h5 file. std::invalid_argument for bad fields, std::runtime_error for I/O failures
  /// (the series is unchanged then: the failed snapshot does not appear in the XDMF file).
  /// `failed`: the snapshot of a stopped run's failed state, tagged in the XDMF file (a state
  /// continue_after() never keeps).
  std::filesystem::path write(double time, std::int64_t step, const std::vector<FieldRef>& fields, bool failed = false);

  /// Continues the series an earlier run left in the directory (a run resumed in place): keeps
  /// its snapshots up to and including `step`, in the order its XDMF file lists them (in
  /// increasing steps, none of a failed state); the next write() takes the next index. Changes no
  /// file: drop_later() (or the next write()) removes the earlier run's later snapshots and
  /// rewrites the XDMF file, so a caller can still refuse the resume after this call. Returns the
  /// step of the last snapshot kept, -1 when none (no XDMF file: nothing to continue). Call
  /// before the first write(). std::runtime_error naming the file for an XDMF file this class did
  /// not write or a kept snapshot that is missing.
  std::int64_t continue_after(std::int64_t step);
  /// Removes the snapshots continue_after() did not keep and rewrites the XDMF file (once).
  void drop_later();
  int dimension() const { return dimension_; }
  /// Number of snapshots written so far, which is also the index of the next one.
  std::int64_t count() const { return std::int64_t(grids_.size()); }
  std::filesystem::path xdmf_path() const;
  std::filesystem::path snapshot_path(std::int64_t index) const;

 private:
  std::string xdmf_text() const;

  std::filesystem::path dir_;
  std::string basename_;
  int dimension_;
  std::vector<std::string> grids_;  // the <Grid> element of each snapshot, ready to print
  std::int64_t listed_ = 0;         // snapshots the continued series' XDMF file listed
  bool continuing_ = false;         // continue_after() kept grids_; drop_later() not yet run
};

}  // namespace geosph::io
