// Contact through the collision stress (V4) and the small-system extremes: two elastic blocks
// collide and separate with momentum conserved and no tension; a fully damaged body pushes but
// never pulls; a single particle and a pair run without NaN.
#include <gtest/gtest.h>

#include <cmath>

#include <Eigen/Eigenvalues>

#include "geosph/core/particles/generate.hpp"
#include "geosph/solid/constitutive/constitutive.hpp"
#include "geosph/solid/tl/tl_solid.hpp"

using namespace geosph;
using namespace geosph::solid;

namespace {
const Elastic rubberish = Elastic::from_E_nu(Real(1e7), Real(0.3));

template <int D>
shapes::Box<D> box(double x0, double x1, double side) {
  Vec<D> lo = Vec<D>::Zero(), hi = Vec<D>::Constant(Real(side));
  lo[0] = Real(x0);
  hi[0] = Real(x1);
  return {lo, hi};
}

template <int D>
struct Sums {
  Eigen::Matrix<double, D, 1> momentum = Eigen::Matrix<double, D, 1>::Zero();
  double scale = 0, mean_v0 = 0, mean_v1 = 0, max_tension = 0;
};

template <int D>
Sums<D> sums(SolidStepper<D>& s) {
  auto& ps = s.particles();
  auto m = ps.template get<Real>(geosph::field::mass);
  auto v = ps.template get<Vec<D>>(geosph::field::velocity);
  auto body = ps.template get<Index>(geosph::field::body);
  auto tc = ps.template get<Mat<D>>(solid::field::collision_stress);
  Sums<D> out;
  double m0 = 0, m1 = 0;
  for (Index i = 0; i < ps.size(); ++i) {
    out.momentum += (m[i] * v[i]).template cast<double>();
    out.scale += m[i] * v[i].norm();
    (body[i] == 0 ? out.mean_v0 : out.mean_v1) += m[i] * v[i][0];
    (body[i] == 0 ? m0 : m1) += m[i];
    Eigen::SelfAdjointEigenSolver<Mat<D>> es(tc[i]);
    out.max_tension = std::max(out.max_tension, double(es.eigenvalues().maxCoeff()));
  }
  out.mean_v0 /= m0;
  out.mean_v1 /= m1;
  return out;
}

/// Two blocks 3 d apart (centre to centre across the gap, d = 0.01 m), moving towards each other
/// at v0 each.
template <int D>
ParticleSet<D> two_closing_blocks(double d, double v0) {
  auto ps = generate_bodies<D>({{box<D>(0.0, 0.1, 0.06), Real(1000), 0, "left"},
                                {box<D>(0.12, 0.22, 0.06), Real(1000), 1, "right"}},
                               Real(d));
  auto v = ps.template get<Vec<D>>(geosph::field::velocity);
  auto body = ps.template get<Index>(geosph::field::body);
  for (Index i = 0; i < ps.size(); ++i) v[i][0] = Real(body[i] == 0 ? v0 : -v0);
  return ps;
}

template <int D>
void check_two_blocks_collide_and_separate() {
  const double d = 0.01, v0 = 2.0;
  auto ps = two_closing_blocks<D>(d, v0);
  SolidParams p{Real(d)};
  auto s = make_tl_solid<D, exec::OpenMP>(ps, ElasticOnly{rubberish}, p);
  ASSERT_TRUE(s->has_contact());
  const Real dt = s->stable_dt(Real(0.3));
  const auto start = sums<D>(*s);
  double max_tension = 0, max_drift = 0;
  // The blocks meet after ~(0.01 m / 4 m/s); the elastic collision lasts ~2 L / c. Run well past.
  for (int k = 0; k < 1500; ++k) {
    s->step(dt);
    const auto now = sums<D>(*s);
    max_tension = std::max(max_tension, now.max_tension);
    max_drift = std::max(max_drift, (now.momentum - start.momentum).norm());
  }
  const auto end = sums<D>(*s);
  // Momentum: pair forces equal and opposite, so only round-off (1e-12 of sum m|v|).
  EXPECT_LT(max_drift, 1e-12 * start.scale);
  // The collision stress never pulls.
  EXPECT_LE(max_tension, 1e-12 * double(rubberish.E()));
  // The blocks bounced: each moves away from the other, so they separated and did not stick.
  EXPECT_LT(end.mean_v0, -0.3 * v0) << "left block still moving right: stuck or passed through";
  EXPECT_GT(end.mean_v1, 0.3 * v0);
  EXPECT_GT(s->ul_builds(), 1);
}

template <int D>
void check_fully_damaged_block_pushes_never_pulls() {
  // A block whose every particle is detached (eps_p >= eps_limit) and that is stretched apart:
  // with no internal stress and compression-only contact, nothing pulls it back together.
  auto ps = generate_bodies<D>({{box<D>(0.0, 0.08, 0.08), Real(2000), 0, "rubble"}}, Real(0.01));
  auto e = ps.template add<Real>(solid::field::plastic_strain);
  auto v = ps.template get<Vec<D>>(geosph::field::velocity);
  auto X = ps.template get<Vec<D>>(geosph::field::ref_position);
  for (Index i = 0; i < ps.size(); ++i) {
    e[i] = Real(1);  // >= eps_limit
    v[i] = Real(0.5) * (X[i] - Vec<D>::Constant(Real(0.04)));  // radial expansion
  }
  SolidParams p{Real(0.01)};
  p.eps_limit = Real(0.1);
  auto s = make_tl_solid<D, exec::Serial>(ps, MohrCoulomb::make(rubberish, Real(1e4), Real(0.5), Real(0)), p);
  const Real dt = s->stable_dt(Real(0.3));
  const auto before = s->host_copy();
  for (int k = 0; k < 200; ++k) s->step(dt);
  const auto after = s->host_copy();
  auto v0 = before.template get<Vec<D>>(geosph::field::velocity);
  auto v1 = after.template get<Vec<D>>(geosph::field::velocity);
  auto dmg = after.template get<Real>(solid::field::damage);
  for (Index i = 0; i < after.size(); ++i) {
    ASSERT_EQ(dmg[i], 1.0);
    // Expanding rubble feels no force: velocities unchanged to round-off.
    ASSERT_LT((v1[i] - v0[i]).norm(), 1e-12) << i;
  }
}

/// A block of debris: every particle detached from the first stress pass on (eps_p >= eps_limit),
/// Mohr–Coulomb with the ambient pressure pa. `sigma0`: its initial (hydrostatic) stress.
template <int D>
std::unique_ptr<SolidStepper<D>> debris_block(Real pa, Real sigma0, bool keeps_stress) {
  auto ps = generate_bodies<D>({{box<D>(0.0, 0.08, 0.08), Real(2000), 0, "rubble"}}, Real(0.01));
  auto e = ps.template add<Real>(solid::field::plastic_strain);
  auto Be = ps.template add<Mat<D>>(solid::field::elastic_left_cauchy_green);
  const Vec3 eps = hencky_principal_strain<Real>(Vec3::Constant(sigma0), rubberish);
  for (Index i = 0; i < ps.size(); ++i) {
    e[i] = Real(1);  // >= eps_limit
    Be[i] = std::exp(2 * eps[0]) * Mat<D>::Identity();
  }
  if constexpr (D == 2) {
    auto bzz = ps.template add<Real>(solid::field::elastic_left_cauchy_green_zz);
    for (Index i = 0; i < ps.size(); ++i) bzz[i] = std::exp(2 * eps[2]);
  }
  SolidParams p{Real(0.01)};
  p.detachment_keeps_stress = keeps_stress;
  const std::vector<Material<MohrCoulomb>> mats{
      {MohrCoulomb::make(rubberish, Real(1e4), Real(0.5), Real(0)), Real(0.1), pa}};
  return make_tl_solid<D, exec::Serial>(ps, mats, p);
}

// Detached particles carry their contact stress relative to the ambient pressure (tl/detail/passes.hpp,
// internal_force), so debris at zero contact stress feels what a uniform pressure pa on its
// boundary does to a body. Reference (divergence theorem): sum_i F_i . (x_i - c) =
// -oint pa n . (x - c) dA = -D pa V. The pair sum gives it exactly wherever Lc_i is the inverse
// of the moment matrix over the same pairs (true for every particle of a lattice block: the
// moment matrix of a radial kernel is symmetric, and no correction here reaches the 3 sqrt(D)
// cap), so the tolerance is round-off, 1e-9. The forces also cancel in sum (equal and opposite
// pairs). With pa = 0 (the seed's contact) the same block feels nothing.
template <int D>
void check_debris_feels_the_ambient_pressure() {
  const Real pa = Real(1e5);
  for (const Real p : {pa, Real(0)}) {
    auto s = debris_block<D>(p, 0, false);
    ASSERT_TRUE(s->has_contact());
    s->compute_acceleration(s->stable_dt(Real(0.3)));
    const auto h = s->host_copy();
    auto a = h.template get<Vec<D>>(solid::field::acceleration);
    auto m = h.template get<Real>(geosph::field::mass);
    auto x = h.template get<Vec<D>>(geosph::field::position);
    auto V0 = h.template get<Real>(geosph::field::ref_volume);
    auto dmg = h.template get<Real>(solid::field::damage);
    Vec<D> c = Vec<D>::Zero();
    double V = 0;
    for (Index i = 0; i < h.size(); ++i) c += x[i] / Real(h.size());
    double virial = 0, scale = 0;
    Vec<D> total = Vec<D>::Zero();
    for (Index i = 0; i < h.size(); ++i) {
      ASSERT_EQ(dmg[i], 1.0);
      const Vec<D> f = m[i] * a[i];
      virial += double(f.dot(x[i] - c));
      total += f;
      scale += double(f.norm());
      V += double(V0[i]);
    }
    if (p > 0) {
      EXPECT_NEAR(virial, -D * double(pa) * V, 1e-9 * D * double(pa) * V);
      EXPECT_LT(double(total.norm()), 1e-12 * scale);
    } else {
      EXPECT_EQ(scale, 0.0) << "debris at zero contact stress and no ambient pressure feels a force";
    }
  }
}

// Detachment keeps the compression (SolidParams::detachment_keeps_stress): debris that detaches
// at sigma = -pa I takes it as its contact stress, which relative to the ambient pressure is
// zero, so the block stays exactly at rest (its forces are zero to round-off of the Hencky
// round trip, 1e-9 of E per particle). With the seed's contact reset instead, the contact starts
// at zero and the block is pressed together (the previous test's -D pa V).
template <int D>
void check_debris_at_the_ambient_pressure_rests() {
  const Real pa = Real(1e5);
  auto s = debris_block<D>(pa, -pa, true);
  const Real dt = s->stable_dt(Real(0.3));
  for (int k = 0; k < 50; ++k) s->step(dt);
  const auto h = s->host_copy();
  auto v = h.template get<Vec<D>>(geosph::field::velocity);
  auto tc = h.template get<Mat<D>>(solid::field::collision_stress);
  auto dmg = h.template get<Real>(solid::field::damage);
  // The particle speed behind a pressure wave of amplitude pa, pa / (rho c_p): what an
  // unbalanced pa at the surface gives (the contrast case below measures 0.98-1.05 of it).
  const double c_p = std::sqrt(double(rubberish.K + Real(4) / Real(3) * rubberish.G) / 2000.0);
  const double v_ref = double(pa) / (2000.0 * c_p);
  double vmax = 0;
  for (Index i = 0; i < h.size(); ++i) {
    ASSERT_EQ(dmg[i], 1.0);
    vmax = std::max(vmax, double(v[i].norm()));
    EXPECT_LT(double((tc[i] + pa * Mat<D>::Identity()).norm()), 1e-9 * double(rubberish.E())) << i;
  }
  ::testing::Test::RecordProperty("vmax_over_vref", std::to_string(vmax / v_ref));
  EXPECT_LT(vmax, 1e-9 * v_ref);
  auto s_reset = debris_block<D>(pa, -pa, false);
  for (int k = 0; k < 50; ++k) s_reset->step(dt);
  const auto hr = s_reset->host_copy();
  auto vr = hr.template get<Vec<D>>(geosph::field::velocity);
  double vmax_reset = 0;
  for (Index i = 0; i < hr.size(); ++i) vmax_reset = std::max(vmax_reset, double(vr[i].norm()));
  ::testing::Test::RecordProperty("reset_vmax_over_vref", std::to_string(vmax_reset / v_ref));
  EXPECT_GT(vmax_reset, 0.5 * v_ref) << "the contrast case does not move: the test checks nothing";
}

template <int D>
void check_tiny_systems_stay_finite(int n) {
  // One particle or two in contact range: the correction falls back to L = I, nothing is NaN.
  auto ps = generate_bodies<D>({{box<D>(0.0, 0.01 * n, 0.01), Real(1000), 0, "tiny"}}, Real(0.01));
  ASSERT_EQ(ps.size(), n);
  auto v = ps.template get<Vec<D>>(geosph::field::velocity);
  v[0][0] = Real(1);
  SolidParams p{Real(0.01)};
  p.eps_limit = Real(1e-3);
  auto s = make_tl_solid<D, exec::Serial>(ps, MohrCoulomb::make(rubberish, Real(1e3), Real(0.5), Real(0)), p);
  const Real dt = s->stable_dt(Real(0.3));
  for (int k = 0; k < 100; ++k) s->step(dt);
  const auto h = s->host_copy();
  for (const auto& f : h.fields()) {
    if (f.type != FieldType::real) continue;
    const auto& a = h.raw(f.name).reals;
    for (Index k = 0; k < a.size(); ++k) ASSERT_TRUE(std::isfinite(a.host(k))) << f.name;
  }
  EXPECT_EQ(s->uncorrected_count(), n);
}
}  // namespace

