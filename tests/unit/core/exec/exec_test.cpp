#include "exec_test_body.hpp"

#include "geosph/core/exec/for_each.hpp"
#include "geosph_test/backends.hpp"

using namespace geosph;
using namespace geosph::exec;

template <class Space>
class ExecTest : public ::testing::Test {};
TYPED_TEST_SUITE(ExecTest, geosph_test::HostSpaces, geosph_test::SpaceNames);

TYPED_TEST(ExecTest, ForEachVisitsEveryIndexOnce) {
  const Index n = 100003;
  Array<Index> hits(MemorySpace::host, n);
  auto h = hits.view();
  for_each(TypeParam{}, n, [=](Index i) { h[i] += i + 1; });
  for (Index i = 0; i < n; ++i) ASSERT_EQ(hits.host(i), i + 1) << "index " << i;
}

TYPED_TEST(ExecTest, SortByKeyIsStable) {
  for (int n : {0, 1, 2, 1000, 100000}) geosph_test::check_sort_by_key_is_stable_and_matches_std<TypeParam>(n);
}

TYPED_TEST(ExecTest, ScanAndReductionsMatchStd) {
  for (int n : {0, 1, 5, 1000, 100000}) geosph_test::check_scan_and_reductions<TypeParam>(n);
}

TYPED_TEST(ExecTest, GatherBytesPacksTheNamedElements) { geosph_test::check_gather_bytes<TypeParam>(); }

TEST(Memory, SeparateMirrorNeedsACopy) {
  set_mirror_mode(MirrorMode::separate);
  Array<Real> a(MemorySpace::host, 4, "a");
  a.host(2) = 3.5;
  Array<Real> m = create_host_mirror(a);
  EXPECT_NE(m.data(), a.data());
  EXPECT_EQ(m.host(2), 0.0);  // not copied yet: a missing deep_copy is visible
  deep_copy(m, a);
  EXPECT_EQ(m.host(2), 3.5);
}

TEST(Memory, AliasMirrorSharesHostMemory) {
  set_mirror_mode(MirrorMode::alias);
  Array<Real> a(MemorySpace::host, 4, "a");
  Array<Real> m = create_host_mirror(a);
  EXPECT_EQ(m.data(), a.data());
  set_mirror_mode(MirrorMode::separate);
}

TEST(Memory, DeviceArrayWithoutCudaIsAClearError) {
#if !defined(GEOSPH_HAVE_CUDA)
  try {
    Array<Real> d(MemorySpace::device, 10, "d");
    FAIL() << "expected an exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("without CUDA"), std::string::npos);
  }
#else
  GTEST_SKIP() << "CUDA build";
#endif
}

TEST(Memory, SizeMismatchIsRejected) {
  Array<Real> a(MemorySpace::host, 4, "a"), b(MemorySpace::host, 5, "b");
  EXPECT_THROW(deep_copy(a, b), std::invalid_argument);
}
