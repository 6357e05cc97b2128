// A scene pays only for what it models (issue 23; docs/speed-accuracy.md "Bytes per particle"):
// the dry elastic block, one body without damage, holds its particle fields, the TL state, the
// kept arrays and the T list, and nothing of contact (no Bc, tau_c, Lc, no U list). The budget is
// counted here field by field from the layouts, independently of the stepper's own report
// (memory_use), and checked against what exec's allocator saw (exec::allocated_bytes): a field
// added to every scene, or contact state allocated without contact, fails the test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <set>
#include <string>

#include "geosph/core/exec/memory.hpp"
#include "geosph/core/particles/generate.hpp"
#include "geosph/solid/constitutive/constitutive.hpp"
#include "geosph/solid/tl/detail/passes.hpp"
#include "geosph/solid/tl/tl_solid.hpp"

using namespace geosph;
using namespace geosph::solid;

namespace {

template <int D>
ParticleSet<D> block(int bodies) {
  const Real d = Real(0.01);
  const Vec<D> lo = Vec<D>::Zero(), hi = Vec<D>::Constant(Real(0.1));
  Vec<D> lo2 = lo, hi2 = hi;  // a second block 1.5 d above the first
  lo2[D - 1] = Real(0.1) + Real(1.5) * d;
  hi2[D - 1] = Real(0.15);
  if (bodies == 1) return generate_bodies<D>({{shapes::Box<D>{lo, hi}, Real(2000), 0, "block"}}, d);
  return generate_bodies<D>({{shapes::Box<D>{lo, hi}, Real(2000), 0, "block"}, {shapes::Box<D>{lo2, hi2}, Real(2000), 1, "second block"}}, d);
}

std::size_t total(const std::vector<exec::MemoryPart>& parts, const std::string& physics = "") {
  std::size_t b = 0;
  for (const auto& p : parts)
    if (physics.empty() || p.physics == physics) b += p.bytes;
  return b;
}

template <int D>
void dry_elastic_block_holds_its_minimum() {
  const ParticleSet<D> host = block<D>(1);
  const Index n = host.size();
  const std::size_t live0 = exec::allocated_bytes(exec::MemorySpace::host).live;
  exec::reset_peak_bytes(exec::MemorySpace::host);
  auto s = make_tl_solid<D, exec::Serial, ElasticOnly>(host, ElasticOnly{Elastic::from_E_nu(Real(1e7), Real(0.3))},
                                                      SolidParams{Real(0.01)});
  const std::size_t made_peak = exec::allocated_bytes(exec::MemorySpace::host).peak - live0;
  for (int k = 0; k < 3; ++k) s->step(s->stable_dt(Real(0.3)));  // the passes allocate nothing more
  const std::size_t held = exec::allocated_bytes(exec::MemorySpace::host).live - live0;
  std::printf("[ measured ] %dD dry elastic block, %d particles: %.1f bytes a particle held, %.1f at the peak of its construction\n",
              D, int(n), double(held) / n, double(made_peak) / n);

  EXPECT_FALSE(s->has_contact()) << "one body without damage has no contact";
  // The fields, by name: the kinematics and the TL state, nothing else.
  std::set<std::string> names;
  for (const auto& f : s->particles().fields()) names.insert(f.name);
  std::set<std::string> want = {"x", "X", "v", "m", "V0", "body", "kinematic", "material", "fixed",
                                "F", "Be", "tau", "P", "L", "eps_p", "corrected", "a", "damage"};
  if (D == 2) want.insert({"Be_zz", "tau_zz"});
  EXPECT_EQ(names, want);

  // The budget from the layouts: Real, Index = 4 bytes, Vec = D Reals, Mat = D^2 Reals.
  const std::size_t R = sizeof(Real), I = sizeof(Index), V = D * R, M = D * D * R;
  const std::size_t fields = 3 * V + 2 * R + 4 * I     // x, X, v; m, V0; body, kinematic, material, fixed
                             + 5 * M + (D == 2 ? 2 * R : 0)  // F, Be, tau, P, L; Be_zz, tau_zz
                             + 2 * R + I + V;                // eps_p, damage; corrected; a
  const std::size_t kept = 3 * M + 2 * I;                    // M_T, F^{n+1}, P L; joined counts, correction flags
  const std::size_t entries = std::size_t(s->tl_entries());
  const std::size_t weights = 2 * R * entries;               // the T pairs' kept weights (automatic: kept on the host)
  // The T list: n + 1 offsets and its entries, with the headroom build_neighbour_list gives a
  // new list (entries / 10 + 16).
  const std::size_t list_min = I * (std::size_t(n) + 1 + entries), list_max = list_min + I * (entries / 10 + 16);
  const std::size_t budget_min = std::size_t(n) * (fields + kept) + list_min + weights;
  const std::size_t budget_max = std::size_t(n) * (fields + kept) + list_max + weights;
  EXPECT_GE(held, budget_min);
  EXPECT_LE(held, budget_max) << "the dry elastic block holds " << double(held) / n << " bytes a particle, its budget is "
                              << double(budget_max) / n;
  // The stepper's report names every byte it holds.
  const auto parts = s->memory_use();
  EXPECT_EQ(total(parts), held);
  EXPECT_EQ(total(parts, "contact"), 0u);
  EXPECT_EQ(total(parts, "particles"), std::size_t(n) * (3 * V + 2 * R + 4 * I));
}

// The same counting sees contact where there is contact: two bodies get the contact fields and the
// U list, and the report says so (so the test above can fail).
template <int D>
void two_bodies_hold_the_contact_state() {
  const ParticleSet<D> host = block<D>(2);
  const Index n = host.size();
  auto s = make_tl_solid<D, exec::Serial, ElasticOnly>(host, ElasticOnly{Elastic::from_E_nu(Real(1e7), Real(0.3))},
                                                      SolidParams{Real(0.01)});
  s->step(s->stable_dt(Real(0.3)));
  EXPECT_TRUE(s->has_contact());
  for (const char* f : {"Bc", "tau_c", "Lc"}) EXPECT_TRUE(s->particles().has(f)) << f;
  const auto parts = s->memory_use();
  const std::size_t M = D * D * sizeof(Real);
  const std::size_t fields = 3 * M + (D == 2 ? sizeof(Real) : 0);
  EXPECT_GT(total(parts, "contact"), std::size_t(n) * fields) << "the contact fields and a U list";
}

}  // namespace

TEST(SolidMemory, DryElasticBlockHoldsItsMinimum2D) { dry_elastic_block_holds_its_minimum<2>(); }
TEST(SolidMemory, DryElasticBlockHoldsItsMinimum3D) { dry_elastic_block_holds_its_minimum<3>(); }
TEST(SolidMemory, TwoBodiesHoldTheContactState2D) { two_bodies_hold_the_contact_state<2>(); }
TEST(SolidMemory, TwoBodiesHoldTheContactState3D) { two_bodies_hold_the_contact_state<3>(); }
