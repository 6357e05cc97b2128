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

// The overlap check looks only at the particles within d/2 of another body's box (twenty-third
// session: the whole set cost 0.45 s of a 512,000-particle set-up): a body wholly inside another's
// box, overlapping it far from that box's faces, must still be found, and a third body beside
// them, whose box touches neither, changes nothing.
TEST(Placement, AnOverlapInsideAnotherBodysBoxIsFound) {
  const auto ps = generate_bodies<2>({{Box<2>{Vec2(0, 0), Vec2(0.1, 0.1)}, 1000.0, 0, "a"},
                                      {Box<2>{Vec2(0.0435, 0.0435), Vec2(0.0635, 0.0635)}, 1000.0, 1, "b"},
                                      {Box<2>{Vec2(0.2, 0), Vec2(0.3, 0.1)}, 1000.0, 2, "c"}},
                                     0.01);
  std::string what;
  try {
    check_body_placement<2>(ps, {"a", "b", "c"}, 0.01, 10.0);
  } catch (const std::invalid_argument& e) {
    what = e.what();
  }
  EXPECT_NE(what.find("bodies 'a' and 'b' overlap at the start"), std::string::npos) << what;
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

// Shapes that overlap on lattices offset by d/2 in each axis: the particles of the two bodies
// stay 0.71 d apart, which the distance check passes; check_shape_overlap finds the particles of
// one inside the other's shape (the audit's plate, 7.5 spacings inside a disc, started). A disc
// and a plate that touch it (tangent), and two boxes side by side, pass.
TEST(Placement, ShapesOverlappingOnOffsetLatticesAreRefused) {
  const double d = 0.002;
  auto scene = [&](double plate_y0) {
    return std::vector<BodySpec<2>>{{Round<2>{Vec2(0, 0), 0.02}, 2000.0, 0, "disc"},
                                    {Box<2>{Vec2(-0.005, plate_y0), Vec2(0.005, plate_y0 + 0.004)}, 7800.0, 1, "plate"}};
  };
  auto refusal_of = [&](const std::vector<BodySpec<2>>& bodies) -> std::string {
    const ParticleSet<2> ps = generate_bodies<2>(bodies, d);
    try {
      check_body_placement<2>(ps, {"disc", "plate"}, d, 10.0);
      check_shape_overlap<2>(ps, bodies, d);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(refusal_of(scene(0.02)), "") << "a plate tangent to the disc";
  // 7.5 spacings in: the disc's lattice (anchored on its box at -0.02) at odd multiples of d/2, the
  // plate's (anchored at -0.005 and 0.005) at even ones: offset by d/2 in x and in y
  const auto inside = scene(0.02 - 7.5 * d);
  const ParticleSet<2> ps = generate_bodies<2>(inside, d);
  EXPECT_NO_THROW(check_body_placement<2>(ps, {"disc", "plate"}, d, 10.0)) << "the distance check alone misses it";
  const std::string r = refusal_of(inside);
  EXPECT_NE(r.find("bodies 'disc' and 'plate' overlap at the start: a particle of 'disc' at"), std::string::npos) << r;
  EXPECT_NE(r.find("inside the shape of 'plate'"), std::string::npos) << r;
  EXPECT_EQ(refusal_of({{Box<2>{Vec2(0, 0), Vec2(0.1, 0.1)}, 1000.0, 0, "disc"}, {Box<2>{Vec2(0.1, 0), Vec2(0.2, 0.1)}, 1000.0, 1, "plate"}}), "");
  // A body 10.5 spacings wide puts its last lattice row on its boundary (0.005 + 10 d = 0.105 =
  // the neighbour's edge): touching, not overlapping (the review found the triaxial slice at
  // d = 4 mm refused so); the neighbour 0.6 d further in is refused.
  EXPECT_EQ(refusal_of({{Box<2>{Vec2(0, 0), Vec2(0.105, 0.1)}, 1000.0, 0, "disc"},
                        {Box<2>{Vec2(0.105, 0), Vec2(0.2, 0.1)}, 1000.0, 1, "plate"}}), "") << "a row on the shared boundary";
  EXPECT_NE(refusal_of({{Box<2>{Vec2(0, 0), Vec2(0.105, 0.1)}, 1000.0, 0, "disc"},
                        {Box<2>{Vec2(0.099, 0), Vec2(0.2, 0.1)}, 1000.0, 1, "plate"}}).find("overlap"), std::string::npos);
}
