// Communicator on MPI_COMM_WORLD (built when CMake found MPI's C library).
#include <mpi.h>

#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

#include "geosph/parallel/communicator.hpp"

namespace geosph::par {

namespace {
bool mpi_running() {
  int init = 0, fin = 0;
  MPI_Initialized(&init);
  MPI_Finalized(&fin);
  return init && !fin;
}
void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed (error " + std::to_string(rc) + ")");
}
template <class T>
T reduce(bool mpi, T v, MPI_Datatype type, MPI_Op op) {
  if (!mpi) return v;
  T out{};
  check(MPI_Allreduce(&v, &out, 1, type, op, MPI_COMM_WORLD), "MPI_Allreduce");
  return out;
}
std::vector<double> reduce(bool mpi, const std::vector<double>& v, MPI_Op op) {
  if (!mpi || v.empty()) return v;
  std::vector<double> out(v.size());
  check(MPI_Allreduce(v.data(), out.data(), int(v.size()), MPI_DOUBLE, op, MPI_COMM_WORLD), "MPI_Allreduce");
  return out;
}
}  // namespace

bool built_with_mpi() { return true; }

Communicator Communicator::world() {
  Communicator c;
  if (!mpi_running()) return c;
  c.mpi_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &c.rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &c.size_);
  return c;
}

double Communicator::sum(double v) const { return reduce(mpi_, v, MPI_DOUBLE, MPI_SUM); }
std::int64_t Communicator::sum(std::int64_t v) const { return reduce(mpi_, v, MPI_INT64_T, MPI_SUM); }
double Communicator::min(double v) const { return reduce(mpi_, v, MPI_DOUBLE, MPI_MIN); }
double Communicator::max(double v) const { return reduce(mpi_, v, MPI_DOUBLE, MPI_MAX); }
std::vector<double> Communicator::sum(const std::vector<double>& v) const { return reduce(mpi_, v, MPI_SUM); }
std::vector<double> Communicator::min(const std::vector<double>& v) const { return reduce(mpi_, v, MPI_MIN); }
std::vector<double> Communicator::max(const std::vector<double>& v) const { return reduce(mpi_, v, MPI_MAX); }

std::vector<std::int64_t> Communicator::all_gather(std::int64_t v) const {
  std::vector<std::int64_t> out(std::size_t(size_), v);
  if (mpi_) check(MPI_Allgather(&v, 1, MPI_INT64_T, out.data(), 1, MPI_INT64_T, MPI_COMM_WORLD), "MPI_Allgather");
  return out;
}

std::vector<std::vector<char>> Communicator::all_to_all(const std::vector<std::vector<char>>& send) const {
  if (int(send.size()) != size_)
    throw std::invalid_argument("Communicator::all_to_all: " + std::to_string(send.size()) + " buffers for " + std::to_string(size_) + " ranks");
  if (!mpi_) return send;
  const std::size_t ranks = std::size_t(size_);
  std::vector<std::int64_t> send_bytes(ranks), recv_bytes(ranks);
  for (int r = 0; r < size_; ++r) send_bytes[std::size_t(r)] = std::int64_t(send[std::size_t(r)].size());
  check(MPI_Alltoall(send_bytes.data(), 1, MPI_INT64_T, recv_bytes.data(), 1, MPI_INT64_T, MPI_COMM_WORLD), "MPI_Alltoall");
  // MPI_Alltoallv counts and displacements are int: one exchange holds at most 2 GiB per rank.
  std::vector<int> sc(ranks), sd(ranks), rc(ranks), rd(ranks);
  std::int64_t s_total = 0, r_total = 0;
  for (int r = 0; r < size_; ++r) {
    sd[std::size_t(r)] = int(s_total), rd[std::size_t(r)] = int(r_total);
    sc[std::size_t(r)] = int(send_bytes[std::size_t(r)]), rc[std::size_t(r)] = int(recv_bytes[std::size_t(r)]);
    s_total += send_bytes[std::size_t(r)], r_total += recv_bytes[std::size_t(r)];
  }
  // Decided over the ranks (every rank throws, none is left waiting in the exchange).
  const bool too_large = s_total > std::numeric_limits<int>::max() || r_total > std::numeric_limits<int>::max();
  if (max(too_large ? 1.0 : 0.0) > 0)
    throw std::runtime_error("Communicator::all_to_all: more than 2 GiB in one exchange" +
                             (too_large ? " on rank " + std::to_string(rank_) : std::string(" on another rank")));
  std::vector<char> sbuf(static_cast<std::size_t>(s_total)), rbuf(static_cast<std::size_t>(r_total));
  for (int r = 0; r < size_; ++r)
    if (!send[std::size_t(r)].empty()) std::copy(send[std::size_t(r)].begin(), send[std::size_t(r)].end(), sbuf.begin() + sd[std::size_t(r)]);
  check(MPI_Alltoallv(sbuf.data(), sc.data(), sd.data(), MPI_BYTE, rbuf.data(), rc.data(), rd.data(), MPI_BYTE, MPI_COMM_WORLD),
        "MPI_Alltoallv");
  std::vector<std::vector<char>> out(ranks);
  for (int r = 0; r < size_; ++r)
    out[std::size_t(r)].assign(rbuf.begin() + rd[std::size_t(r)], rbuf.begin() + rd[std::size_t(r)] + rc[std::size_t(r)]);
  return out;
}

int Communicator::node_rank() const {
  if (!mpi_) return 0;
  MPI_Comm node;
  check(MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, rank_, MPI_INFO_NULL, &node), "MPI_Comm_split_type");
  int r = 0;
  MPI_Comm_rank(node, &r);
  MPI_Comm_free(&node);
  return r;
}

void Communicator::barrier() const {
  if (mpi_) check(MPI_Barrier(MPI_COMM_WORLD), "MPI_Barrier");
}

void Communicator::abort(int code) const {
  if (mpi_) MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

MpiSession::MpiSession(int& argc, char**& argv) {
  int init = 0;
  MPI_Initialized(&init);
  if (init) return;
  int provided = 0;
  // FUNNELED: OpenMP threads inside a rank, MPI calls from the main thread only.
  check(MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  owns_ = true;
  // MPI_Finalize at exit, registered now: handlers run in reverse order of registration, and
  // statics made later (PETSc's runtime in linalg, finalised by a static's destructor) are torn
  // down first, so PetscFinalize still finds MPI running.
  std::atexit([] {
    if (mpi_running()) MPI_Finalize();
  });
}

MpiSession::~MpiSession() = default;

}  // namespace geosph::par
