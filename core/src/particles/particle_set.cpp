#include "geosph/core/particles/particle_set.hpp"

namespace geosph {

template <int D>
void ParticleSet<D>::add_raw(const FieldInfo& info) {
  if (has(info.name)) throw std::logic_error("particle field '" + info.name + "' exists already");
  Field f{info, {}, {}};
  const Index count = n_ * info.components;
  if (info.type == FieldType::real)
    f.reals = exec::Array<Real>(space_, count, info.name);
  else
    f.indices = exec::Array<Index>(space_, count, info.name);
  fields_.emplace(info.name, std::move(f));
  order_.push_back(info.name);
}

template <int D>
std::vector<FieldInfo> ParticleSet<D>::fields() const {
  std::vector<FieldInfo> out;
  for (const auto& name : order_) out.push_back(fields_.at(name).info);
  return out;
}

template <int D>
typename ParticleSet<D>::Field& ParticleSet<D>::raw(const std::string& name) {
  auto it = fields_.find(name);
  if (it == fields_.end()) throw FieldLayoutError("no particle field '" + name + "'");
  return it->second;
}

template <int D>
const typename ParticleSet<D>::Field& ParticleSet<D>::raw(const std::string& name) const {
  return const_cast<ParticleSet*>(this)->raw(name);
}

template <int D>
typename ParticleSet<D>::Field& ParticleSet<D>::checked(const std::string& name, FieldType type,
                                                        int components) {
  Field& f = raw(name);
  if (f.info.type != type || f.info.components != components)
    throw FieldLayoutError("particle field '" + name + "' has " +
                           std::to_string(f.info.components) + " " +
                           (f.info.type == FieldType::real ? "real" : "index") +
                           " components, accessed as " + std::to_string(components) + " " +
                           (type == FieldType::real ? "real" : "index"));
  return f;
}

template <int D>
ParticleSet<D> ParticleSet<D>::copy_to(exec::MemorySpace space) const {
  ParticleSet out(space, n_);
  for (const auto& name : order_) {
    const Field& src = fields_.at(name);
    out.add_raw(src.info);
    Field& dst = out.raw(name);
    if (src.info.type == FieldType::real)
      exec::deep_copy(dst.reals, src.reals);
    else
      exec::deep_copy(dst.indices, src.indices);
  }
  return out;
}

template <int D>
ParticleSet<D> ParticleSet<D>::to_host() const {
  return copy_to(exec::MemorySpace::host);
}

template <int D>
std::size_t ParticleSet<D>::bytes() const {
  std::size_t b = 0;
  for (const auto& [name, f] : fields_)
    b += f.reals.size() * sizeof(Real) + f.indices.size() * sizeof(Index);
  return b;
}

template class ParticleSet<2>;
template class ParticleSet<3>;

}  // namespace geosph
