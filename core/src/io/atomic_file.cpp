#include "geosph/core/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <system_error>
#include <utility>

#include <fmt/format.h>

namespace geosph::io {

namespace fs = std::filesystem;

namespace {

std::string reason(int err) { return std::generic_category().message(err); }

void create_parent_directories(const fs::path& path) {
  const fs::path parent = path.parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  fs::create_directories(parent, ec);
  // Some library versions report success when `parent` exists as a regular file: check.
  if (!ec && !fs::is_directory(parent)) ec = std::make_error_code(std::errc::not_a_directory);
  if (ec)
    throw std::runtime_error(fmt::format("cannot write '{}': cannot create directory '{}': {}",
                                         path.string(), parent.string(), ec.message()));
}

// fsync on a path. Directories are synced so that the rename itself is on disk.
void sync_path(const fs::path& p, bool directory) {
  const int fd = ::open(p.c_str(), directory ? (O_RDONLY | O_DIRECTORY) : O_RDONLY);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot open '{}' for fsync: {}", p.string(), reason(errno)));
  const int rc = ::fsync(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw std::runtime_error(fmt::format("fsync '{}' failed: {}", p.string(), reason(err)));
}

fs::path directory_of(const fs::path& path) {
  const fs::path parent = path.parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

// Renames partial onto path (replacing it). Throws a bare reason; callers add the path.
void finish(const fs::path& partial, const fs::path& path, Durability durability) {
  if (durability == Durability::fsync) sync_path(partial, false);
  std::error_code ec;
  fs::rename(partial, path, ec);
  if (ec) throw std::runtime_error(fmt::format("cannot rename '{}' onto it: {}", partial.string(), ec.message()));
  if (durability == Durability::fsync) sync_path(directory_of(path), true);
}

}  // namespace

fs::path partial_path(const fs::path& path) {
  fs::path p = path;
  p += ".partial";
  return p;
}

void write_atomically(const fs::path& path, const std::function<void(const fs::path&)>& write,
                      Durability durability) {
  if (path.empty() || !path.has_filename())
    throw std::invalid_argument(fmt::format("write_atomically: '{}' is not a file name", path.string()));
  create_parent_directories(path);
  const fs::path partial = partial_path(path);
  std::error_code ignored;
  fs::remove(partial, ignored);  // leftover of an interrupted earlier attempt
  try {
    write(partial);
    if (!fs::is_regular_file(partial, ignored))
      throw std::runtime_error(fmt::format("'{}' was not created", partial.string()));
    finish(partial, path, durability);
  } catch (const std::exception& e) {
    fs::remove(partial, ignored);
    throw std::runtime_error(fmt::format("cannot write '{}': {}", path.string(), e.what()));
  } catch (...) {
    fs::remove(partial, ignored);
    throw;
  }
}

void write_text_atomically(const fs::path& path, std::string_view text, Durability durability) {
  AtomicFile f(path);
  f.write(text);
  f.commit(durability);
}

// ---- AtomicFile -------------------------------------------------------------------------------

AtomicFile::AtomicFile(fs::path path) : path_(std::move(path)) {
  if (path_.empty() || !path_.has_filename())
    throw std::invalid_argument(fmt::format("AtomicFile: '{}' is not a file name", path_.string()));
  create_parent_directories(path_);
  partial_ = partial_path(path_);
  file_ = std::fopen(partial_.c_str(), "wb");
  if (!file_) fail(fmt::format("cannot create '{}'", partial_.string()), errno);
}

AtomicFile::~AtomicFile() { discard(); }

AtomicFile::AtomicFile(AtomicFile&& o) noexcept
    : path_(std::move(o.path_)), partial_(std::move(o.partial_)), file_(std::exchange(o.file_, nullptr)) {}

AtomicFile& AtomicFile::operator=(AtomicFile&& o) noexcept {
  if (this != &o) {
    discard();
    path_ = std::move(o.path_);
    partial_ = std::move(o.partial_);
    file_ = std::exchange(o.file_, nullptr);
  }
  return *this;
}

void AtomicFile::fail(const std::string& what, int err) {
  discard();
  throw std::runtime_error(fmt::format("cannot write '{}': {}: {}", path_.string(), what, reason(err)));
}

void AtomicFile::write(std::string_view bytes) {
  if (!file_) throw std::logic_error(fmt::format("AtomicFile '{}': write after close", path_.string()));
  if (bytes.empty()) return;
  errno = 0;
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    fail(fmt::format("write to '{}' failed", partial_.string()), errno ? errno : EIO);
}

void AtomicFile::flush() {
  if (!file_) throw std::logic_error(fmt::format("AtomicFile '{}': flush after close", path_.string()));
  if (std::fflush(file_) != 0) fail(fmt::format("flush of '{}' failed", partial_.string()), errno);
}

void AtomicFile::commit(Durability durability) {
  if (!file_) throw std::logic_error(fmt::format("AtomicFile '{}': commit after close", path_.string()));
  // fclose reports errors of the final buffered write (disk full shows up here).
  std::FILE* f = std::exchange(file_, nullptr);
  errno = 0;
  if (std::fclose(f) != 0) {
    const int err = errno ? errno : EIO;
    std::error_code ignored;
    fs::remove(partial_, ignored);
    throw std::runtime_error(fmt::format("cannot write '{}': closing '{}' failed: {}", path_.string(),
                                         partial_.string(), reason(err)));
  }
  try {
    finish(partial_, path_, durability);
  } catch (const std::exception& e) {
    std::error_code ignored;
    fs::remove(partial_, ignored);
    throw std::runtime_error(fmt::format("cannot write '{}': {}", path_.string(), e.what()));
  }
}

void AtomicFile::discard() noexcept {
  if (!file_) return;
  std::fclose(std::exchange(file_, nullptr));
  std::error_code ignored;
  fs::remove(partial_, ignored);
}

}  // namespace geosph::io
