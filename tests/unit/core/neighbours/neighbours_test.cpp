#include "neighbours_test_body.hpp"

#include "geosph_test/backends.hpp"

using namespace geosph;
using namespace geosph_test;

template <class Space>
class NeighbourTest : public ::testing::Test {};
TYPED_TEST_SUITE(NeighbourTest, HostSpaces, SpaceNames);

TYPED_TEST(NeighbourTest, RandomSets2DMatchBruteForce) {
  for (unsigned seed : {1u, 2u}) check_matches_brute_force<TypeParam, 2>(random_points<2>(2000, 1.0, seed), 0.05);
}
TYPED_TEST(NeighbourTest, RandomSets3DMatchBruteForce) {
  for (unsigned seed : {3u, 4u}) check_matches_brute_force<TypeParam, 3>(random_points<3>(2000, 1.0, seed), 0.12);
}
TYPED_TEST(NeighbourTest, JitteredLattices2DAnd3D) {
  check_matches_brute_force<TypeParam, 2>(jittered_lattice<2>(40, 0.01, 0.25, 5), 0.0199);
  check_matches_brute_force<TypeParam, 3>(jittered_lattice<3>(12, 0.01, 0.25, 6), 0.0199);
}
TYPED_TEST(NeighbourTest, RegularLatticeHas26And8Neighbours) {
  // Interior particles of a regular lattice at h_inf = 1.99 d: 26 neighbours in 3D, 8 in 2D.
  const auto l3 = list_for<TypeParam, 3>(jittered_lattice<3>(7, 1.0, 0.0, 0), 1.99);
  EXPECT_EQ(rows_of(l3)[3 + 7 * (3 + 7 * 3)].size(), 26u);
  const auto l2 = list_for<TypeParam, 2>(jittered_lattice<2>(7, 1.0, 0.0, 0), 1.99);
  EXPECT_EQ(rows_of(l2)[3 + 7 * 3].size(), 8u);
}
TYPED_TEST(NeighbourTest, EdgeCasesEmptySingleAndCoincident) {
  check_matches_brute_force<TypeParam, 3>({}, 0.1);
  check_matches_brute_force<TypeParam, 3>({Vec3(0.5, 0.5, 0.5)}, 0.1);
  check_matches_brute_force<TypeParam, 2>({Vec2(0, 0), Vec2(0, 0), Vec2(0.05, 0)}, 0.1);
  // Far-apart particles would need a huge dense grid: the cells grow instead.
  check_matches_brute_force<TypeParam, 3>({Vec3(0, 0, 0), Vec3(1e4, 1e4, 1e4), Vec3(0.05, 0, 0)}, 0.1);
}
TYPED_TEST(NeighbourTest, SameBodyPredicate) {
  check_same_body_predicate<TypeParam, 2>(21);
  check_same_body_predicate<TypeParam, 3>(22);
}
TYPED_TEST(NeighbourTest, VerletSkinRebuildsOnlyWhenNeeded) {
  check_verlet_skin<TypeParam, 2>();
  check_verlet_skin<TypeParam, 3>();
}
TYPED_TEST(NeighbourTest, VerletRefilterEqualsAFullListOverTheBuildsCells) {
  check_verlet_refilter<TypeParam, 2>();
  check_verlet_refilter<TypeParam, 3>();
}
TYPED_TEST(NeighbourTest, ReorderByCellAndPermuteList) {
  check_reorder_and_permute_list<TypeParam, 2>();
  check_reorder_and_permute_list<TypeParam, 3>();
}

TEST(NeighbourDeterminism, SerialAndOpenMPListsAreIdentical) {
  const auto pts = random_points<3>(3000, 1.0, 77);
  EXPECT_EQ(rows_of(list_for<exec::Serial, 3>(pts, 0.1), false),
            rows_of(list_for<exec::OpenMP, 3>(pts, 0.1), false));
}

TEST(NeighbourErrors, NonFinitePositionIsReported) {
  std::vector<Vec3> pts{Vec3(0, 0, 0), Vec3(std::nan(""), 0, 0)};
  EXPECT_THROW((list_for<exec::Serial, 3>(pts, 0.1)), std::runtime_error);
}

// Finite positions whose span overflows a double (+-1e308, found by fuzzing a checkpoint): an
// error, not a grid of undefined size (UBSan saw the cell arrays indexed through a null view).
TEST(NeighbourErrors, PositionsSpanningMoreThanADoubleAreReported) {
  std::vector<Vec3> pts{Vec3(-1e308, 0, 0), Vec3(1e308, 0, 0), Vec3(0, 0, 0)};
  try {
    list_for<exec::Serial, 3>(pts, 0.1);
    FAIL() << "expected std::runtime_error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("span more than a double can hold"), std::string::npos) << e.what();
  }
}
