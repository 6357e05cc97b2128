#include "geosph/core/particles/select.hpp"

#include <cstring>
#include <stdexcept>
#include <string>

namespace geosph {

template <int D>
ParticleSet<D> select_particles(const ParticleSet<D>& ps, const std::vector<Index>& keep) {
  if (ps.space() != exec::MemorySpace::host) throw std::logic_error("select_particles: the particle set must be in host memory");
  std::vector<char> seen(std::size_t(ps.size()), 0);
  for (Index i : keep) {
    if (i < 0 || i >= ps.size())
      throw std::invalid_argument("select_particles: index " + std::to_string(i) + " out of range (" + std::to_string(ps.size()) + " particles)");
    if (seen[std::size_t(i)]++) throw std::invalid_argument("select_particles: index " + std::to_string(i) + " repeated");
  }
  const Index n = Index(keep.size());
  ParticleSet<D> out(exec::MemorySpace::host, n);
  for (const auto& info : ps.fields()) {
    out.add_raw(info);
    const auto& src = ps.raw(info.name);
    auto& dst = out.raw(info.name);
    const std::size_t c = std::size_t(info.components);
    if (info.type == FieldType::real) {
      for (Index k = 0; k < n; ++k)
        std::memcpy(dst.reals.data() + std::size_t(k) * c, src.reals.data() + std::size_t(keep[std::size_t(k)]) * c, c * sizeof(Real));
    } else {
      for (Index k = 0; k < n; ++k)
        std::memcpy(dst.indices.data() + std::size_t(k) * c, src.indices.data() + std::size_t(keep[std::size_t(k)]) * c, c * sizeof(Index));
    }
  }
  return out;
}

template ParticleSet<2> select_particles(const ParticleSet<2>&, const std::vector<Index>&);
template ParticleSet<3> select_particles(const ParticleSet<3>&, const std::vector<Index>&);

}  // namespace geosph
