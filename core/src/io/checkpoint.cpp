#include "geosph/core/io/checkpoint.hpp"

#include <algorithm>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>
#include <stdexcept>

#include <fmt/format.h>
// xxHash (Debian's libxxhash-dev), header-only: XXH3, a checksum at memory speed.
#define XXH_INLINE_ALL
#include <xxhash.h>

#include "geosph/core/io/atomic_file.hpp"
#include "h5.hpp"

namespace geosph::io {

namespace fs = std::filesystem;

namespace {

constexpr const char* format_name = "geosph-checkpoint";
constexpr int format_version = 1;

// The seal (docs/output-format.md): HDF5 leaves the first `seal_bytes` of the file to us (its
// user block); after the file is complete they receive a text header with the length and a
// 64-bit hash of everything after them: XXH3-64 (xxHash), which reads the file back at memory
// speed; checkpoints sealed before it carry FNV-1a (byte by byte, about 0.75 GB/s: 0.68 s of a
// 1e6-particle 3D checkpoint's 508 MB, against XXH3's 0.058 s), still checked as such. The reader checks it before HDF5 parses a byte:
// HDF5 is not hardened against damaged files (a flipped byte in a link table made it free a wild
// pointer; fuzzing, issue 26), so a damaged checkpoint is refused here, cleanly.
constexpr std::size_t seal_bytes = 512;
constexpr const char* seal_magic = "geosph-checkpoint-seal 1\n";
constexpr unsigned char hdf5_signature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};

enum class SealHash { xxh3_64, fnv1a64 };

struct Tail {
  std::uint64_t bytes = 0, hash = 0;
  bool read_error = false;
};

// Length and hash of the file from `from` to its end; the file must be open for reading.
Tail hash_tail(std::FILE* f, std::size_t from, SealHash kind) {
  Tail t;
  if (std::fseek(f, long(from), SEEK_SET) != 0) {
    t.read_error = true;
    return t;
  }
  std::vector<unsigned char> buf(1 << 22);
  std::unique_ptr<XXH3_state_t, XXH_errorcode (*)(XXH3_state_t*)> state(nullptr, XXH3_freeState);
  std::uint64_t fnv = 1469598103934665603ull;
  if (kind == SealHash::xxh3_64) {
    state.reset(XXH3_createState());
    if (!state || XXH3_64bits_reset(state.get()) == XXH_ERROR) {  // (no memory: the caller says it could not read)
      t.read_error = true;
      return t;
    }
  }
  for (std::size_t got; (got = std::fread(buf.data(), 1, buf.size(), f)) > 0;) {
    if (state) {
      XXH3_64bits_update(state.get(), buf.data(), got);
    } else {
      for (std::size_t i = 0; i < got; ++i) {
        fnv ^= buf[i];
        fnv *= 1099511628211ull;
      }
    }
    t.bytes += got;
  }
  t.hash = state ? XXH3_64bits_digest(state.get()) : fnv;
  t.read_error = std::ferror(f) != 0;
  return t;
}

void seal(const fs::path& partial) {
  std::FILE* f = std::fopen(partial.c_str(), "r+b");
  if (!f) throw std::runtime_error(fmt::format("cannot reopen '{}' to seal it", partial.string()));
  const Tail t = hash_tail(f, seal_bytes, SealHash::xxh3_64);
  if (t.read_error) {
    std::fclose(f);
    throw std::runtime_error(fmt::format("cannot read '{}' back to seal it", partial.string()));
  }
  std::string header = fmt::format("{}bytes {}\nxxh3_64 {:016x}\n", seal_magic, t.bytes, t.hash);
  header.resize(seal_bytes, '\n');
  const bool ok = std::fseek(f, 0, SEEK_SET) == 0 && std::fwrite(header.data(), 1, header.size(), f) == header.size();
  if (std::fclose(f) != 0 || !ok) throw std::runtime_error(fmt::format("cannot seal '{}'", partial.string()));
}

// Checks the seal of a sealed checkpoint; an unsealed file (written before the seal existed)
// starts with HDF5's signature and passes unchecked. runtime_error for a damaged file.
void check_seal(const fs::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return;  // HDF5's open names the reason
  std::string head(seal_bytes, '\0');
  head.resize(std::fread(head.data(), 1, seal_bytes, f));
  if (head.size() >= 8 && std::equal(hdf5_signature, hdf5_signature + 8, reinterpret_cast<const unsigned char*>(head.data()))) {
    std::fclose(f);
    return;
  }
  unsigned long long bytes = 0, hash = 0;
  const std::size_t magic = std::char_traits<char>::length(seal_magic);
  char name[16] = {};
  const bool sealed = head.size() == seal_bytes && head.compare(0, magic, seal_magic) == 0 &&
                      std::sscanf(head.c_str() + magic, "bytes %llu\n%15s %llx", &bytes, name, &hash) == 3 &&
                      (std::string(name) == "xxh3_64" || std::string(name) == "fnv1a64");
  if (!sealed) {
    std::fclose(f);
    throw std::runtime_error("not a geosph checkpoint, or its header is damaged (no seal, no HDF5 signature)");
  }
  const Tail t = hash_tail(f, seal_bytes, std::string(name) == "fnv1a64" ? SealHash::fnv1a64 : SealHash::xxh3_64);
  std::fclose(f);
  if (t.read_error) throw std::runtime_error("a read error while checking its seal");
  if (t.bytes != bytes || t.hash != hash)
    throw std::runtime_error(fmt::format("the file is damaged: {} bytes after its header where its seal records {}{}",
                                         t.bytes, bytes, t.bytes == bytes ? ", and their checksum differs" : ""));
}

// Reads dataset `name` of group `fields` into an OwnedField, checking it against its attributes.
// Errors name the dataset; the caller adds the file.
OwnedField read_field(hid_t fields, const std::string& name, int& stored_real_bytes) {
  const std::string where = fmt::format("dataset 'fields/{}'", name);
  h5::Handle set(h5::check(H5Dopen2(fields, name.c_str(), H5P_DEFAULT), "cannot open " + where), H5Dclose);

  OwnedField f;
  f.name = name;
  const std::int64_t n = h5::read_int_attribute(set, "n");
  const std::int64_t components = h5::read_int_attribute(set, "components");
  if (n < 0 || n > std::numeric_limits<Index>::max() || components < 1 || components > 1024)
    throw std::runtime_error(fmt::format("{}: implausible n = {} or components = {}", where, n, components));
  f.n = Index(n);
  f.components = int(components);

  h5::Handle space(h5::check(H5Dget_space(set), "cannot read the shape of " + where), H5Sclose);
  hsize_t dims[2] = {0, 0};
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank < 1 || rank > 2) throw std::runtime_error(fmt::format("{}: rank {} (expected 1 or 2)", where, rank));
  h5::check_status(H5Sget_simple_extent_dims(space, dims, nullptr), "cannot read the shape of " + where);
  const hsize_t width = rank == 1 ? 1 : dims[1];
  if (dims[0] != hsize_t(n) || width != hsize_t(components) || (rank == 1) != (components == 1))
    throw std::runtime_error(fmt::format("{}: stored shape {}{} does not match n = {}, components = {}", where,
                                         dims[0], rank == 2 ? fmt::format(" x {}", dims[1]) : "", n, components));

