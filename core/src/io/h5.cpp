#include "h5.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cerrno>
#include <set>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>

namespace geosph::io::h5 {

namespace {

// Collects the most specific messages of the error stack: the innermost one usually names the
// cause ("unable to open file: name = ..., errno = 2, error message = 'No such file...'").
herr_t collect(unsigned n, const H5E_error2_t* err, void* client) {
  auto* out = static_cast<std::string*>(client);
  if (n < 3 && err->desc && *err->desc) {
    if (!out->empty()) *out += "; ";
    for (const char* c = err->desc; *c; ++c) *out += (*c == '\n' ? ' ' : *c);
  }
  return 0;
}

Handle attribute_open(hid_t obj, const std::string& name) {
  return {check(H5Aopen(obj, name.c_str(), H5P_DEFAULT), fmt::format("cannot open attribute '{}'", name)),
          H5Aclose};
}

void write_scalar_attribute(hid_t obj, const std::string& name, hid_t type, const void* v) {
  const std::string what = fmt::format("cannot write attribute '{}'", name);
  Handle space(check(H5Screate(H5S_SCALAR), what), H5Sclose);
  if (H5Aexists(obj, name.c_str()) > 0) check_status(H5Adelete(obj, name.c_str()), what);
  Handle attr(check(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), what), H5Aclose);
  check_status(H5Awrite(attr, type, v), what);
}

// Variable-length string type; HDF5 converts strings only between equal character sets, so
// reading uses the set the file was written with.
Handle vlen_string_type(H5T_cset_t cset = H5T_CSET_UTF8) {
  Handle t(check(H5Tcopy(H5T_C_S1), "cannot create string type"), H5Tclose);
  check_status(H5Tset_size(t, H5T_VARIABLE), "cannot create string type");
  check_status(H5Tset_cset(t, cset), "cannot create string type");
  return t;
}

}  // namespace

QuietErrors::QuietErrors() {
  H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}
QuietErrors::~QuietErrors() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }

std::string describe(const std::string& what) {
  std::string detail;
  H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, collect, &detail);
  H5Eclear2(H5E_DEFAULT);
  return detail.empty() ? what : what + " (HDF5: " + detail + ")";
}

void fail(const std::string& what) { throw std::runtime_error(describe(what)); }

hid_t real_type() { return sizeof(Real) == sizeof(double) ? H5T_NATIVE_DOUBLE : H5T_NATIVE_FLOAT; }

namespace {

// HDF5 1.10 cannot recover from a failed H5Fclose: the file object is left half-destroyed, and
// the library crashes when it tries again at exit. A file abandoned after an error (disk full,
// quota, I/O error) usually still has dirty metadata, whose flush would fail the same way. So
// its descriptor is first pointed at an anonymous in-memory file, sized to the file's end of
// allocation (sparse: no memory used), where the remaining writes and the final truncate
// succeed; the caller removes the .partial file on disk. If even that is impossible the file is
// left open on its (unlinked) inode for the library to close at exit: keeping that descriptor
// also keeps the inode number from being reused, which HDF5 would take for "already open".
void abandon(hid_t id) noexcept {
  void* handle = nullptr;
  haddr_t eoa = 0;
  if (H5Fget_vfd_handle(id, H5P_DEFAULT, &handle) >= 0 && handle && H5Fget_eoa(id, &eoa) >= 0) {
    const int fd = *static_cast<int*>(handle);
    const int mem = memfd_create("geosph-abandoned-h5", MFD_CLOEXEC);
    if (mem >= 0) {
      const bool moved = ftruncate(mem, off_t(eoa)) == 0 && dup2(mem, fd) >= 0;
      ::close(mem);
      if (moved) H5Fclose(id);
    }
  }
  H5Eclear2(H5E_DEFAULT);
}

}  // namespace

namespace {
hid_t create_file(const std::filesystem::path& path, hsize_t userblock) {
  if (userblock == 0) return H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  Handle fcpl(check(H5Pcreate(H5P_FILE_CREATE), "cannot create a file creation property list"), H5Pclose);
  check_status(H5Pset_userblock(fcpl, userblock), fmt::format("cannot reserve a {}-byte user block", userblock));
  return H5Fcreate(path.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT);
}
}  // namespace

WriteFile::WriteFile(const std::filesystem::path& path, hsize_t userblock)
    : path_(path),
      id_(check(create_file(path, userblock), fmt::format("cannot create HDF5 file '{}'", path.string()))) {}

WriteFile::~WriteFile() {
  if (id_ >= 0) abandon(std::exchange(id_, -1));
}

