// main() of the MPI tests: MPI up (MpiSession), GoogleTest on every rank, and the process exits
// non-zero when any rank failed (so mpiexec, and ctest, report the failure of one rank).
#include <gtest/gtest.h>

#include "geosph/parallel/communicator.hpp"

int main(int argc, char** argv) {
  geosph::par::MpiSession mpi(argc, argv);
  ::testing::InitGoogleTest(&argc, argv);
  const int failed = RUN_ALL_TESTS() != 0 ? 1 : 0;
  const auto comm = geosph::par::Communicator::world();
  return comm.sum(std::int64_t(failed)) > 0 ? 1 : 0;
}