/// The U list holds the contact candidates alone (tl/detail/passes.hpp ContactCandidate), not
/// every pair in reach: the contact passes then sum the same pairs in the same order, so the state
/// is the same to the last bit (SolidParams::contact_list_all_pairs gives the list of every pair).
/// Two elastic blocks colliding (the list rebuilt as they move: the same steps in both), then
/// particles fully damaged by hand inside one block, whose own-body pairs become contact pairs:
/// the list must take them in (checked to fail when the detachment does not force the rebuild:
/// their contact forces are missing), then 40 steps more, in which a second group detaches: the
/// list refiltered for them (VerletList::refilter, the rows near them walked again), not rebuilt.
template <int D>
void check_candidate_list_changes_nothing() {
  const double d = 0.01;
  const auto ps = two_closing_blocks<D>(d, 2.0);
  auto run = [&](bool all_pairs) {
    SolidParams p{Real(d)};
    p.contact_list_all_pairs = all_pairs;
    auto s = make_tl_solid<D, exec::Serial>(ps, ElasticOnly{rubberish}, p);
    const Real dt = s->stable_dt(Real(0.3));
    for (int k = 0; k < 300; ++k) s->step(dt);
    auto damage = s->particles().template get<Real>(solid::field::damage);
    for (Index i = 5; i < s->particles().size(); i += 23) damage[i] = 1;
    s->compute_acceleration(dt);
    const auto builds = s->ul_builds();
    for (int k = 0; k < 40; ++k) {
      if (k == 20)
        for (Index i = 9; i < s->particles().size(); i += 31) s->particles().template get<Real>(solid::field::damage)[i] = 1;
      s->step(dt);
    }
    // (The blocks move: the skin rebuilds the list every ~25 steps here, as often in both runs.)
    if (!all_pairs) EXPECT_EQ(s->ul_refilters(), 2) << "builds " << builds << " then " << s->ul_builds();
    std::vector<double> out;
    auto& q = s->particles();
    for (const char* f : {geosph::field::position, solid::field::acceleration})
      for (const auto& a : std::vector<Vec<D>>(q.template get<Vec<D>>(f).data(), q.template get<Vec<D>>(f).data() + q.size()))
        for (int k = 0; k < D; ++k) out.push_back(double(a[k]));
    for (const char* f : {solid::field::collision_stress, solid::field::contact_correction})
      for (Index i = 0; i < q.size(); ++i) {
        const Mat<D> m = q.template get<Mat<D>>(f)[i];
        for (int k = 0; k < D * D; ++k) out.push_back(double(m(k)));
      }
    return out;
  };
  const auto all = run(true), candidates = run(false);
  ASSERT_EQ(all.size(), candidates.size());
  std::size_t differ = 0;
  for (std::size_t k = 0; k < all.size(); ++k) differ += all[k] != candidates[k];
  EXPECT_EQ(differ, 0u) << "of " << all.size() << " values";
}

