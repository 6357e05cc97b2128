#pragma once
// Body of the exec tests, templated on the space: host spaces in exec_test.cpp, Cuda in
// tests/gpu/exec_gpu_test.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <numeric>
#include <random>
#include <vector>

#include "geosph/core/exec/algorithms.hpp"
#include "geosph/core/exec/memory.hpp"

namespace geosph_test {
using namespace geosph;
using namespace geosph::exec;

template <class T>
Array<T> upload(MemorySpace mem, const std::vector<T>& v) {
  Array<T> h(MemorySpace::host, Index(v.size()));
  std::copy(v.begin(), v.end(), h.data());
  Array<T> d(mem, Index(v.size()));
  deep_copy(d, h);
  return d;
}
template <class T>
std::vector<T> download(Array<T>& d) {
  Array<T> h = to_host(d);
  return std::vector<T>(h.data(), h.data() + h.size());
}

template <class Space>
void check_sort_by_key_is_stable_and_matches_std(int n) {
  std::mt19937_64 rng(42 + n);
  std::vector<std::uint64_t> keys(n);
  for (auto& k : keys) k = rng() % 97;  // many repeated keys: stability matters
  std::vector<Index> vals(n);
  std::iota(vals.begin(), vals.end(), 0);
  auto dk = upload(Space::memory, keys);
  auto dv = upload(Space::memory, vals);
  sort_by_key(Space{}, dk.view(), dv.view());
  std::vector<Index> ref(vals);
  std::stable_sort(ref.begin(), ref.end(), [&](Index a, Index b) { return keys[a] < keys[b]; });
  EXPECT_EQ(download(dv), ref);
}

template <class Space>
void check_scan_and_reductions(int n) {
  std::mt19937 rng(7 + n);
  std::vector<Index> c(n);
  for (auto& x : c) x = Index(rng() % 30);
  std::vector<Real> r(n);
  for (auto& x : r) x = Real(std::uniform_real_distribution<double>(-5, 5)(rng));
  auto dc = upload(Space::memory, c);
  auto dr = upload(Space::memory, r);
  Array<Index> out(Space::memory, n);
  const std::int64_t total = exclusive_scan(Space{}, View<const Index>(dc.view()), out.view());
  std::vector<Index> ref(n);
  std::exclusive_scan(c.begin(), c.end(), ref.begin(), Index(0));
  EXPECT_EQ(download(out), ref);
  EXPECT_EQ(total, std::accumulate(c.begin(), c.end(), std::int64_t(0)));
  // in-place scan
  exclusive_scan(Space{}, View<const Index>(dc.view()), dc.view());
  EXPECT_EQ(download(dc), ref);

  const double sum = std::accumulate(r.begin(), r.end(), 0.0);
  // Summation order differs between backends: allow a few ulps per term.
  EXPECT_NEAR(reduce_sum(Space{}, View<const Real>(dr.view())), sum, 1e-12 * n * 5 + 1e-300);
  if (n > 0) {
    EXPECT_EQ(reduce_max(Space{}, View<const Real>(dr.view())), *std::max_element(r.begin(), r.end()));
    auto dcc = upload(Space::memory, c);
    EXPECT_EQ(reduce_max(Space{}, View<const Index>(dcc.view())), *std::max_element(c.begin(), c.end()));
    EXPECT_EQ(count_nonzero(Space{}, View<const Index>(dcc.view())),
              std::count_if(c.begin(), c.end(), [](Index x) { return x != 0; }));
  }
}

/// exec::gather_bytes in `Space`: elements of 12 and 72 bytes gathered in a scrambled order with
/// a repeat, against the same gather done by hand on the host; nothing for n = 0; elements that
/// are not whole 4-byte words refused.
template <class Space>
void check_gather_bytes() {
  using namespace geosph;
  using namespace geosph::exec;
  const std::vector<Index> idx = {6, 0, 3, 3, 1};
  for (int words : {3, 18}) {  // 12 bytes (3 int32), 72 bytes (a 3x3 matrix of doubles)
    const Index n = 7;
    std::vector<std::int32_t> src(std::size_t(n * words));
    for (std::size_t k = 0; k < src.size(); ++k) src[k] = std::int32_t(1000 + 7 * k);
    std::vector<std::int32_t> want;
    for (Index i : idx) want.insert(want.end(), src.begin() + i * words, src.begin() + (i + 1) * words);
    auto ds = upload(Space::memory, src);
    auto di = upload(Space::memory, idx);
    Array<std::int32_t> dd(Space::memory, Index(want.size()), "gathered");
    gather_bytes(Space::memory, dd.data(), ds.data(), di.data(), Index(idx.size()), sizeof(std::int32_t) * std::size_t(words));
    EXPECT_EQ(download(dd), want) << words * 4 << "-byte elements";
    gather_bytes(Space::memory, dd.data(), ds.data(), di.data(), 0, 12);  // nothing to do
    EXPECT_EQ(download(dd), want);
  }
  std::vector<std::int32_t> one(4, 1);
  auto d1 = upload(Space::memory, one);
  auto di = upload(Space::memory, idx);
  EXPECT_THROW(gather_bytes(Space::memory, d1.data(), d1.data(), di.data(), 1, 6), std::invalid_argument);
}

}  // namespace geosph_test
