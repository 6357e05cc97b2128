// The exec test bodies on the GPU (label gpu): sort, scan and reductions through Thrust's CUDA
// system must give what std gives on the host.
#include "../unit/core/exec/exec_test_body.hpp"

#include "geosph/core/exec/spaces.hpp"

using namespace geosph;

class ExecGpu : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!exec::cuda_available()) GTEST_SKIP() << "no CUDA device";
  }
};

TEST_F(ExecGpu, SortByKeyIsStable) {
  for (int n : {0, 1, 2, 1000, 1000000}) geosph_test::check_sort_by_key_is_stable_and_matches_std<exec::Cuda>(n);
}

TEST_F(ExecGpu, ScanAndReductionsMatchStd) {
  for (int n : {0, 1, 5, 1000, 1000000}) geosph_test::check_scan_and_reductions<exec::Cuda>(n);
}

TEST_F(ExecGpu, GatherBytesPacksTheNamedElements) { geosph_test::check_gather_bytes<exec::Cuda>(); }

TEST_F(ExecGpu, DeviceMirrorRoundTrip) {
  exec::Array<Real> d(exec::MemorySpace::device, 1000, "d");
  exec::Array<Real> h(exec::MemorySpace::host, 1000, "h");
  for (Index i = 0; i < 1000; ++i) h.host(i) = Real(i) * Real(0.5);
  exec::deep_copy(d, h);
  auto back = exec::to_host(d);
  EXPECT_NE(back.data(), d.data());
  for (Index i = 0; i < 1000; ++i) ASSERT_EQ(back.host(i), Real(i) * Real(0.5));
  EXPECT_THROW(d.host(0), std::logic_error);  // device memory is not touched from the host
}
