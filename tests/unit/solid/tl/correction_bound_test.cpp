// The bound on the TL correction (solid/tl/detail/passes.hpp, correction_is_bounded): L = M_T^-1 is used
// only while |L|_F <= 4 sqrt(D). A lattice corner must keep its correction (a 3D cube corner has
// |L|_F = 3.0 sqrt(3), the largest of a lattice), and a particle whose T set the damage has
// thinned to two distant joined neighbours (M_T well conditioned but small) must not: its F from
// two pairs is not a deformation gradient, and its stress times the large L once threw its last
// joined neighbour out at 48 m/s (2D triaxial, docs/solid.md).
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

}  // namespace

// Every particle of a stretched cube, corners and edges included, keeps its correction, so its
// F is the exact homogeneous stretch (the corrected gradient of a linear field is exact: 1e-12)
// and its stress the Hencky stress of it.
TEST(TLCorrectionBound, LatticeCornersKeepTheirCorrection3D) {
  const auto ps = geosph_test::stretched_block<3>(6, d, stretch);
  auto s = make_tl_solid<3, exec::Serial>(ps, ElasticOnly{el}, SolidParams{Real(d)});
  EXPECT_EQ(s->uncorrected_count(), 0);
  const auto h = s->host_copy();
  auto F = h.template get<Mat<3>>(solid::field::deformation_gradient);
  auto corr = h.template get<Index>(solid::field::corrected);
  for (Index i = 0; i < h.size(); ++i) {
    EXPECT_EQ(corr[i], 1) << i;
    EXPECT_LT((F[i] - Real(stretch) * Mat<3>::Identity()).norm(), 1e-12) << i;
  }
}

// A particle left joined to two diagonal neighbours (the rest of its block detached: eps_p above
// eps_limit) has M_T = 0.16 I (condition 2, accepted by the condition test alone) and
// |L|_F = 6.1 sqrt(2): it must fall back (corrected = 0) and carry no stress. Before the bound it
// was corrected and carried the stress of F from those two pairs.
TEST(TLCorrectionBound, ParticleWithTwoDistantJoinedNeighboursCarriesNoStress2D) {
  auto ps = geosph_test::stretched_block<2>(5, d, stretch);
  auto X = ps.template get<Vec<2>>(geosph::field::ref_position);
  auto e = ps.template add<Real>(solid::field::plastic_strain);
  const Vec<2> c = Vec<2>::Constant(Real(2.5 * d));  // the centre particle of the 5 x 5 lattice
  Index centre = -1;
  for (Index i = 0; i < ps.size(); ++i) {
    const Vec<2> r = (X[i] - c) / Real(d);
    const bool kept = r.norm() < 0.1 || (std::abs(r[1] - 1) < 0.1 && std::abs(std::abs(r[0]) - 1) < 0.1);
    e[i] = kept ? Real(0) : Real(1);
    if (r.norm() < 0.1) centre = i;
  }
  ASSERT_GE(centre, 0);
  SolidParams p{Real(d)};
  p.eps_limit = Real(0.1);
  auto s = make_tl_solid<2, exec::Serial>(ps, MohrCoulomb::make(el, Real(1e6), Real(0.5), Real(0)), p);
  s->compute_acceleration(Real(1e-7));  // the second stress pass sees the damage of the first
  const auto h = s->host_copy();
  auto dmg = h.template get<Real>(solid::field::damage);
  auto corr = h.template get<Index>(solid::field::corrected);
  auto tau = h.template get<Mat<2>>(solid::field::kirchhoff_stress);
  ASSERT_LT(dmg[centre], 1.0);
  EXPECT_EQ(corr[centre], 0);
  EXPECT_EQ(tau[centre].norm(), 0.0);
}
