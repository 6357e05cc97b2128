// nbr::label_components (core/neighbours/components.hpp) per host space against a breadth-first
// search (the body: components_test_body.hpp; its GPU instance is in tests/gpu/neighbours_gpu_test.cpp).
#include "components_test_body.hpp"

#include "geosph_test/backends.hpp"

using namespace geosph;

namespace {

template <class Space>
class NeighbourComponents : public ::testing::Test {};
TYPED_TEST_SUITE(NeighbourComponents, geosph_test::HostSpaces, geosph_test::SpaceNames);

TYPED_TEST(NeighbourComponents, GroundedComponentsAndLeastIndicesAsABreadthFirstSearch) {
  geosph_test::check_labels_as_a_breadth_first_search<TypeParam>();
}

TYPED_TEST(NeighbourComponents, LatticeLumpsAsABreadthFirstSearchInAnyThreadOrder) {
  geosph_test::check_lattice_lumps_in_any_thread_order<TypeParam>();
}

}  // namespace
