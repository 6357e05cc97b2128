#pragma once
// Body of the StridedView tests (exec/strided_view.hpp), templated on the space: host spaces in
// strided_view_test.cpp, Cuda in tests/gpu/strided_view_gpu_test.cu (a .cu: it launches for_each).
// The layout a space's passes use is the one its memory holds: interleaved in host memory (the
// particle fields' own), component-major in device memory (component c of particle i at c n + i).
// Each value is written by a pass of that space and checked by its address on the host, then
// read back by a pass and compared with what was written: a wrong stride in either direction
// puts values where the other layout has them.
#include <gtest/gtest.h>

#include "geosph/core/exec/for_each.hpp"
#include "geosph/core/exec/memory.hpp"
#include "geosph/core/exec/strided_view.hpp"
#include "geosph/core/types.hpp"

namespace geosph_test {

template <class Space, class M>
void check_strided_view_layout() {
  using namespace geosph;
  using namespace geosph::exec;
  constexpr int C = StridedView<M>::components;
  const Index n = 37;  // not a multiple of a warp: the last lanes of the last warp are idle
  const bool component_major = Space::memory == MemorySpace::device;
  Array<Real> data(Space::memory, C * n, "strided");
  const auto v = StridedView<M>::in(Space::memory, data.data(), n);
  EXPECT_EQ(v.particle_stride, component_major ? 1 : C);
  EXPECT_EQ(v.component_stride, component_major ? n : 1);
  // Component c of particle i is 1000 i + c (exact in float too: below 2^24).
  for_each(Space{}, n, [=] GEOSPH_HD(Index i) {
    M m;
    for (int c = 0; c < C; ++c) m.data()[c] = Real(1000 * i + c);
    v.store(i, m);
  });
  const Array<Real> h = to_host(data);
  for (Index i = 0; i < n; ++i)
    for (int c = 0; c < C; ++c) {
      const Index at = component_major ? c * n + i : i * C + c;
      ASSERT_EQ(h.host(at), Real(1000 * i + c)) << "particle " << i << " component " << c;
    }
  // Read back in a pass: each matrix as written (M's own component order).
  Array<Index> wrong(Space::memory, n, "wrong");
  const auto w = wrong.view();
  for_each(Space{}, n, [=] GEOSPH_HD(Index i) {
    const M m = v[i];
    Index bad = 0;
    for (int c = 0; c < C; ++c) bad += m.data()[c] != Real(1000 * i + c);
    w[i] = bad;
  });
  const Array<Index> hw = to_host(wrong);
  for (Index i = 0; i < n; ++i) ASSERT_EQ(hw.host(i), 0) << "particle " << i << " read back wrong";
}

}  // namespace geosph_test
