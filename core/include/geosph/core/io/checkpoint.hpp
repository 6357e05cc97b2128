#pragma once
// Restart files: every field bit-exactly, plus time, step, dimension and string metadata
// (configuration hash, version, ...). Layout in docs/output-format.md.
#include <cstdint>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "geosph/core/io/field.hpp"
#include "geosph/core/types.hpp"

namespace geosph::io {

/// A field read back from a checkpoint, owning its values.
struct OwnedField {
  std::string name;
  FieldRef::Type type = FieldRef::Type::real;
  int components = 1;
  Index n = 0;
  std::vector<Real> real;           // type == real: n * components values in this build's Real
  std::vector<std::int32_t> index;  // type == index: n * components values

  /// View for writing it out again (snapshots, another checkpoint).
  FieldRef ref() const;
};

struct Checkpoint {
  double time = 0;
  std::int64_t step = 0;
  int dimension = 0;
  std::map<std::string, std::string> metadata;
  std::vector<OwnedField> fields;  // in the order they were written

  /// Bytes per real value in the file (8: double, 4: float). When it is not sizeof(Real) the real
  /// fields were converted on reading (double -> float rounds to nearest, out-of-range values
  /// become +-inf; float -> double is exact) and `conversion_note` says so; the restart is then
  /// not bit-exact, which a driver should log.
  int stored_real_bytes = int(sizeof(Real));
  std::string conversion_note;

  /// The field of that name, or nullptr.
  const OwnedField* find(const std::string& name) const;
  /// The field of that name; std::out_of_range naming it when absent.
  const OwnedField& field(const std::string& name) const;
};

/// Writes all fields and attributes to `path` atomically and durably (fsync before the rename:
/// a checkpoint is what a restart after a crash relies on). Fields may have different n.
/// std::invalid_argument for bad fields or dimension, std::runtime_error for I/O failures.
void write_checkpoint(const std::filesystem::path& path, double time, std::int64_t step, int dimension,
                      const std::vector<FieldRef>& fields,
                      const std::map<std::string, std::string>& metadata = {});

/// Whether `path` starts with a checkpoint seal (every checkpoint this version writes does; an
/// older one starts with HDF5's signature). Reads the first 512 bytes only; false when the file
/// cannot be read. read_checkpoint checks the seal of a sealed file and reads an unsealed one
/// unchecked, where a damaged file can crash HDF5: the program resumes only sealed ones.
bool is_sealed_checkpoint(const std::filesystem::path& path);

/// Reads a checkpoint written by write_checkpoint. std::runtime_error naming the file (and the
/// dataset, where one is at fault) for a missing, truncated or foreign file, or a dataset whose
/// shape or type disagrees with its attributes.
Checkpoint read_checkpoint(const std::filesystem::path& path);

}  // namespace geosph::io
