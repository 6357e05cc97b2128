#include "geosph/core/particles/generate.hpp"

#include <cmath>
#include <stdexcept>

namespace geosph {

template <int D>
BodyParticles<D> generate_lattice(const shapes::Shape<D>& shape, Real spacing, Real density,
                                  const std::string& what) {
  if (!(spacing > 0)) throw std::invalid_argument(what + ": particle spacing must be > 0");
  if (!(density > 0)) throw std::invalid_argument(what + ": density must be > 0");
  shapes::validate(shape, what);
  const auto box = shapes::bounds(shape);
  const Vec<D> anchor = shapes::lattice_anchor(shape);
  // Lattice index range covering the bounding box: points anchor + (k + 1/2) d.
  Eigen::Matrix<long, D, 1> lo, hi;
  for (int c = 0; c < D; ++c) {
    lo[c] = long(std::floor((double(box.min[c]) - anchor[c]) / spacing - 0.5)) - 1;
    hi[c] = long(std::ceil((double(box.max[c]) - anchor[c]) / spacing - 0.5)) + 1;
  }
  const double cells = [&] {
    double c = 1;
    for (int k = 0; k < D; ++k) c *= double(hi[k] - lo[k] + 1);
    return c;
  }();
  if (cells > 4e9) throw std::invalid_argument(what + ": more than 4e9 lattice points: spacing too small for this shape");

  BodyParticles<D> out;
  Eigen::Matrix<long, D, 1> k = lo;
  // Odometer over the lattice indices, x fastest.
  while (true) {
    Vec<D> p;
    for (int c = 0; c < D; ++c) p[c] = Real(double(anchor[c]) + (double(k[c]) + 0.5) * spacing);
    if (shapes::contains(shape, p)) out.x.push_back(p);
    int c = 0;
    for (; c < D; ++c) {
      if (++k[c] <= hi[c]) break;
      k[c] = lo[c];
    }
    if (c == D) break;
  }
  if (out.x.empty())
    throw std::invalid_argument(what + ": the shape holds no particle at spacing " +
                                std::to_string(spacing) + " (shape smaller than the spacing?)");
  out.volume_each = Real(shapes::volume(shape) / double(out.x.size()));
  out.mass_each = density * out.volume_each;
  return out;
}

template <int D>
ParticleSet<D> generate_bodies(const std::vector<BodySpec<D>>& bodies, Real spacing) {
  std::vector<BodyParticles<D>> parts;
  Index n = 0;
  for (const auto& b : bodies) {
    parts.push_back(generate_lattice(b.shape, spacing, b.density, "body '" + b.name + "'"));
    n += Index(parts.back().x.size());
  }
  ParticleSet<D> ps(exec::MemorySpace::host, n);
  auto x = ps.template add<Vec<D>>(field::position);
  auto X = ps.template add<Vec<D>>(field::ref_position);
  ps.template add<Vec<D>>(field::velocity);
  auto m = ps.template add<Real>(field::mass);
  auto V0 = ps.template add<Real>(field::ref_volume);
  auto body = ps.template add<Index>(field::body);
  Index i = 0;
  for (std::size_t b = 0; b < bodies.size(); ++b)
    for (const auto& p : parts[b].x) {
      x[i] = X[i] = p;
      m[i] = parts[b].mass_each;
      V0[i] = parts[b].volume_each;
      body[i] = bodies[b].id;
      ++i;
    }
  return ps;
}

template BodyParticles<2> generate_lattice(const shapes::Shape<2>&, Real, Real, const std::string&);
template BodyParticles<3> generate_lattice(const shapes::Shape<3>&, Real, Real, const std::string&);
template ParticleSet<2> generate_bodies(const std::vector<BodySpec<2>>&, Real);
template ParticleSet<3> generate_bodies(const std::vector<BodySpec<3>>&, Real);

}  // namespace geosph