void WriteFile::reserve(std::uint64_t bytes) {
  void* handle = nullptr;
  check_status(H5Fget_vfd_handle(id_, H5P_DEFAULT, &handle), "cannot get the file descriptor");
  // fallocate(2), not posix_fallocate: where the file system cannot reserve, glibc's fallback
  // would write the whole size in zeros, doubling the cost of every snapshot.
  if (::fallocate(*static_cast<int*>(handle), 0, 0, off_t(bytes)) == 0) {
    reserved_ = true;
    return;
  }
  const int err = errno;
  if (err == EOPNOTSUPP || err == ENOSYS) return;  // no reservation here: write unprotected
  throw std::runtime_error(fmt::format("cannot reserve {} bytes for '{}': {}", bytes, path_.string(),
                                       std::generic_category().message(err)));
}

void WriteFile::close(const std::string& what) {
  // Flush first: a failed flush leaves the file intact (and abandonable), while a failed close
  // would leave it broken. After a good flush, H5Fclose has nothing left to write.
  haddr_t eoa = 0;
  if (H5Fflush(id_, H5F_SCOPE_LOCAL) < 0 || H5Fget_eoa(id_, &eoa) < 0) {
    const std::string reason = describe(what);
    abandon(std::exchange(id_, -1));
    throw std::runtime_error(reason);
  }
  check_status(H5Fclose(std::exchange(id_, -1)), what);
  // A reservation larger than the file leaves zeros past HDF5's end of allocation: cut them.
  std::error_code ec;
  if (reserved_ && std::filesystem::file_size(path_, ec) > eoa && !ec) std::filesystem::resize_file(path_, eoa, ec);
  if (ec) throw std::runtime_error(fmt::format("{}: cannot trim '{}': {}", what, path_.string(), ec.message()));
}

Handle open_file_read(const std::filesystem::path& path) {
  // Callers name the file; these messages give the reason only. H5Fopen's own message for a
  // missing file is buried in the error stack, so that case is checked first.
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw std::runtime_error("no such file");
  if (H5Fis_hdf5(path.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw std::runtime_error("not an HDF5 file (or its header is damaged)");
  }
  return {check(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "cannot open the HDF5 file"), H5Fclose};
}

Handle create_group(hid_t loc, const std::string& name, bool track_order) {
  const std::string what = fmt::format("cannot create group '{}'", name);
  Handle gcpl(check(H5Pcreate(H5P_GROUP_CREATE), what), H5Pclose);
  if (track_order)
    check_status(H5Pset_link_creation_order(gcpl, H5P_CRT_ORDER_TRACKED | H5P_CRT_ORDER_INDEXED), what);
  return {check(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, gcpl, H5P_DEFAULT), what), H5Gclose};
}

Handle open_group(hid_t loc, const std::string& name) {
  return {check(H5Gopen2(loc, name.c_str(), H5P_DEFAULT), fmt::format("cannot open group '{}'", name)),
          H5Gclose};
}

void write_dataset(hid_t loc, const std::string& name, hid_t mem_type, hsize_t n, int width, int components,
                   const void* data) {
  const std::string what = fmt::format("cannot write dataset '{}'", name);
  const hsize_t dims[2] = {n, hsize_t(width)};
  Handle space(check(H5Screate_simple(width == 1 ? 1 : 2, dims, nullptr), what), H5Sclose);
  Handle set(check(H5Dcreate2(loc, name.c_str(), mem_type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), what),
             H5Dclose);
  // An empty selection with a null buffer is an error in HDF5 1.10: nothing to write anyway.
  if (n > 0) check_status(H5Dwrite(set, mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), what);
  write_attribute(set, "n", std::int64_t(n));
  write_attribute(set, "components", components);
  set.close(what);
}

void write_attribute(hid_t obj, const std::string& name, double v) {
  write_scalar_attribute(obj, name, H5T_NATIVE_DOUBLE, &v);
}
void write_attribute(hid_t obj, const std::string& name, std::int64_t v) {
  write_scalar_attribute(obj, name, H5T_NATIVE_INT64, &v);
}
void write_attribute(hid_t obj, const std::string& name, int v) {
  write_scalar_attribute(obj, name, H5T_NATIVE_INT, &v);
}
void write_attribute(hid_t obj, const std::string& name, const std::string& v) {
  Handle type = vlen_string_type();
  const char* p = v.c_str();
  write_scalar_attribute(obj, name, type, &p);
}

bool has_attribute(hid_t obj, const std::string& name) {
  const htri_t e = H5Aexists(obj, name.c_str());
  if (e < 0) fail(fmt::format("cannot look up attribute '{}'", name));
  return e > 0;
}

