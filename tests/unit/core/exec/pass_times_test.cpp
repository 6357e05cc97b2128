// Pass times by call site on the host spaces (exec/pass_times.hpp); the GPU's in
// tests/gpu/pass_times_gpu_test.cu.
#include "pass_times_test_body.hpp"

#include "geosph_test/backends.hpp"

template <class Space>
class PassTimesTest : public ::testing::Test {};
TYPED_TEST_SUITE(PassTimesTest, geosph_test::HostSpaces, geosph_test::SpaceNames);

TYPED_TEST(PassTimesTest, SitesLaunchesAndTimes) { geosph_test::check_pass_times<TypeParam>(); }
