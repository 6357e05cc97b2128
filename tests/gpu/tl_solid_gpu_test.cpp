// The TL solid on the GPU (label gpu) against the same solid on the host: a jittered 3D block
// and a 2D block with random initial velocities, 100 steps each; every field must agree to a
// few ulps times the number of steps (same operations; only FMA contraction and the order of
// library reductions differ between nvcc and g++). The scene features of the case format
// (friction by pair, surface loads, artificial viscosity, the probes' reductions) run in a
// crushed block of their own.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "geosph/core/exec/spaces.hpp"
#include "geosph/core/particles/generate.hpp"
#include "geosph/solid/constitutive/constitutive.hpp"
#include "geosph/solid/tl/detail/passes.hpp"
#include "geosph/solid/tl/tl_solid.hpp"

using namespace geosph;
using namespace geosph::solid;

namespace {
template <int D>
ParticleSet<D> moving_block(unsigned seed) {
  // Two bodies 3 d apart with random velocities: they meet, so the U set and the collision
  // stress run too.
  Vec<D> hi = Vec<D>::Constant(Real(0.1)), lo2 = Vec<D>::Zero(), hi2 = hi;
  lo2[0] = Real(0.12);
  hi2[0] = Real(0.22);
  auto ps = generate_bodies<D>({{shapes::Box<D>{Vec<D>::Zero(), hi}, Real(2000), 0, "a"},
                                {shapes::Box<D>{lo2, hi2}, Real(2000), 1, "b"}},
                               Real(0.01));
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  auto v = ps.template get<Vec<D>>(geosph::field::velocity);
  for (Index i = 0; i < ps.size(); ++i)
    for (int k = 0; k < D; ++k) v[i][k] = Real(0.5 * u(rng));
  return ps;
}

/// Every field of the two particle sets agrees: index fields exactly (kinds, materials,
/// corrected flags: a damage state that flipped would show here), real fields to 1e-9 of their
/// largest magnitude (same operations; only FMA contraction and library reduction order differ).
template <int D>
void expect_same_fields(const ParticleSet<D>& a, const ParticleSet<D>& b) {
  for (const auto& f : a.fields()) {
    if (f.type == FieldType::index) {
      const auto& ia = a.raw(f.name).indices;
      const auto& ib = b.raw(f.name).indices;
      for (Index k = 0; k < ia.size(); ++k) ASSERT_EQ(ia.host(k), ib.host(k)) << f.name << "[" << k << "]";
      continue;
    }
    if (f.type != FieldType::real) continue;
    const auto& ra = a.raw(f.name).reals;
    const auto& rb = b.raw(f.name).reals;
    double scale = 0, diff = 0;
    for (Index k = 0; k < ra.size(); ++k) {
      scale = std::max(scale, std::abs(double(ra.host(k))));
      diff = std::max(diff, std::abs(double(ra.host(k)) - double(rb.host(k))));
    }
    EXPECT_LE(diff, 1e-9 * scale + 1e-300) << f.name << ": max diff " << diff << " of " << scale;
  }
}

/// A block of two strata on a fixed base, crushed by a rigid plate from above, with membrane
/// ghosts on one side and an ambient pressure: tools, kinds, fixed components, several
/// materials, damage and detachment all run. The weak upper stratum yields and detaches within
/// the steps compared.
template <int D>
ParticleSet<D> crushed_block(double plate_gap = 0.015) {
  const double d = 0.01;
  Vec<D> lo = Vec<D>::Zero(), hi = Vec<D>::Constant(Real(0.1));
  Vec<D> plo = lo, phi = hi, glo = lo, ghi = hi;
  plo[1] = Real(0.1 + plate_gap);
  phi[1] = Real(0.1 + plate_gap + 0.02);
  glo[0] = Real(0.1);
  ghi[0] = Real(0.12);
  auto ps = generate_bodies<D>({{shapes::Box<D>{lo, hi}, Real(2000), 0, "block"},
                                {shapes::Box<D>{plo, phi}, Real(2000), 1, "plate"},
                                {shapes::Box<D>{glo, ghi}, Real(2000), 2, "ghosts"}},
                               Real(d));
  auto kin = ps.template add<Index>(solid::field::kinematic);
  auto mat = ps.template add<Index>(solid::field::material);
  auto fixed = ps.template add<Index>(solid::field::fixed);
  auto tc = ps.template add<Mat<D>>(solid::field::collision_stress);
  auto body = ps.template get<Index>(geosph::field::body);
  auto X = ps.template get<Vec<D>>(geosph::field::ref_position);
  auto v = ps.template get<Vec<D>>(geosph::field::velocity);
  for (Index i = 0; i < ps.size(); ++i) {
    kin[i] = body[i] == 1 ? ParticleKind::tool : body[i] == 2 ? ParticleKind::membrane : ParticleKind::deformable;
    mat[i] = X[i][1] > Real(0.05) ? 1 : 0;
    if (body[i] == 0 && X[i][1] < Real(0.02)) fixed[i] = (1 << D) - 1;
    if (body[i] == 1) v[i][1] = Real(-2.0);
    if (body[i] == 2) tc[i] = Real(-5e4) * Mat<D>::Identity();
  }
  return ps;
}

/// The crushed block's strata: a strong lower one and a weak upper one (c = 2 kPa) that damages at
/// eps_limit = 1e-3, both under the ambient pressure 50 kPa.
std::vector<Material<MohrCoulomb>> crushed_materials() {
  const auto el = Elastic::from_E_nu(Real(1e7), Real(0.3));
  return {{MohrCoulomb::make(el, Real(1e6), Real(0.5), Real(0)), 0, Real(5e4)},
          {MohrCoulomb::make(el, Real(2e3), Real(0.5), Real(0)), Real(1e-3), Real(5e4)}};
}

template <int D, class Model>
void compare_solids(const ParticleSet<D>& ps, const std::vector<Material<Model>>& mats, int steps,
                    Index expect_detached_at_least, bool debris_rules = false) {
  if (!exec::cuda_available()) GTEST_SKIP() << "no CUDA device";
  SolidParams p{Real(0.01)};
  p.contact_yield = debris_rules;
  p.detachment_keeps_stress = debris_rules;
  p.detach_fragments = debris_rules;
  auto cpu = make_tl_solid<D, exec::Serial, Model>(ps, mats, p);
  auto gpu = make_tl_solid<D, exec::Cuda, Model>(ps, mats, p);
  const Real dt = cpu->stable_dt(Real(0.3));
  EXPECT_EQ(dt, gpu->stable_dt(Real(0.3)));
  for (int k = 0; k < steps; ++k) {
    cpu->step(dt);
    gpu->step(dt);
  }
  const auto a = cpu->host_copy(), b = gpu->host_copy();
  Index detached = 0;
  const auto dmg = a.template get<Real>(solid::field::damage);
  for (Index i = 0; i < a.size(); ++i) detached += dmg[i] >= 1;
  EXPECT_GE(detached, expect_detached_at_least) << "the scene should detach particles within the steps compared";
  expect_same_fields<D>(a, b);
}

/// The crushed block with what a case can add (docs/case-file.md): contact friction 0.3 with the
/// plate-block pair frictionless and the block's debris at 0.5, a surface load on the block's
/// left face (40 kPa), Monaghan viscosity (alpha 0.5, beta 1), a region probe over the upper half.
/// Every field and every reduction the probes read must agree with the host's.
template <int D>
void compare_scene_features() {
  if (!exec::cuda_available()) GTEST_SKIP() << "no CUDA device";
  // The plate's lowest row 7 mm above the block's top row: in contact from the first steps (the
  // touch distance is 1.5 d), so the pair coefficients act within the steps compared.
  auto ps = crushed_block<D>(0.002);
  auto load = ps.template add<Index>(solid::field::surface_load);
  auto regions = ps.template add<Index>(solid::field::probe_regions);
  const auto X = ps.template get<Vec<D>>(geosph::field::ref_position);
  const auto body = ps.template get<Index>(geosph::field::body);
  for (Index i = 0; i < ps.size(); ++i) {
    load[i] = body[i] == 0 && X[i][0] < Real(0.02) ? 0 : -1;
    regions[i] = body[i] == 0 && X[i][1] > Real(0.05) ? 1 : 0;
  }
  SolidParams p{Real(0.01)};
  p.contact_friction = Real(0.3);
  p.contact_friction_pairs = {{0, 1, Real(0)}, {0, 0, Real(0.5)}};
  p.viscosity_alpha = Real(0.5);
  p.viscosity_beta = Real(1);
  const auto mats = crushed_materials();
  auto cpu = make_tl_solid<D, exec::Serial, MohrCoulomb>(ps, mats, p);
  auto gpu = make_tl_solid<D, exec::Cuda, MohrCoulomb>(ps, mats, p);
  cpu->set_surface_pressure(0, Real(4e4));
  gpu->set_surface_pressure(0, Real(4e4));
  const Real dt = cpu->stable_dt(Real(0.3));
  EXPECT_EQ(dt, gpu->stable_dt(Real(0.3)));
  for (int k = 0; k < 60; ++k) {
    cpu->step(dt);
    gpu->step(dt);
  }
  const auto a = cpu->host_copy();
  expect_same_fields<D>(a, gpu->host_copy());
  // The features ran: the plate is in contact (a collision stress on its particles), particles
  // detached (the debris pair), the load pushed.
  double plate_tc = 0;
  Index detached = 0;
  const auto tc = a.template get<Mat<D>>(solid::field::collision_stress);
  const auto dmg = a.template get<Real>(solid::field::damage);
  const auto b = a.template get<Index>(geosph::field::body);
  for (Index i = 0; i < a.size(); ++i) {
    if (b[i] == 1) plate_tc = std::max(plate_tc, double(tc[i].norm()));
    detached += dmg[i] >= 1;
  }
  EXPECT_GT(plate_tc, 0.0) << "the plate should be in contact within the steps compared";
  EXPECT_GT(std::abs(double(cpu->surface_load_force(0)[0])), 0.0);
  // Reductions: each group of values against the group's largest magnitude (a component that is
  // zero by symmetry, as z in the 3D scene, is a cancellation residue whose digits differ
  // between a serial sum and a tree reduction), 1e-9 as the fields.
  auto same = [](const std::vector<double>& x, const std::vector<double>& y, const char* what) {
    ASSERT_EQ(x.size(), y.size()) << what;
    double scale = 0;
    for (double v : x) scale = std::max(scale, std::abs(v));
    for (std::size_t k = 0; k < x.size(); ++k) EXPECT_NEAR(x[k], y[k], 1e-9 * scale + 1e-300) << what << "[" << k << "]";
  };
  auto vec = [](const Vec<D>& v) {
    std::vector<double> o;
    for (int c = 0; c < D; ++c) o.push_back(double(v[c]));
    return o;
  };
  const auto ma = cpu->region_mean(0), mb = gpu->region_mean(0);
  ASSERT_EQ(ma.size(), mb.size());
  auto part = [](const std::vector<double>& m, std::size_t from, std::size_t n) {
    return std::vector<double>(m.begin() + std::ptrdiff_t(from), m.begin() + std::ptrdiff_t(from + n));
  };
  same(part(ma, 0, D), part(mb, 0, D), "region mean u");
  same(part(ma, D, D), part(mb, D, D), "region mean sigma");
  same(part(ma, 2 * D, 1), part(mb, 2 * D, 1), "region mean eps_p");
  same(part(ma, 2 * D + 1, D), part(mb, 2 * D + 1, D), "region mean v");
  EXPECT_EQ(ma.back(), mb.back());  // particle count
  same({cpu->region_field_mean(0, solid::field::plastic_strain)}, {gpu->region_field_mean(0, solid::field::plastic_strain)},
       "region_field_mean");
  same({cpu->field_max(solid::field::damage)}, {gpu->field_max(solid::field::damage)}, "field_max");
  same({cpu->displacement_max()}, {gpu->displacement_max()}, "displacement_max");
  same({cpu->strain_energy()}, {gpu->strain_energy()}, "strain_energy");
  same(vec(cpu->momentum()), vec(gpu->momentum()), "momentum");
  same(vec(cpu->body_force(1)), vec(gpu->body_force(1)), "plate force");
  same(vec(cpu->surface_load_force(0)), vec(gpu->surface_load_force(0)), "load resultant");
  std::printf("scene features: plate |tau_c| max %.3g Pa, %d detached\n", plate_tc, int(detached));
}

template <int D, class Model>
void compare(const Model& model) {
  if (!exec::cuda_available()) GTEST_SKIP() << "no CUDA device";
  const auto ps = moving_block<D>(D);
  SolidParams p{Real(0.01)};
  p.eps_limit = Real(0.05);
  auto cpu = make_tl_solid<D, exec::Serial>(ps, model, p);
  auto gpu = make_tl_solid<D, exec::Cuda>(ps, model, p);
  const Real dt = cpu->stable_dt(Real(0.3));
  EXPECT_EQ(dt, gpu->stable_dt(Real(0.3)));
  for (int k = 0; k < 100; ++k) {
    cpu->step(dt);
    gpu->step(dt);
  }
  expect_same_fields<D>(cpu->host_copy(), gpu->host_copy());
}
}  // namespace

