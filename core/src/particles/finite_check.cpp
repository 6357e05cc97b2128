// The watchdog's scan (finite_check.hpp).
#include "geosph/core/particles/finite_check.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

#include "geosph/core/exec/algorithms.hpp"

namespace geosph {

namespace {

Real field_sum(exec::MemorySpace space, exec::View<const Real> v) {
  if (space == exec::MemorySpace::host) return exec::reduce_sum(exec::OpenMP{}, v);  // the run's threads
#if defined(GEOSPH_HAVE_CUDA)
  return exec::reduce_sum(exec::Cuda{}, v);
#else
  throw std::logic_error("first_non_finite: a device particle set in a build without CUDA");
#endif
}

}  // namespace

template <int D>
NonFiniteValue first_non_finite(const ParticleSet<D>& ps) {
  const Index n = ps.size();
  for (const FieldInfo& info : ps.fields()) {
    if (info.type != FieldType::real || n == 0) continue;
    const auto& f = ps.raw(info.name);
    const Index count = n * Index(info.components);
    const exec::View<const Real> v{f.reals.data(), count};
    // A sum of finite values can overflow to infinity only near 1e308: then the scan below finds
    // nothing and the field passes.
    if (std::isfinite(field_sum(ps.space(), v))) continue;
    std::vector<Real> host(static_cast<std::size_t>(count));
    exec::copy_bytes(exec::MemorySpace::host, host.data(), ps.space(), f.reals.data(), sizeof(Real) * std::size_t(count));
    for (Index k = 0; k < count; ++k)
      if (!std::isfinite(host[std::size_t(k)])) return {info.name, k / Index(info.components), int(k % Index(info.components))};
  }
  return {};
}

template NonFiniteValue first_non_finite<2>(const ParticleSet<2>&);
template NonFiniteValue first_non_finite<3>(const ParticleSet<3>&);

}  // namespace geosph
