#pragma once
// Private HDF5 helpers shared by the snapshot and checkpoint writers: owning handles, errors
// turned into exceptions that carry HDF5's own reason, and typed dataset/attribute access.
// Not installed; hdf5.h never reaches the public headers.
#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "geosph/core/io/field.hpp"
#include "geosph/core/types.hpp"

namespace geosph::io::h5 {

/// Disables HDF5's automatic error printing for its lifetime (our exceptions carry the reason)
/// and restores the previous handler afterwards. One per public I/O call.
class QuietErrors {
 public:
  QuietErrors();
  ~QuietErrors();
  QuietErrors(const QuietErrors&) = delete;
  QuietErrors& operator=(const QuietErrors&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

/// "<what> (HDF5: <innermost messages>)"; clears the error stack.
std::string describe(const std::string& what);
/// Throws std::runtime_error(describe(what)).
[[noreturn]] void fail(const std::string& what);
inline hid_t check(hid_t id, const std::string& what) {
  if (id < 0) fail(what);
  return id;
}
inline void check_status(herr_t status, const std::string& what) {
  if (status < 0) fail(what);
}

/// An owned hid_t, closed by the matching H5?close; close() is for callers that must see the
/// status (the destructor cannot report it). Files being written use WriteFile instead.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Handle() {
    if (id_ >= 0) closer_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, -1)), closer_(o.closer_) {}
  Handle& operator=(Handle&& o) noexcept {
    if (this != &o) {
      if (id_ >= 0) closer_(id_);
      id_ = std::exchange(o.id_, -1);
      closer_ = o.closer_;
    }
    return *this;
  }
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }
  void close(const std::string& what) {
    if (id_ < 0) return;
    check_status(closer_(std::exchange(id_, -1)), what);
  }

 private:
  hid_t id_ = -1;
  Closer closer_ = nullptr;
};

/// A file being written. Destroying it without close() means the write is being abandoned (an
/// exception is on its way): see abandon() in h5.cpp for why that is not a plain H5Fclose.
class WriteFile {
 public:
  /// Creates/truncates. `userblock`: bytes HDF5 leaves free at the start of the file (0, or a
  /// power of two >= 512), for a header of the caller's (the checkpoint's seal).
  explicit WriteFile(const std::filesystem::path& path, hsize_t userblock = 0);
  ~WriteFile();
  WriteFile(const WriteFile&) = delete;
  WriteFile& operator=(const WriteFile&) = delete;
  hid_t get() const { return id_; }
  operator hid_t() const { return id_; }
  /// Reserves disk space for the whole file before HDF5 writes it, so that a full disk or a
  /// quota shows up here, as a clean error, and not in the middle of HDF5's writes. An
  /// over-estimate costs nothing (close() trims the file); file systems without fallocate are
  /// written unreserved.
  void reserve(std::uint64_t bytes);
  /// Flushes and closes; throws std::runtime_error("<what>: <reason>") on failure.
  void close(const std::string& what);

 private:
  std::filesystem::path path_;
  hid_t id_ = -1;
  bool reserved_ = false;
};

/// Reservation for a file of `raw_bytes` of data in `datasets` datasets: HDF5's metadata is well
/// under a kilobyte per dataset and a few kilobytes for the file; generous margins.
inline std::uint64_t file_size_estimate(std::uint64_t raw_bytes, std::size_t datasets) {
  return raw_bytes + 64 * 1024 + 4096 * std::uint64_t(datasets);
}

/// Native HDF5 type of Real and Index (memory and file: files are written in native order).
hid_t real_type();
inline hid_t index_type() { return H5T_NATIVE_INT32; }
inline hid_t type_of(FieldRef::Type t) { return t == FieldRef::Type::real ? real_type() : index_type(); }

Handle open_file_read(const std::filesystem::path& path);
Handle create_group(hid_t loc, const std::string& name, bool track_order = false);
Handle open_group(hid_t loc, const std::string& name);

/// Dataset of shape [n] (width == 1) or [n, width] from n * width values at `data` (may be null
/// when n == 0).
/// Each dataset carries the attributes "n" (int64) and "components" (int: the field's own count,
/// which differs from the stored width for padded snapshot fields).
void write_dataset(hid_t loc, const std::string& name, hid_t mem_type, hsize_t n, int width,
                   int components, const void* data);

void write_attribute(hid_t obj, const std::string& name, double v);
void write_attribute(hid_t obj, const std::string& name, std::int64_t v);
void write_attribute(hid_t obj, const std::string& name, int v);
void write_attribute(hid_t obj, const std::string& name, const std::string& v);

bool has_attribute(hid_t obj, const std::string& name);
double read_double_attribute(hid_t obj, const std::string& name);
std::int64_t read_int_attribute(hid_t obj, const std::string& name);
std::string read_string_attribute(hid_t obj, const std::string& name);
std::vector<std::string> attribute_names(hid_t obj);

/// Names of the links in a group, in creation order when the group tracks it, else by name.
std::vector<std::string> link_names(hid_t group);

}  // namespace geosph::io::h5

namespace geosph::io::detail {

/// Field names become HDF5 link names and XDMF references ("file.h5:/name"), so they are kept to
/// [A-Za-z0-9_.+-], not starting with '.'; std::invalid_argument otherwise.
void check_name(const std::string& name, const std::string& context);

/// Every field: valid unique name, components >= 1, n >= 0, data present when n > 0.
void check_fields(const std::vector<FieldRef>& fields, const std::string& context);

}  // namespace geosph::io::detail
