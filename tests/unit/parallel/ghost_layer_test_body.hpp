#pragma once
// par::GhostLayer::refresh and refresh_many on one rank with a halo of its own particles (the plan sends owned
// particles 4, 0 and 2 to itself as three ghosts): what the halo copies, checked without MPI,
// for an array in host memory and (tests/gpu/halo_gpu_test.cpp) one in device memory, whose
// refresh packs the send entries on the device and copies them through the host.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "geosph/core/exec/memory.hpp"
#include "geosph/parallel/exchange.hpp"

namespace geosph_test {

inline void check_self_halo_refresh(geosph::exec::MemorySpace space) {
  using namespace geosph;
  par::HaloPlan plan;
  plan.send = {{4, 0, 2}};
  plan.receive = {3};
  plan.owned = 5;
  plan.ghosts = 3;
  plan.radius = 1;
  par::GhostLayer layer(par::Communicator::self(), plan);
  ASSERT_EQ(layer.local(), 8);
  // Three reals a particle (a position): owned particle i holds 10 i + c, the ghosts -1.
  std::vector<double> h(8 * 3, -1.0);
  for (int i = 0; i < 5; ++i)
    for (int c = 0; c < 3; ++c) h[std::size_t(3 * i + c)] = 10.0 * i + c;
  exec::Array<double> d(space, Index(h.size()), "positions");
  exec::copy_bytes(space, d.data(), exec::MemorySpace::host, h.data(), sizeof(double) * h.size());
  for (int round = 0; round < 2; ++round) {
    // (the second round: new owned values through the send entries the first one kept)
    if (round == 1) {
      for (int c = 0; c < 3; ++c) h[std::size_t(3 * 4 + c)] = 100.0 + c;
      exec::copy_bytes(space, d.data(), exec::MemorySpace::host, h.data(), sizeof(double) * 15);
    }
    layer.refresh(d.data(), 3 * sizeof(double), space);
    std::vector<double> back(h.size());
    exec::copy_bytes(exec::MemorySpace::host, back.data(), space, d.data(), sizeof(double) * back.size());
    const int from[3] = {4, 0, 2};
    for (int g = 0; g < 3; ++g)
      for (int c = 0; c < 3; ++c)
        EXPECT_EQ(back[std::size_t(3 * (5 + g) + c)], h[std::size_t(3 * from[g] + c)]) << "ghost " << g << " round " << round;
    for (int k = 0; k < 15; ++k) EXPECT_EQ(back[std::size_t(k)], h[std::size_t(k)]) << "an owned value changed";
  }
  // Another element size through the same layer (a flag a particle).
  std::vector<std::int32_t> flags = {7, 8, 9, 10, 11, 0, 0, 0};
  exec::Array<std::int32_t> df(space, 8, "flags");
  exec::copy_bytes(space, df.data(), exec::MemorySpace::host, flags.data(), sizeof(std::int32_t) * 8);
  layer.refresh(df.data(), sizeof(std::int32_t), space);
  exec::copy_bytes(exec::MemorySpace::host, flags.data(), space, df.data(), sizeof(std::int32_t) * 8);
  EXPECT_EQ(flags, (std::vector<std::int32_t>{7, 8, 9, 10, 11, 11, 7, 9}));

  // Both arrays at once (refresh_many: one exchange, the ghosts' elements of each array in turn),
  // after the owners changed: each array's ghosts get their owners' new values, the owned
  // elements stay.
  for (int i = 0; i < 5; ++i) {
    flags[std::size_t(i)] = 20 + i;
    for (int c = 0; c < 3; ++c) h[std::size_t(3 * i + c)] = -10.0 * i - c;
  }
  exec::copy_bytes(space, d.data(), exec::MemorySpace::host, h.data(), sizeof(double) * 15);
  exec::copy_bytes(space, df.data(), exec::MemorySpace::host, flags.data(), sizeof(std::int32_t) * 5);
  layer.refresh_many({{d.data(), 3 * sizeof(double)}, {df.data(), sizeof(std::int32_t)}}, space);
  std::vector<double> back(h.size());
  exec::copy_bytes(exec::MemorySpace::host, back.data(), space, d.data(), sizeof(double) * back.size());
  exec::copy_bytes(exec::MemorySpace::host, flags.data(), space, df.data(), sizeof(std::int32_t) * 8);
  EXPECT_EQ(flags, (std::vector<std::int32_t>{20, 21, 22, 23, 24, 24, 20, 22}));
  const int from[3] = {4, 0, 2};
  for (int g = 0; g < 3; ++g)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(back[std::size_t(3 * (5 + g) + c)], -10.0 * from[g] - c) << "ghost " << g;
  for (int k = 0; k < 15; ++k) EXPECT_EQ(back[std::size_t(k)], h[std::size_t(k)]) << "an owned value changed";
}

}  // namespace geosph_test
