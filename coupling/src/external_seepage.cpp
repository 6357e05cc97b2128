// ExternalSeepage: an external model's pore pressure on the particles, then f_ext = -V grad p.
#include <stdexcept>

#include "geosph/coupling/seepage.hpp"

namespace geosph::coupling {

namespace {
template <class T>
void copy_field(exec::Array<Real>& dst, const T* src, Index count) {
  exec::copy_bytes(dst.space(), dst.data(), exec::MemorySpace::host, src, sizeof(T) * std::size_t(count));
}
}  // namespace

template <int D>
ExternalSeepage<D>::ExternalSeepage(ParticleSet<D>& ps, std::shared_ptr<PorePressureModel<D>> model,
                                    std::unique_ptr<fluid::PressureForce<D>> force)
    : ps_(ps), model_(std::move(model)), force_(std::move(force)) {
  if (!model_ || !force_) throw std::invalid_argument("external seepage: no model or no pressure force");
  for (const char* f : {fluid::field::wet, fluid::field::pressure, fluid::field::pressure_gradient})
    if (!ps_.has(f)) throw std::invalid_argument(std::string("external seepage: no field '") + f + "'");
}

template <int D>
void ExternalSeepage<D>::before_solid(double t, Real) {
  const Index n = ps_.size();
  x_.resize(std::size_t(n));
  p_.assign(std::size_t(n), Real(0));
  g_.assign(std::size_t(n), Vec<D>::Zero());
  auto& xa = ps_.raw(geosph::field::position).reals;
  if (n > 0) exec::copy_bytes(exec::MemorySpace::host, x_.data(), xa.space(), xa.data(), sizeof(Vec<D>) * std::size_t(n));
  model_->evaluate(t, x_, p_, g_);
  if (p_.size() != std::size_t(n) || g_.size() != std::size_t(n))
    throw std::logic_error("external seepage: the model changed the size of p or g");
  const auto what = model_->provides();
  if (what == PorePressureModel<D>::Provides::force_density)
    for (auto& g : g_) g = -g;  // PressureForce applies f = -V g
  if (n > 0) {
    copy_field(ps_.raw(fluid::field::pressure).reals, p_.data(), n);
    if (what != PorePressureModel<D>::Provides::pressure) copy_field(ps_.raw(fluid::field::pressure_gradient).reals, g_.data(), n);
  }
  force_->apply(what != PorePressureModel<D>::Provides::pressure);
}

template class ExternalSeepage<2>;
template class ExternalSeepage<3>;

}  // namespace geosph::coupling
