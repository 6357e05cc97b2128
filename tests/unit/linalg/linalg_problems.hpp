#pragma once
// Particle sets and manufactured Poisson problems for the linalg tests (host spaces here, Cuda in
// tests/gpu/linalg_gpu_test.cpp).
//
// Problem: div(kappa grad p) = f on the unit square/cube, particles at the centres of an n^D
// lattice (optionally jittered), kappa = 1 + x/2 + y_top/4 (y_top = the last coordinate),
//   p = (1 + y_top^2) prod_{k < D-1} cos(pi x_k),
// so that dp/dn = 0 on every wall but the top: the top layer of particles is Dirichlet (exact p),
// the particles next to the other walls are Neumann (natural, zero flux). `frame` makes every
// particle of the outer layer Dirichlet instead (no Neumann walls).
#include <cmath>
#include <random>
#include <vector>

#include "geosph/core/exec/memory.hpp"
#include "geosph/core/neighbours/neighbour_list.hpp"
#include "geosph/linalg/laplacian.hpp"

namespace geosph_linalg_test {

using namespace geosph;
constexpr double kPi = 3.14159265358979323846;

template <int D>
struct Manufactured {
  static double kappa(const Vec<D>& x) { return 1 + 0.5 * x[0] + 0.25 * x[D - 1]; }
  static double p(const Vec<D>& x) {
    double c = 1;
    for (int k = 0; k < D - 1; ++k) c *= std::cos(kPi * x[k]);
    return (1 + x[D - 1] * x[D - 1]) * c;
  }
  static double f(const Vec<D>& x) {
    const double y = x[D - 1];
    double c = 1;
    for (int k = 0; k < D - 1; ++k) c *= std::cos(kPi * x[k]);
    Vec<D> grad;
    for (int k = 0; k < D - 1; ++k) {
      double o = 1;
      for (int l = 0; l < D - 1; ++l)
        if (l != k) o *= std::cos(kPi * x[l]);
      grad[k] = -kPi * std::sin(kPi * x[k]) * o * (1 + y * y);
    }
    grad[D - 1] = 2 * y * c;
    const double lap = -(D - 1) * kPi * kPi * (1 + y * y) * c + 2 * c;
    Vec<D> gk = Vec<D>::Zero();
    gk[0] += 0.5;
    gk[D - 1] += 0.25;
    return gk.dot(grad) + kappa(x) * lap;
  }
};

template <int D>
struct ParticleProblem {
  Index n = 0;
  Real d = 0;
  std::vector<Vec<D>> x;
  std::vector<Real> V, kappa, g, f, exact;
  std::vector<Index> kind;
};

/// n^D particles at lattice centres of the unit box, jittered by up to `jitter` d per coordinate.
template <int D>
ParticleProblem<D> make_problem(int n, double jitter, bool frame, unsigned seed = 7) {
  ParticleProblem<D> P;
  P.d = Real(1.0 / n);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-jitter, jitter);
  Index total = 1;
  for (int k = 0; k < D; ++k) total *= n;
  P.n = total;
  for (Index id = 0; id < total; ++id) {
    int idx[3] = {0, 0, 0};
    Index r = id;
    for (int k = 0; k < D; ++k) {
      idx[k] = int(r % n);
      r /= n;
    }
    Vec<D> x;
    for (int k = 0; k < D; ++k) x[k] = Real((idx[k] + 0.5 + u(rng)) * P.d);
    bool top = idx[D - 1] == n - 1, edge = false;
    for (int k = 0; k < D; ++k) edge = edge || idx[k] == 0 || idx[k] == n - 1;
    const bool dir = frame ? edge : top;
    const bool neu = !frame && edge && !top;
    P.x.push_back(x);
    P.V.push_back(Real(std::pow(double(P.d), D)));
    P.kappa.push_back(Real(Manufactured<D>::kappa(x)));
    P.exact.push_back(Real(Manufactured<D>::p(x)));
    P.g.push_back(dir ? P.exact.back() : Real(0));
    P.f.push_back(Real(Manufactured<D>::f(x)));
    P.kind.push_back(Index(dir ? linalg::BoundaryKind::dirichlet : neu ? linalg::BoundaryKind::neumann
                                                                       : linalg::BoundaryKind::interior));
  }
  return P;
}

template <class T>
exec::Array<T> to_array(const std::vector<T>& v, exec::MemorySpace space) {
  exec::Array<T> h(exec::MemorySpace::host, Index(v.size()), "test host");
  for (Index i = 0; i < Index(v.size()); ++i) h.host(i) = v[std::size_t(i)];
  if (space == exec::MemorySpace::host) return h;
  exec::Array<T> d(space, h.size(), "test device");
  exec::deep_copy(d, h);
  return d;
}

/// Everything the assembly needs, in one memory space.
template <int D>
struct DeviceProblem {
  exec::Array<Vec<D>> x;
  exec::Array<Real> V, kappa, g, f;
  exec::Array<Index> kind;
  nbr::CellList<D> cells;
  nbr::NeighbourList list;
  linalg::LaplacianInputs<D> inputs() const {
    linalg::LaplacianInputs<D> in;
    in.x = x.view();
    in.volume = V.view();
    in.kappa = kappa.view();
    in.kind = kind.view();
    in.dirichlet_value = g.view();
    in.neighbours = &list;
    return in;
  }
};

template <int D, class Space>
DeviceProblem<D> upload(Space, const ParticleProblem<D>& P, Real radius) {
  const auto mem = Space::memory;
  DeviceProblem<D> Q{to_array(P.x, mem), to_array(P.V, mem), to_array(P.kappa, mem), to_array(P.g, mem),
                     to_array(P.f, mem), to_array(P.kind, mem), {}, {}};
  nbr::build_cell_list<D>(Space{}, exec::View<const Vec<D>>(Q.x.view()), radius, Q.cells);
  nbr::build_neighbour_list<D>(Space{}, exec::View<const Vec<D>>(Q.x.view()), radius, nbr::AllPairs{}, Q.cells, Q.list);
  return Q;
}

}  // namespace geosph_linalg_test
