#pragma once
// Kernel summation of a particle's density over its neighbour row: rho_i = sum_j m_j W(r_ij),
// including j = i. It is the simplest gather pass (one kernel evaluation per neighbour) and serves
// the neighbour/I-O demonstration, the gather benchmark and free-surface detection later.
#include "geosph/core/exec/memory.hpp"
#include "geosph/core/kernel/cubic_spline.hpp"

namespace geosph {

template <int D>
struct DensitySummation {
  exec::View<const Vec<D>> x;
  exec::View<const Real> m;
  CubicSpline<D> w;

  /// Neighbours of i are nb[begin .. end); entries beyond the kernel radius (Verlet skin) add 0.
  GEOSPH_HD Real operator()(Index i, const Index* nb, Index begin, Index end) const {
    const Vec<D> xi = x[i];
    Real rho = m[i] * w.value(0);
    for (Index k = begin; k < end; ++k) {
      const Index j = nb[k];
      rho += m[j] * w.value((xi - x[j]).norm());
    }
    return rho;
  }
};

}  // namespace geosph