double read_double_attribute(hid_t obj, const std::string& name) {
  Handle attr = attribute_open(obj, name);
  double v = 0;
  check_status(H5Aread(attr, H5T_NATIVE_DOUBLE, &v), fmt::format("cannot read attribute '{}'", name));
  return v;
}

std::int64_t read_int_attribute(hid_t obj, const std::string& name) {
  Handle attr = attribute_open(obj, name);
  const std::string what = fmt::format("cannot read attribute '{}'", name);
  Handle type(check(H5Aget_type(attr), what), H5Tclose);
  if (H5Tget_class(type) != H5T_INTEGER) throw std::runtime_error(fmt::format("attribute '{}' is not an integer", name));
  std::int64_t v = 0;
  check_status(H5Aread(attr, H5T_NATIVE_INT64, &v), what);
  return v;
}

std::string read_string_attribute(hid_t obj, const std::string& name) {
  Handle attr = attribute_open(obj, name);
  const std::string what = fmt::format("cannot read attribute '{}'", name);
  Handle file_type(check(H5Aget_type(attr), what), H5Tclose);
  if (H5Tget_class(file_type) != H5T_STRING) throw std::runtime_error(fmt::format("attribute '{}' is not a string", name));
  if (H5Tis_variable_str(file_type) > 0) {
    Handle type = vlen_string_type(H5Tget_cset(file_type));
    char* p = nullptr;
    check_status(H5Aread(attr, type, &p), what);
    std::string s = p ? p : "";
    H5free_memory(p);
    return s;
  }
  // Fixed-length strings (written by other tools): read as stored, drop padding.
  const std::size_t size = H5Tget_size(file_type);
  std::string s(size, '\0');
  check_status(H5Aread(attr, file_type, s.data()), what);
  s.resize(s.find('\0') == std::string::npos ? s.size() : s.find('\0'));
  return s;
}

std::vector<std::string> attribute_names(hid_t obj) {
  std::vector<std::string> names;
  auto add = [](hid_t, const char* name, const H5A_info_t*, void* op) -> herr_t {
    static_cast<std::vector<std::string>*>(op)->emplace_back(name);
    return 0;
  };
  check_status(H5Aiterate2(obj, H5_INDEX_NAME, H5_ITER_INC, nullptr, add, &names), "cannot list attributes");
  return names;
}

std::vector<std::string> link_names(hid_t group) {
  std::vector<std::string> names;
  auto add = [](hid_t, const char* name, const H5L_info_t*, void* op) -> herr_t {
    static_cast<std::vector<std::string>*>(op)->emplace_back(name);
    return 0;
  };
  const std::string what = "cannot list group";
  Handle gcpl(check(H5Gget_create_plist(group), what), H5Pclose);
  unsigned flags = 0;
  check_status(H5Pget_link_creation_order(gcpl, &flags), what);
  const H5_index_t index = (flags & H5P_CRT_ORDER_INDEXED) ? H5_INDEX_CRT_ORDER : H5_INDEX_NAME;
  check_status(H5Literate(group, index, H5_ITER_INC, nullptr, add, &names), what);
  return names;
}

}  // namespace geosph::io::h5

namespace geosph::io::detail {

void check_name(const std::string& name, const std::string& context) {
  const bool ok = !name.empty() && name[0] != '.' &&
                  name.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.+-") ==
                      std::string::npos;
  if (!ok)
    throw std::invalid_argument(fmt::format("{}: field name '{}' must be non-empty, use only letters, digits and "
                                            "_ . + -, and not start with '.'",
                                            context, name));
}

void check_fields(const std::vector<FieldRef>& fields, const std::string& context) {
  std::set<std::string> seen;
  for (const FieldRef& f : fields) {
    check_name(f.name, context);
    if (!seen.insert(f.name).second)
      throw std::invalid_argument(fmt::format("{}: field '{}' given twice", context, f.name));
    if (f.components < 1)
      throw std::invalid_argument(fmt::format("{}: field '{}' has {} components", context, f.name, f.components));
    if (f.n < 0) throw std::invalid_argument(fmt::format("{}: field '{}' has negative size", context, f.name));
    if (f.n > 0 && !f.data) throw std::invalid_argument(fmt::format("{}: field '{}' has no data", context, f.name));
    if (f.type != FieldRef::Type::real && f.type != FieldRef::Type::index)
      throw std::invalid_argument(fmt::format("{}: field '{}' has an unknown type", context, f.name));
  }
}

}  // namespace geosph::io::detail
