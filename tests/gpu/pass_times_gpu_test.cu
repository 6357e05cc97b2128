// Pass times by call site on the GPU (label gpu): CUDA events around each kernel, resolved at
// collect; the same body as the host spaces' (tests/unit/core/exec/pass_times_test.cpp).
#include "../unit/core/exec/pass_times_test_body.hpp"

#include "geosph/core/exec/spaces.hpp"

TEST(PassTimesGpu, SitesLaunchesAndTimes) {
  if (!geosph::exec::cuda_available()) GTEST_SKIP() << "no CUDA device";
  geosph_test::check_pass_times<geosph::exec::Cuda>();
}
