// StridedView on the host spaces: the interleaved layout of host memory, written and read by passes.
#include "strided_view_test_body.hpp"

#include "geosph_test/backends.hpp"

using namespace geosph;

template <class Space>
class StridedViewTest : public ::testing::Test {};
TYPED_TEST_SUITE(StridedViewTest, geosph_test::HostSpaces, geosph_test::SpaceNames);

TYPED_TEST(StridedViewTest, LayoutOfTheSpacesMemory) {
  geosph_test::check_strided_view_layout<TypeParam, Mat<3>>();
  geosph_test::check_strided_view_layout<TypeParam, Mat<2>>();
  geosph_test::check_strided_view_layout<TypeParam, Vec<3>>();
}