  h5::Handle type(h5::check(H5Dget_type(set), "cannot read the type of " + where), H5Tclose);
  const H5T_class_t cls = H5Tget_class(type);
  const std::size_t bytes = H5Tget_size(type);
  const std::size_t count = std::size_t(n) * std::size_t(components);
  const std::string what = "cannot read " + where;
  if (cls == H5T_FLOAT && (bytes == 4 || bytes == 8)) {
    f.type = FieldRef::Type::real;
    f.real.resize(count);
    if (bytes != sizeof(Real)) stored_real_bytes = int(bytes);
    if (count == 0) return f;
    if (bytes == sizeof(Real)) {
      // Same type in file and memory: HDF5 copies the bytes, so NaN payloads and -0 survive.
      h5::check_status(H5Dread(set, h5::real_type(), H5S_ALL, H5S_ALL, H5P_DEFAULT, f.real.data()), what);
    } else if (bytes == 8) {
      std::vector<double> stored(count);
      h5::check_status(H5Dread(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, stored.data()), what);
      for (std::size_t i = 0; i < count; ++i) f.real[i] = static_cast<Real>(stored[i]);
    } else {
      std::vector<float> stored(count);
      h5::check_status(H5Dread(set, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, stored.data()), what);
      for (std::size_t i = 0; i < count; ++i) f.real[i] = static_cast<Real>(stored[i]);
    }
  } else if (cls == H5T_INTEGER && bytes == 4 && H5Tget_sign(type) == H5T_SGN_2) {
    f.type = FieldRef::Type::index;
    f.index.resize(count);
    if (count > 0)
      h5::check_status(H5Dread(set, h5::index_type(), H5S_ALL, H5S_ALL, H5P_DEFAULT, f.index.data()), what);
  } else {
    throw std::runtime_error(fmt::format("{}: unsupported element type (class {}, {} bytes)", where, int(cls), bytes));
  }
  return f;
}

}  // namespace

FieldRef OwnedField::ref() const {
  if (type == FieldRef::Type::real) return real_field(name, real.data(), n, components);
  return index_field(name, index.data(), n, components);
}

