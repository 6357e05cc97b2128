// StridedView on the GPU (label gpu): device memory's component-major layout, written and read
// by kernels (tests/unit/core/exec/strided_view_test_body.hpp).
#include "../unit/core/exec/strided_view_test_body.hpp"

#include "geosph/core/exec/spaces.hpp"

TEST(StridedViewGpu, LayoutOfTheSpacesMemory) {
  if (!geosph::exec::cuda_available()) GTEST_SKIP() << "no CUDA device";
  geosph_test::check_strided_view_layout<geosph::exec::Cuda, geosph::Mat<3>>();
  geosph_test::check_strided_view_layout<geosph::exec::Cuda, geosph::Mat<2>>();
  geosph_test::check_strided_view_layout<geosph::exec::Cuda, geosph::Vec<3>>();
}
