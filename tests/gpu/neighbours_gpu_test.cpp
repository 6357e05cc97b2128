// The neighbour test bodies on the GPU (label gpu), plus the stronger check that the GPU list is
// identical, row order included, to the serial host list (stable sort on the same keys).
#include "../unit/core/neighbours/components_test_body.hpp"
#include "../unit/core/neighbours/neighbours_test_body.hpp"

#include "geosph/core/exec/spaces.hpp"

using namespace geosph;
using namespace geosph_test;
using exec::Cuda;

class NeighbourGpu : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!exec::cuda_available()) GTEST_SKIP() << "no CUDA device";
  }
};

TEST_F(NeighbourGpu, RandomSetsMatchBruteForce) {
  check_matches_brute_force<Cuda, 2>(random_points<2>(2000, 1.0, 1), 0.05);
  check_matches_brute_force<Cuda, 3>(random_points<3>(2000, 1.0, 3), 0.12);
}
TEST_F(NeighbourGpu, JitteredLattices) {
  check_matches_brute_force<Cuda, 2>(jittered_lattice<2>(40, 0.01, 0.25, 5), 0.0199);
  check_matches_brute_force<Cuda, 3>(jittered_lattice<3>(12, 0.01, 0.25, 6), 0.0199);
}
TEST_F(NeighbourGpu, EdgeCases) {
  check_matches_brute_force<Cuda, 3>({}, 0.1);
  check_matches_brute_force<Cuda, 3>({Vec3(0.5, 0.5, 0.5)}, 0.1);
  check_matches_brute_force<Cuda, 3>({Vec3(0, 0, 0), Vec3(1e4, 1e4, 1e4), Vec3(0.05, 0, 0)}, 0.1);
}
TEST_F(NeighbourGpu, SameBodyPredicate) {
  check_same_body_predicate<Cuda, 2>(21);
  check_same_body_predicate<Cuda, 3>(22);
}
TEST_F(NeighbourGpu, VerletSkin) {
  check_verlet_skin<Cuda, 2>();
  check_verlet_skin<Cuda, 3>();
}
TEST_F(NeighbourGpu, VerletRefilter) {
  check_verlet_refilter<Cuda, 2>();
  check_verlet_refilter<Cuda, 3>();
}
TEST_F(NeighbourGpu, ReorderAndPermuteList) {
  check_reorder_and_permute_list<Cuda, 2>();
  check_reorder_and_permute_list<Cuda, 3>();
}
TEST_F(NeighbourGpu, ListIsIdenticalToTheHostList) {
  // Large enough to use many blocks; rows compared unsorted: same entries in the same order.
  const auto pts3 = jittered_lattice<3>(40, 0.01, 0.3, 8);  // 64000 particles
  EXPECT_EQ(rows_of(list_for<Cuda, 3>(pts3, 0.0199), false), rows_of(list_for<exec::Serial, 3>(pts3, 0.0199), false));
  const auto pts2 = random_points<2>(50000, 1.0, 9);
  EXPECT_EQ(rows_of(list_for<Cuda, 2>(pts2, 0.01), false), rows_of(list_for<exec::Serial, 2>(pts2, 0.01), false));
}

// nbr::label_components on the GPU (the host spaces' body: tests/unit/core/neighbours/components_test_body.hpp).
TEST_F(NeighbourGpu, ComponentsAsABreadthFirstSearch) {
  check_labels_as_a_breadth_first_search<Cuda>();
  check_lattice_lumps_in_any_thread_order<Cuda>();
}
