// ExternalSeepage: an external model's pore pressure on the particles, then f_ext = -V grad p.
#include <cmath>
#include <sstream>
#include <string>
#include <stdexcept>

#include "geosph/coupling/seepage.hpp"

namespace geosph::coupling {

namespace {
template <int D>
std::string format(const Vec<D>& v) {
  std::ostringstream m;
  m << "(";
  for (int k = 0; k < D; ++k) m << (k ? ", " : "") << v[k];
  m << ")";
  return m.str();
}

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
  ++evaluations_;
  const auto where = [&](std::ostringstream& m) { m << " in its evaluation " << evaluations_ << " (t = " << t << " s)"; };
  if (p_.size() != std::size_t(n) || g_.size() != std::size_t(n)) {
    std::ostringstream m;
    m << "external seepage: the model resized p to " << p_.size() << " and grad_p to " << g_.size() << " (both must stay "
      << n << ", one per particle)";
    where(m);
    throw std::runtime_error(m.str());
  }
  const auto what = model_->provides();
  // A NaN or inf from the model would reach the forces of every neighbour within a step and the
  // output as a silent NaN: stop at the first one, named, before anything is written.
  for (Index i = 0; i < n; ++i) {
    const bool p_ok = std::isfinite(double(p_[std::size_t(i)]));
    const bool g_ok = what == PorePressureModel<D>::Provides::pressure || g_[std::size_t(i)].allFinite();
    if (p_ok && g_ok) continue;
    std::ostringstream m;
    m << "external seepage: the model returned " << (p_ok ? "grad_p" : "p") << " = ";
    if (p_ok)
      m << format<D>(g_[std::size_t(i)]);
    else
      m << p_[std::size_t(i)];
    m << " at particle " << i << " (x = " << format<D>(x_[std::size_t(i)]) << ")";
    where(m);
    throw std::runtime_error(m.str());
  }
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
