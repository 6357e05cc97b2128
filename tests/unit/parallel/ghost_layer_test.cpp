// par::GhostLayer on one rank (tests/unit/parallel/ghost_layer_test_body.hpp); its device path
// runs in tests/gpu/halo_gpu_test.cpp, the halo between ranks in tests/mpi.
#include "ghost_layer_test_body.hpp"

TEST(GhostLayer, RefreshCopiesTheOwnersIntoTheGhosts) { geosph_test::check_self_halo_refresh(geosph::exec::MemorySpace::host); }
