// par::GhostLayer's refresh of an array in device memory (label gpu): a GPU rank's halo, checked
// on one rank with a halo of its own particles (tests/unit/parallel/ghost_layer_test_body.hpp).
#include "../unit/parallel/ghost_layer_test_body.hpp"

#include "geosph/core/exec/spaces.hpp"

TEST(HaloGpu, RefreshOfADeviceArrayCopiesTheOwnersIntoTheGhosts) {
  if (!geosph::exec::cuda_available()) GTEST_SKIP() << "no CUDA device";
  geosph_test::check_self_halo_refresh(geosph::exec::MemorySpace::device);
}
