#pragma once
// The ranks of a run and the few collectives the decomposition needs (docs/parallel.md).
//
// With MPI (GEOSPH_HAVE_MPI: the build found MPI's C library) a Communicator is MPI_COMM_WORLD
// once MPI is initialised (MpiSession), and one rank otherwise; without MPI it is always one rank
// and every collective is the identity. No MPI type appears here: modules above talk to this
// class only, so one rank needs no MPI at run time and the headers need no mpi.h.
#include <cstdint>
#include <cstring>
#include <vector>

namespace geosph::par {

class Communicator {
 public:
  /// MPI_COMM_WORLD when MPI is initialised, otherwise a single rank.
  static Communicator world();
  /// A single rank (rank 0 of 1), whatever the build.
  static Communicator self() { return Communicator(); }

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool uses_mpi() const { return mpi_; }

  double sum(double v) const;
  std::int64_t sum(std::int64_t v) const;
  double min(double v) const;
  double max(double v) const;
  /// Element-wise over ranks; every rank passes the same length.
  std::vector<double> sum(const std::vector<double>& v) const;
  std::vector<double> min(const std::vector<double>& v) const;
  std::vector<double> max(const std::vector<double>& v) const;
  /// v of every rank, in rank order.
  std::vector<std::int64_t> all_gather(std::int64_t v) const;
  /// send[r]: the bytes for rank r (size() entries); returns what each rank sent to this one, by
  /// source rank. Collective.
  std::vector<std::vector<char>> all_to_all(const std::vector<std::vector<char>>& send) const;
  void barrier() const;
  /// This rank's index among the ranks on its own machine (MPI_COMM_TYPE_SHARED): which of the
  /// machine's GPUs it takes. 0 on one rank. Collective.
  int node_rank() const;
  /// Ends every rank's process with `code` (MPI_Abort): for a failure met on one rank where the
  /// others wait in a collective and cannot be told. One rank: std::exit(code).
  [[noreturn]] void abort(int code) const;

 private:
  Communicator() = default;
  int rank_ = 0, size_ = 1;
  bool mpi_ = false;
};

/// MPI_Init on construction when built with MPI and not yet initialised (a program's or a test's
/// main), MPI_Finalize at exit (std::atexit, after the statics made later, PETSc's among them);
/// nothing without MPI. One per process.
class MpiSession {
 public:
  MpiSession(int& argc, char**& argv);
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;

 private:
  bool owns_ = false;
};

/// True when this build links MPI (GEOSPH_HAVE_MPI).
bool built_with_mpi();

/// Every rank's values, concatenated in rank order, on every rank (one all_to_all of the same
/// bytes to each rank: for short lists, such as the particles an excavation removes). Collective.
inline std::vector<std::int64_t> all_gather_values(const Communicator& comm, const std::vector<std::int64_t>& v) {
  std::vector<char> bytes(v.size() * sizeof(std::int64_t));
  if (!v.empty()) std::memcpy(bytes.data(), v.data(), bytes.size());
  const auto got = comm.all_to_all(std::vector<std::vector<char>>(std::size_t(comm.size()), bytes));
  std::vector<std::int64_t> out;
  for (const auto& b : got) {
    const std::size_t n = b.size() / sizeof(std::int64_t), at = out.size();
    out.resize(at + n);
    if (n > 0) std::memcpy(out.data() + at, b.data(), n * sizeof(std::int64_t));
  }
  return out;
}

}  // namespace geosph::par
