// Fragments (solid/tl/detail/passes.hpp, is_fragment and update_damage with `detach_fragments`): an
// intact particle left with D or fewer joined T neighbours measures no deformation of a
// continuum (its F is fitted to D vectors or fewer); with the rule on it carries no stress and
// detaches. A lattice, corners included, must be untouched by the rule: a 2D corner has D + 1
// joined neighbours, a 3D corner 7.
#include <gtest/gtest.h>

#include <cmath>

#include "geosph_test/lattice_blocks.hpp"
#include "geosph/solid/constitutive/constitutive.hpp"
#include "geosph/solid/tl/tl_solid.hpp"

using namespace geosph;
using namespace geosph::solid;

namespace {
const Elastic el = Elastic::from_E_nu(Real(1e7), Real(0.3));
constexpr double d = 0.01, stretch = 1.001;

SolidParams params(bool detach_fragments) {
  SolidParams p{Real(d)};
  p.eps_limit = Real(0.1);
  p.detach_fragments = detach_fragments;
  return p;
}

// The centre of a stretched 5 x 5 lattice and its right and upper neighbours stay intact, every
// other particle is detached (eps_p above eps_limit): an L-shaped triple, each joined to the
// other two. Returns the centre's index; `triple` gets the three.
Index cut_out_triple(ParticleSet<2>& ps, std::vector<Index>& triple) {
  auto X = ps.template get<Vec<2>>(geosph::field::ref_position);
  auto e = ps.template add<Real>(solid::field::plastic_strain);
  const Vec<2> c = Vec<2>::Constant(Real(2.5 * d));
  Index centre = -1;
  for (Index i = 0; i < ps.size(); ++i) {
    const Vec<2> r = (X[i] - c) / Real(d);
    const bool kept = r.norm() < 0.1 || (r - Vec<2>(1, 0)).norm() < 0.1 || (r - Vec<2>(0, 1)).norm() < 0.1;
    e[i] = kept ? Real(0) : Real(1);
    if (kept) triple.push_back(i);
    if (r.norm() < 0.1) centre = i;
  }
  return centre;
}
}  // namespace

// Without the rule the triple's centre is corrected (|L|_F = 2.9 sqrt(2), under the 4 sqrt(2)
// bound) and carries the stress of the stretch: this is what the rule changes. With it, the three
// carry no stress and are detached after the pass that sees their neighbours' damage.
TEST(TLFragments, TripleCutOutOfTheBodyDetaches2D) {
  for (const bool rule : {false, true}) {
    auto ps = geosph_test::stretched_block<2>(5, d, stretch);
    std::vector<Index> triple;
    const Index centre = cut_out_triple(ps, triple);
    ASSERT_GE(centre, 0);
    ASSERT_EQ(triple.size(), 3u);
    auto s = make_tl_solid<2, exec::Serial>(ps, MohrCoulomb::make(el, Real(1e6), Real(0.5), Real(0)), params(rule));
    s->compute_acceleration(Real(1e-7));  // the second stress pass sees the damage of the first
    const auto h = s->host_copy();
    auto dmg = h.template get<Real>(solid::field::damage);
    auto corr = h.template get<Index>(solid::field::corrected);
    auto tau = h.template get<Mat<2>>(solid::field::kirchhoff_stress);
    if (!rule) {
      EXPECT_EQ(corr[centre], 1);
      EXPECT_GT(tau[centre].norm(), 0.0);
      for (Index i : triple) EXPECT_LT(dmg[i], 1.0) << i;
    } else {
      for (Index i : triple) {
        EXPECT_EQ(dmg[i], 1.0) << i;
        EXPECT_EQ(tau[i].norm(), 0.0) << i;
      }
    }
  }
}

// A detached fragment stays detached: its eps_p (0) is below eps_limit, and D = eps_p / eps_limit
// alone would make it intact again at the next pass.
TEST(TLFragments, DetachmentOfAFragmentIsForGood2D) {
  auto ps = geosph_test::stretched_block<2>(5, d, stretch);
  std::vector<Index> triple;
  cut_out_triple(ps, triple);
  auto s = make_tl_solid<2, exec::Serial>(ps, MohrCoulomb::make(el, Real(1e6), Real(0.5), Real(0)), params(true));
  for (int k = 0; k < 2; ++k) s->compute_acceleration(Real(1e-7));  // detached in the first, kept in the second
  const auto h = s->host_copy();
  auto dmg = h.template get<Real>(solid::field::damage);
  for (Index i : triple) EXPECT_EQ(dmg[i], 1.0) << i;
}

// With the rule on, an intact stretched block (2D square, 3D cube) loses nothing: every particle,
// corners included, stays intact and corrected, with F the exact stretch (the corrected gradient
// of a linear field is exact to round-off, 1e-12).
template <int D>
void lattice_untouched() {
  const auto ps = geosph_test::stretched_block<D>(5, d, stretch);
  auto s = make_tl_solid<D, exec::Serial>(ps, MohrCoulomb::make(el, Real(1e6), Real(0.5), Real(0)), params(true));
  s->compute_acceleration(Real(1e-7));
  const auto h = s->host_copy();
  auto dmg = h.template get<Real>(solid::field::damage);
  auto corr = h.template get<Index>(solid::field::corrected);
  auto F = h.template get<Mat<D>>(solid::field::deformation_gradient);
  for (Index i = 0; i < h.size(); ++i) {
    EXPECT_LT(dmg[i], 1.0) << i;
    EXPECT_EQ(corr[i], 1) << i;
    EXPECT_LT((F[i] - Real(stretch) * Mat<D>::Identity()).norm(), 1e-12) << i;
  }
}
TEST(TLFragments, LatticeWithCornersIsUntouched2D) { lattice_untouched<2>(); }
TEST(TLFragments, LatticeWithCornersIsUntouched3D) { lattice_untouched<3>(); }
