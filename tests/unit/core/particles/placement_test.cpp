// check_body_placement (issue 26): overlapping bodies and a body far from the others are refused,
// naming them; bodies that touch on the lattice, or sit apart at a sensible distance, pass.
#include "geosph/core/particles/placement.hpp"

#include <gtest/gtest.h>

#include <string>

#include "geosph/core/particles/generate.hpp"

using namespace geosph;
using namespace geosph::shapes;

namespace {
std::string refusal(const ParticleSet<2>& ps, double factor = 10.0) {
  try {
    check_body_placement<2>(ps, {"a", "b"}, 0.01, factor);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}
ParticleSet<2> two_boxes(double bx0, double bx1) {
  return generate_bodies<2>({{Box<2>{Vec2(0, 0), Vec2(0.1, 0.1)}, 1000.0, 0, "a"},
                             {Box<2>{Vec2(bx0, 0), Vec2(bx1, 0.1)}, 1000.0, 1, "b"}},
                            0.01);
}
}  // namespace

TEST(Placement, TouchingBodiesPassOverlappingOnesAreRefused) {
  EXPECT_EQ(refusal(two_boxes(0.1, 0.2)), "");  // side by side on the lattice: d apart
  EXPECT_EQ(refusal(two_boxes(0.15, 0.25)), "");  // a gap
  const std::string overlap = refusal(two_boxes(0.05, 0.15));
  EXPECT_NE(overlap.find("bodies 'a' and 'b' overlap at the start"), std::string::npos) << overlap;
  // Shapes overlapping by 0.65 d on offset lattices: the nearest particles 0.35 d apart.
  const std::string offset = refusal(two_boxes(0.0935, 0.1935));
  EXPECT_NE(offset.find("overlap"), std::string::npos) << offset;
}

TEST(Placement, ABodyFarFromTheOthersIsRefusedUnlessAllowed) {
  // 0.1 m boxes (their particles span 0.09 m): 0.51 m apart passes (under 10 sizes), 0.91 m
  // apart does not, nor 100 m (the unit slip of a coordinate).
  EXPECT_EQ(refusal(two_boxes(0.6, 0.7)), "");
  EXPECT_NE(refusal(two_boxes(1.0, 1.1)).find("starts 0.91 m"), std::string::npos);
  const std::string far = refusal(two_boxes(100.0, 100.1));
  EXPECT_NE(far.find("starts 99.9"), std::string::npos) << far;
  EXPECT_NE(far.find("case.allow_distant_bodies"), std::string::npos) << far;
  EXPECT_EQ(refusal(two_boxes(100.0, 100.1), 0.0), "");  // allowed: the check off
}
