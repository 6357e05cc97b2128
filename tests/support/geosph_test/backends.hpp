#pragma once
// Typed-test support: the host spaces every host test body is instantiated for. GPU tests
// instantiate the same bodies with exec::Cuda (tests/gpu).
#include <gtest/gtest.h>

#include "geosph/core/exec/spaces.hpp"

namespace geosph_test {
using HostSpaces = ::testing::Types<geosph::exec::Serial, geosph::exec::OpenMP>;

struct SpaceNames {
  template <class S>
  static std::string GetName(int) {
    return S::name;
  }
};
}  // namespace geosph_test