const OwnedField* Checkpoint::find(const std::string& name) const {
  for (const OwnedField& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

const OwnedField& Checkpoint::field(const std::string& name) const {
  if (const OwnedField* f = find(name)) return *f;
  throw std::out_of_range(fmt::format("checkpoint has no field '{}'", name));
}

void write_checkpoint(const fs::path& path, double time, std::int64_t step, int dimension,
                      const std::vector<FieldRef>& fields, const std::map<std::string, std::string>& metadata) {
  const std::string context = fmt::format("checkpoint '{}'", path.string());
  if (dimension != 2 && dimension != 3)
    throw std::invalid_argument(fmt::format("{}: dimension {} (must be 2 or 3)", context, dimension));
  detail::check_fields(fields, context);
  for (const auto& [key, value] : metadata)
    if (key.empty()) throw std::invalid_argument(fmt::format("{}: empty metadata key", context));

  std::uint64_t raw_bytes = 0;
  for (const FieldRef& f : fields)
    raw_bytes += std::uint64_t(f.n) * std::uint64_t(f.components) *
                 (f.type == FieldRef::Type::real ? sizeof(Real) : sizeof(Index));
  for (const auto& [key, value] : metadata) raw_bytes += 2 * (key.size() + value.size()) + 64;

  h5::QuietErrors quiet;
  write_atomically(
      path,
      [&](const fs::path& partial) {
        {
          h5::WriteFile file(partial, seal_bytes);
          file.reserve(h5::file_size_estimate(raw_bytes, fields.size() + metadata.size() + 2));
          h5::write_attribute(file, "format", std::string(format_name));
          h5::write_attribute(file, "format_version", format_version);
          h5::write_attribute(file, "time", time);
          h5::write_attribute(file, "step", step);
          h5::write_attribute(file, "dimension", dimension);
          h5::write_attribute(file, "real_bytes", int(sizeof(Real)));
          {
            h5::Handle group = h5::create_group(file, "fields", /*track_order=*/true);
            for (const FieldRef& f : fields) {
              // Stored unpadded; the "n" and "components" attributes next to the shape let the
              // reader tell a damaged dataset from a valid one.
              h5::write_dataset(group, f.name, h5::type_of(f.type), hsize_t(f.n), f.components, f.components, f.data);
            }
            h5::Handle meta = h5::create_group(file, "metadata");
            for (const auto& [key, value] : metadata) h5::write_attribute(meta, key, value);
          }
          file.close(fmt::format("cannot close '{}'", partial.string()));
        }
        seal(partial);
      },
      Durability::fsync);
}

bool is_sealed_checkpoint(const fs::path& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  const std::size_t magic = std::char_traits<char>::length(seal_magic);
  std::string head(magic, '\0');
  head.resize(std::fread(head.data(), 1, magic, f));
  std::fclose(f);
  return head == seal_magic;
}

Checkpoint read_checkpoint(const fs::path& path) {
  h5::QuietErrors quiet;
  try {
    check_seal(path);
    h5::Handle file = h5::open_file_read(path);
    if (!h5::has_attribute(file, "format") || h5::read_string_attribute(file, "format") != format_name)
      throw std::runtime_error("not a geosph checkpoint (no format = \"geosph-checkpoint\" attribute)");
    const std::int64_t version = h5::read_int_attribute(file, "format_version");
    if (version < 1 || version > format_version)
      throw std::runtime_error(
          fmt::format("format version {} (this build reads up to {})", version, format_version));

    Checkpoint c;
    c.time = h5::read_double_attribute(file, "time");
    c.step = h5::read_int_attribute(file, "step");
    c.dimension = int(h5::read_int_attribute(file, "dimension"));
    if (c.dimension != 2 && c.dimension != 3) throw std::runtime_error(fmt::format("dimension {}", c.dimension));

    h5::Handle fields = h5::open_group(file, "fields");
    for (const std::string& name : h5::link_names(fields)) c.fields.push_back(read_field(fields, name, c.stored_real_bytes));
    h5::Handle meta = h5::open_group(file, "metadata");
    for (const std::string& key : h5::attribute_names(meta)) c.metadata[key] = h5::read_string_attribute(meta, key);

    if (c.stored_real_bytes != int(sizeof(Real))) {
      auto precision = [](std::size_t bytes) { return bytes == 8 ? "double (8 bytes)" : "float (4 bytes)"; };
      c.conversion_note = fmt::format(
          "checkpoint '{}' stores real fields in {}, this build's Real is {}: {}", path.string(),
          precision(std::size_t(c.stored_real_bytes)), precision(sizeof(Real)),
          sizeof(Real) < std::size_t(c.stored_real_bytes)
              ? "values were rounded to nearest, so the restart is not bit-exact"
              : "values were converted exactly, but carry only float precision");
    }
    return c;
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(fmt::format("cannot read checkpoint '{}': {}", path.string(), e.what()));
  }
}

}  // namespace geosph::io
