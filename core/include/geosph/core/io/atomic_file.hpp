#pragma once
// Crash-safe output files: everything is written to `<name>.partial` next to its final name and
// renamed onto it only once complete. rename(2) within one directory is atomic on POSIX file
// systems, so a reader (or a restart after a kill) sees either the previous complete file or the
// new complete file, never a truncated one under the final name. A leftover `.partial` marks an
// interrupted write; it is overwritten by the next attempt.
//
// Errors (directory cannot be created, file cannot be opened, write or close fails, disk full,
// rename fails) throw std::runtime_error whose message names the final path and the reason; the
// .partial file is removed and an existing final file is left untouched.
#include <cstdio>
#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace geosph::io {

/// `<path>.partial`, the name a file has while it is being written.
std::filesystem::path partial_path(const std::filesystem::path& path);

/// Whether to fsync the file and its directory before and after the rename. Without it the
/// rename is still atomic for other processes; with it the new file also survives a power loss
/// (slower: use for checkpoints, not for every snapshot).
enum class Durability { rename_only, fsync };

/// Creates the parent directories of `path`, calls `write(partial)` which must create and
/// complete the file `partial` (and throw on any failure), then renames it onto `path`.
void write_atomically(const std::filesystem::path& path,
                      const std::function<void(const std::filesystem::path& partial)>& write,
                      Durability durability = Durability::rename_only);

/// write_atomically for a text (or any byte) buffer.
void write_text_atomically(const std::filesystem::path& path, std::string_view text,
                           Durability durability = Durability::rename_only);

/// A file written incrementally (logs, probe series) under `<path>.partial` and renamed onto
/// `path` by commit(). Destroying an AtomicFile that was not committed discards the partial file
/// (the exception path); a process that is killed leaves the .partial with everything flushed
/// so far, which is the evidence of an unfinished run.
class AtomicFile {
 public:
  /// Creates the parent directories and opens `<path>.partial` for writing (truncating it).
  explicit AtomicFile(std::filesystem::path path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  AtomicFile(AtomicFile&& o) noexcept;
  AtomicFile& operator=(AtomicFile&& o) noexcept;

  void write(std::string_view bytes);
  /// Hands buffered bytes to the OS, so that a killed process loses nothing written before.
  void flush();
  /// Closes the file and renames it onto its final name. The object is closed afterwards.
  void commit(Durability durability = Durability::rename_only);
  /// Closes and removes the partial file (no exception).
  void discard() noexcept;

  bool is_open() const { return file_ != nullptr; }
  const std::filesystem::path& path() const { return path_; }
  const std::filesystem::path& partial() const { return partial_; }

 private:
  [[noreturn]] void fail(const std::string& what, int err);

  std::filesystem::path path_;
  std::filesystem::path partial_;
  std::FILE* file_ = nullptr;
};

}  // namespace geosph::io