TEST(TLSolidGpu, ElasticMatchesHost2D) { compare<2>(ElasticOnly{Elastic::from_E_nu(Real(1e7), Real(0.3))}); }
TEST(TLSolidGpu, ElasticMatchesHost3D) { compare<3>(ElasticOnly{Elastic::from_E_nu(Real(1e7), Real(0.3))}); }
// Elastic stresses stay far from the Mohr-Coulomb surface here (c = 1 MPa), so no return-mode
// switch can amplify round-off differences; the return-mapping code paths are still compiled
// and run for the device.
TEST(TLSolidGpu, MohrCoulombMatchesHost3D) {
  compare<3>(MohrCoulomb::make(Elastic::from_E_nu(Real(1e7), Real(0.3)), Real(1e6), Real(0.5), Real(0.1)));
}

// Tools, ghosts, fixed supports, two strata, ambient pressure, damage and detachment on the GPU
// against the host. Both strata are Mohr-Coulomb; the upper one is weak (c = 2 kPa) and damages
// at eps_limit = 1e-3 under the plate. The fields must agree as above and every index field
// (kinds, materials, corrected flags) exactly: a damage state that flipped between the two would
// show as a mismatch of `corrected`.
TEST(TLSolidGpu, CrushedStrataWithToolsGhostsAndDamageMatchHost2D) {
  compare_solids<2, MohrCoulomb>(crushed_block<2>(), crushed_materials(), 300, 1);
}
TEST(TLSolidGpu, CrushedStrataWithToolsGhostsAndDamageMatchHost3D) {
  compare_solids<3, MohrCoulomb>(crushed_block<3>(), crushed_materials(), 150, 1);
}
// The same scenes with the triaxial's debris rules (docs/solid.md "Contact of detached
// material", "Fragments"): contact yield (the Mohr–Coulomb return on the collision strain, a
// lambda inside the device pass), the contact state taken at detachment (B_c and, in 2D, B_c,zz
// from B_e) and the detachment of fragments (a count over the T row, read by the damage pass).
TEST(TLSolidGpu, CrushedStrataWithDebrisRulesMatchHost2D) {
  compare_solids<2, MohrCoulomb>(crushed_block<2>(), crushed_materials(), 300, 1, true);
}
TEST(TLSolidGpu, CrushedStrataWithDebrisRulesMatchHost3D) {
  compare_solids<3, MohrCoulomb>(crushed_block<3>(), crushed_materials(), 150, 1, true);
}

TEST(TLSolidGpu, SceneFeaturesMatchHost2D) { compare_scene_features<2>(); }
TEST(TLSolidGpu, SceneFeaturesMatchHost3D) { compare_scene_features<3>(); }
