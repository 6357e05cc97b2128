#include "geosph/core/particles/particle_io.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace geosph {

template <int D>
std::vector<io::FieldRef> field_refs(const ParticleSet<D>& host, const std::vector<std::string>& names) {
  if (host.space() != exec::MemorySpace::host)
    throw std::invalid_argument("field_refs: the particle set lives in device memory; use to_host()");
  std::vector<std::string> wanted = names;
  if (wanted.empty())
    for (const auto& f : host.fields()) wanted.push_back(f.name);
  std::vector<io::FieldRef> out;
  for (const auto& name : wanted) {
    if (!host.has(name)) {
      std::string known;
      for (const auto& f : host.fields()) known += (known.empty() ? "" : ", ") + f.name;
      throw std::invalid_argument("no particle field '" + name + "' (fields: " + known + ")");
    }
    const auto& f = host.raw(name);
    if (f.info.type == FieldType::real)
      out.push_back(io::real_field(name, f.reals.data(), host.size(), f.info.components));
    else
      out.push_back(io::index_field(name, f.indices.data(), host.size(), f.info.components));
  }
  return out;
}

template <int D>
ParticleSet<D> particles_from_checkpoint(const io::Checkpoint& c, const std::string& source) {
  if (c.dimension != D)
    throw std::invalid_argument(source + ": checkpoint is " + std::to_string(c.dimension) +
                                "D, the case is " + std::to_string(D) + "D");
  if (c.fields.empty()) throw std::invalid_argument(source + ": checkpoint holds no fields");
  const Index n = c.fields.front().n;
  if (n <= 0) throw std::invalid_argument(source + ": checkpoint holds no particles");
  ParticleSet<D> ps(exec::MemorySpace::host, n);
  for (const auto& f : c.fields) {
    if (f.n != n)
      throw std::invalid_argument(source + ": field '" + f.name + "' has " + std::to_string(f.n) +
                                  " particles, '" + c.fields.front().name + "' has " + std::to_string(n));
    const bool real = f.type == io::FieldRef::Type::real;
    ps.add_raw({f.name, real ? FieldType::real : FieldType::index, f.components});
    auto& dst = ps.raw(f.name);
    // (memcpy of zero bytes from or to a null pointer is still undefined: UBSan, fuzzing)
    if (real && !f.real.empty())
      std::memcpy(dst.reals.data(), f.real.data(), sizeof(Real) * f.real.size());
    else if (!real && !f.index.empty())
      std::memcpy(dst.indices.data(), f.index.data(), sizeof(Index) * f.index.size());
  }
  return ps;
}

template std::vector<io::FieldRef> field_refs(const ParticleSet<2>&, const std::vector<std::string>&);
template std::vector<io::FieldRef> field_refs(const ParticleSet<3>&, const std::vector<std::string>&);
template ParticleSet<2> particles_from_checkpoint(const io::Checkpoint&, const std::string&);
template ParticleSet<3> particles_from_checkpoint(const io::Checkpoint&, const std::string&);

}  // namespace geosph