/// The contact correction Lc is computed only for a particle with a contact pair (it is read only
/// through those pairs; tl/detail/passes.hpp contact_update): two blocks in contact, the particles
/// of the left block farther than 0.05 m from the right one (five spacings, past the kernel's reach
/// and the skin) have Lc = I exactly, and those at the face have the mixed correction, not I.
/// (Before the change the inside carried its pushed-forward T correction, which differs from I in
/// the last digits on a lattice and by the strain in a deformed block: the first check then fails.)
template <int D>
void check_correction_is_identity_without_contact_pairs() {
  const double d = 0.01;
  auto s = make_tl_solid<D, exec::Serial>(two_closing_blocks<D>(d, 2.0), ElasticOnly{rubberish}, SolidParams{Real(d)});
  const Real dt = s->stable_dt(Real(0.3));
  auto& q = s->particles();
  const auto x = q.template get<Vec<D>>(geosph::field::position);
  const auto body = q.template get<Index>(geosph::field::body);
  const auto Lc = q.template get<Mat<D>>(solid::field::contact_correction);
  const auto tau_c = q.template get<Mat<D>>(solid::field::collision_stress);
  Index touching = 0;
  for (int k = 0; k < 400 && touching == 0; ++k) {
    s->step(dt);
    for (Index i = 0; i < q.size(); ++i) touching += tau_c[i].norm() > 0;
  }
  ASSERT_GT(touching, 0) << "the blocks never touched";
  Real face = Real(INFINITY);  // the right block's leftmost particle
  for (Index i = 0; i < q.size(); ++i)
    if (body[i] == 1) face = std::min(face, x[i][0]);
  Index inside = 0, at_face = 0, mixed = 0;
  for (Index i = 0; i < q.size(); ++i) {
    if (body[i] != 0) continue;
    const Real gap = face - x[i][0];
    if (gap > Real(0.05)) {
      ++inside;
      ASSERT_EQ(Lc[i], Mat<D>::Identity()) << "particle " << i << " at " << gap << " m from the other block";
    } else if (gap < Real(0.5 * d) + Real(d)) {
      ++at_face;
      mixed += (Lc[i] - Mat<D>::Identity()).norm() > 1e-3;
    }
  }
  EXPECT_GT(inside, 0);
  EXPECT_GT(at_face, 0);
  EXPECT_EQ(mixed, at_face) << "face particles with Lc = I";
}

