#include "geosph/core/particles/generate.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace geosph;
using namespace geosph::shapes;

namespace {
constexpr double pi = 3.14159265358979323846;

template <int D>
double total(const ParticleSet<D>& ps, const char* name) {
  auto v = ps.template get<Real>(name);
  double s = 0;
  for (Index i = 0; i < ps.size(); ++i) s += v[i];
  return s;
}
}  // namespace

TEST(Shapes, ExactVolumes) {
  EXPECT_DOUBLE_EQ(volume<2>(Box<2>{Vec2(0, 0), Vec2(2, 3)}), 6.0);
  EXPECT_DOUBLE_EQ(volume<3>(Box<3>{Vec3(0, 0, 0), Vec3(1, 2, 3)}), 6.0);
  EXPECT_DOUBLE_EQ(volume<2>(Round<2>{Vec2(0, 0), 2.0, 1.0}), pi * 3.0);
  Round<3> hollow{Vec3(0, 0, 0), 2.0, 1.0, 2, 5.0};
  EXPECT_DOUBLE_EQ(volume<3>(hollow), pi * 3.0 * 5.0);
  Polygon<2> tri{{Vec2(0, 0), Vec2(4, 0), Vec2(0, 3)}};
  EXPECT_DOUBLE_EQ(volume<2>(tri), 6.0);
  Polygon<3> prism{{Vec2(0, 0), Vec2(4, 0), Vec2(0, 3)}, 1.0, 3.0};
  EXPECT_DOUBLE_EQ(volume<3>(prism), 12.0);
}

TEST(Generate, BoxWithMultipleOfSpacingIsFilledExactly) {
  const double d = 0.01;
  auto ps = generate_bodies<3>({{Box<3>{Vec3(0, 0, 0), Vec3(0.1, 0.05, 0.02)}, 2000.0, 0, "b"}}, d);
  EXPECT_EQ(ps.size(), 10 * 5 * 2);
  auto V0 = ps.get<Real>(field::ref_volume);
  EXPECT_NEAR(V0[0], d * d * d, 1e-20);  // each particle owns exactly one lattice cell
  EXPECT_NEAR(total(ps, field::mass), 2000.0 * 0.1 * 0.05 * 0.02, 1e-15);
}

TEST(Generate, DiscMassIsExactAndParticlesAreSymmetric) {
  const double d = 1e-3, R = 0.025;
  auto ps = generate_bodies<2>({{Round<2>{Vec2(0, 0), R}, 2700.0, 0, "disc"}}, d);
  // Exact mass by construction (V0 = area / N); the lattice count approximates the area.
  EXPECT_NEAR(total(ps, field::mass), 2700.0 * pi * R * R, 1e-12);
  EXPECT_NEAR(ps.size() * d * d, pi * R * R, 2 * pi * R * d);  // count error ~ perimeter * d
  // Symmetric about both axes: the mirror image of each particle is a particle.
  auto x = ps.get<Vec2>(field::position);
  double cx = 0, cy = 0;
  for (Index i = 0; i < ps.size(); ++i) {
    cx += x[i].x();
    cy += x[i].y();
    EXPECT_LE(x[i].norm(), R);
  }
  EXPECT_NEAR(cx, 0.0, 1e-12);
  EXPECT_NEAR(cy, 0.0, 1e-12);
}

TEST(Generate, RingAndHollowCylinderExcludeTheHole) {
  const double d = 1e-3;
  auto ring = generate_bodies<2>({{Round<2>{Vec2(0.1, 0.2), 0.025, 0.01}, 2700.0, 0, "ring"}}, d);
  auto x = ring.get<Vec2>(field::position);
  for (Index i = 0; i < ring.size(); ++i) {
    const double r = (x[i] - Vec2(0.1, 0.2)).norm();
    ASSERT_GE(r, 0.01);
    ASSERT_LE(r, 0.025);
  }
  Round<3> cyl{Vec3(0, 0, 0), 0.01, 0.004, 0, 0.02};  // along x
  auto hc = generate_bodies<3>({{cyl, 1000.0, 0, "hc"}}, d);
  auto y = hc.get<Vec3>(field::position);
  for (Index i = 0; i < hc.size(); ++i) {
    ASSERT_GE(y[i].x(), 0.0);
    ASSERT_LE(y[i].x(), 0.02);
    const double r = std::hypot(y[i].y(), y[i].z());
    ASSERT_GE(r, 0.004);
    ASSERT_LE(r, 0.01);
  }
  EXPECT_NEAR(total(hc, field::mass), 1000.0 * pi * (1e-4 - 1.6e-5) * 0.02, 1e-12);
}

TEST(Generate, TwoBodiesGetTheirIdsAndFields) {
  auto ps = generate_bodies<2>({{Box<2>{Vec2(0, 0), Vec2(0.1, 0.1)}, 1000.0, 0, "a"},
                                {Polygon<2>{{Vec2(0.2, 0), Vec2(0.3, 0), Vec2(0.2, 0.1)}}, 2000.0, 7, "b"}},
                               0.01);
  auto body = ps.get<Index>(field::body);
  EXPECT_EQ(body[0], 0);
  EXPECT_EQ(body[ps.size() - 1], 7);
  for (const char* f : {field::position, field::ref_position, field::velocity, field::mass,
                        field::ref_volume, field::body})
    EXPECT_TRUE(ps.has(f)) << f;
  EXPECT_NEAR(total(ps, field::mass), 1000.0 * 0.01 + 2000.0 * 0.005, 1e-12);
}

TEST(Generate, DegenerateShapesAreClearErrors) {
  auto msg = [](auto f) {
    try {
      f();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(msg([] { generate_bodies<2>({{Box<2>{Vec2(0, 0), Vec2(0, 1)}, 1.0, 0, "flat"}}, 0.1); })
                .find("body 'flat'"),
            std::string::npos);
  EXPECT_NE(msg([] { generate_bodies<2>({{Round<2>{Vec2(0, 0), 1.0, 2.0}, 1.0, 0, "r"}}, 0.1); })
                .find("inner radius"),
            std::string::npos);
  EXPECT_NE(msg([] { generate_bodies<2>({{Round<2>{Vec2(0, 0), 1e-3}, 1.0, 0, "tiny"}}, 0.1); })
                .find("holds no particle"),
            std::string::npos);
  EXPECT_NE(msg([] { generate_bodies<2>({{Box<2>{Vec2(0, 0), Vec2(1, 1)}, -1.0, 0, "neg"}}, 0.1); })
                .find("density"),
            std::string::npos);
}

TEST(ParticleSet, FieldsAreTypedAndCopiesAreDeep) {
  ParticleSet<3> ps(exec::MemorySpace::host, 4);
  auto s = ps.add<Mat3>("F");
  s[1] = Mat3::Identity();
  EXPECT_THROW(ps.add<Real>("F"), std::logic_error);
  EXPECT_THROW(ps.get<Real>("F"), std::logic_error);  // wrong type
  EXPECT_THROW(ps.get<Real>("nope"), std::logic_error);
  auto copy = ps.to_host();
  s[1](0, 0) = 5;
  EXPECT_EQ(copy.get<Mat3>("F")[1](0, 0), 1.0);
  EXPECT_EQ(ps.bytes(), 4 * 9 * sizeof(Real));
}
