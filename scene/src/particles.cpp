#include "geosph/scene/particles.hpp"

#include <stdexcept>

#include "geosph/core/particles/placement.hpp"

namespace geosph::scene {

template <int D>
ParticleSet<D> generate_particles(const CaseSpec& spec) {
  if (spec.dimension != D)
    throw std::invalid_argument("generate_particles<" + std::to_string(D) + ">: the case is " +
                                std::to_string(spec.dimension) + "D");
  ParticleSet<D> ps = generate_bodies<D>(spec.in<D>().bodies, Real(spec.demo.spacing));
  check_body_placement<D>(ps, body_names<D>(spec), Real(spec.demo.spacing), spec.allow_distant_bodies ? 0.0 : 10.0);
  check_shape_overlap<D>(ps, spec.in<D>().bodies, Real(spec.demo.spacing));
  return ps;
}

template ParticleSet<2> generate_particles<2>(const CaseSpec&);
template ParticleSet<3> generate_particles<3>(const CaseSpec&);

}  // namespace geosph::scene