TEST(Contact, CorrectionIsIdentityWithoutContactPairs2D) { check_correction_is_identity_without_contact_pairs<2>(); }
TEST(Contact, CorrectionIsIdentityWithoutContactPairs3D) { check_correction_is_identity_without_contact_pairs<3>(); }
TEST(Contact, CandidateListChangesNothing2D) { check_candidate_list_changes_nothing<2>(); }
TEST(Contact, CandidateListChangesNothing3D) { check_candidate_list_changes_nothing<3>(); }
TEST(Contact, TwoBlocksCollideAndSeparate2D) { check_two_blocks_collide_and_separate<2>(); }
TEST(Contact, TwoBlocksCollideAndSeparate3D) { check_two_blocks_collide_and_separate<3>(); }
TEST(Contact, FullyDamagedBlockNeverPulls2D) { check_fully_damaged_block_pushes_never_pulls<2>(); }
TEST(Contact, FullyDamagedBlockNeverPulls3D) { check_fully_damaged_block_pushes_never_pulls<3>(); }
TEST(Contact, DebrisFeelsTheAmbientPressureOnItsBoundary2D) { check_debris_feels_the_ambient_pressure<2>(); }
TEST(Contact, DebrisFeelsTheAmbientPressureOnItsBoundary3D) { check_debris_feels_the_ambient_pressure<3>(); }
TEST(Contact, DebrisDetachedAtTheAmbientPressureRests2D) { check_debris_at_the_ambient_pressure_rests<2>(); }
TEST(Contact, DebrisDetachedAtTheAmbientPressureRests3D) { check_debris_at_the_ambient_pressure_rests<3>(); }
TEST(Contact, SingleParticleAndPairStayFinite) {
  check_tiny_systems_stay_finite<2>(1);
  check_tiny_systems_stay_finite<2>(2);
  check_tiny_systems_stay_finite<3>(1);
  check_tiny_systems_stay_finite<3>(2);
}
