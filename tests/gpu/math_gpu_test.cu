// Small-tensor math on the GPU: sym_eig, sym_log and polar run in a kernel on ~10,000 random
// matrices per dimension and are compared with the same functions run on the host.
//
// Tolerance: host and device run the same instruction sequence; they differ only where nvcc
// contracts a*b+c into an FMA (one rounding instead of two) and in the last ulp of the libm
// functions. Each side is backward stable to a few eps (tests/unit/core/math), so quantities that
// are well conditioned agree to (a few eps) x (their condition number): eigenvalues ~8 eps ||A||;
// eigenvectors of eigenvalues separated by >= 1e-2 ||A|| ~800 eps; log A with kappa(A) <= 100
// ~800 eps; polar factors with kappa(F) <= 10 ~100 eps. One tolerance, 4096 eps (9.1e-13 in
// double, 4.9e-4 in float), covers all of them. Eigenvectors of (near-)repeated eigenvalues are
// not unique and a rounding difference may pick another basis: only the reconstruction
// Q diag(lambda) Q^T is compared for those. Emulating the device on the host (the same inputs,
// g++ -march=haswell -ffp-contract=fast against -ffp-contract=off) gave differences of at most
// 1.2 eps (eigenvalues), 28 eps (eigenvectors), 4.7 eps (log), 3.4 eps (R), 2.9 eps (U), and an
// FMA reconstruction error of 2.9 eps (checked against 16 eps below).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <vector>

#include "geosph/core/exec/cuda_check.hpp"
#include "geosph/core/math/math.hpp"

using geosph::Real;
using geosph::math::MatT;
using geosph::math::VecT;

namespace {

constexpr int kN = 10000;
constexpr double kTolEps = 4096;

template <int D>
using M = MatT<Real, D>;
template <int D>
using V = VecT<Real, D>;

/// Inputs and outputs of one matrix, stored as flat Real arrays (column-major D x D blocks).
template <int D>
struct Io {
  const Real* A;  // symmetric, for sym_eig
  const Real* P;  // symmetric positive definite, for sym_log
  const Real* F;  // det F > 0, for polar
  Real* lambda;
  Real* Q;
  Real* L;
  Real* R;
  Real* U;
};

template <int D>
GEOSPH_HD M<D> load(const Real* p, int i) {
  M<D> m;
  for (int c = 0; c < D; ++c)
    for (int r = 0; r < D; ++r) m(r, c) = p[i * D * D + c * D + r];
  return m;
}
template <int D>
GEOSPH_HD void store(const M<D>& m, Real* p, int i) {
  for (int c = 0; c < D; ++c)
    for (int r = 0; r < D; ++r) p[i * D * D + c * D + r] = m(r, c);
}

/// The work of one matrix, the same code on host and device.
template <int D>
GEOSPH_HD void run_one(const Io<D>& io, int i) {
  V<D> lam;
  M<D> Q, R, U;
  geosph::math::sym_eig<D>(load<D>(io.A, i), lam, Q);
  for (int k = 0; k < D; ++k) io.lambda[i * D + k] = lam(k);
  store<D>(Q, io.Q, i);
  store<D>(geosph::math::sym_log<D>(load<D>(io.P, i)), io.L, i);
  geosph::math::polar<D>(load<D>(io.F, i), R, U);
  store<D>(R, io.R, i);
  store<D>(U, io.U, i);
}

template <int D>
__global__ void math_kernel(Io<D> io, int n) {
  const int i = blockIdx.x * blockDim.x + threadIdx.x;
  if (i < n) run_one<D>(io, i);
}

/// cudaMalloc'd array freed on scope exit.
struct DeviceArray {
  Real* p = nullptr;
  explicit DeviceArray(std::size_t n) { GEOSPH_CUDA_CHECK(cudaMalloc(&p, n * sizeof(Real))); }
  ~DeviceArray() { cudaFree(p); }
  DeviceArray(const DeviceArray&) = delete;
  DeviceArray& operator=(const DeviceArray&) = delete;
};

template <int D>
Eigen::Matrix<double, D, D> random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n01(0, 1);
  Eigen::Matrix<double, D, D> R;
  if constexpr (D == 2) {
    const double th = std::atan2(n01(rng), n01(rng));
    R << std::cos(th), -std::sin(th), std::sin(th), std::cos(th);
  } else {
    double w = n01(rng), x = n01(rng), y = n01(rng), z = n01(rng);
    const double n = std::sqrt(w * w + x * x + y * y + z * z);
    w /= n, x /= n, y /= n, z /= n;
    R << 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y),  //
        2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x),   //
        2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y);
  }
  return R;
}

/// Spectrum of case i: distinct, pair repeated, all repeated, exactly c I (no rotation applied),
/// near-repeated (1e-10 apart), in turn.
template <int D>
Eigen::Matrix<double, D, 1> spectrum(int i, double lo, double hi, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(lo, hi);
  Eigen::Matrix<double, D, 1> l;
  for (int k = 0; k < D; ++k) l(k) = u(rng);
  switch (i % 5) {
    case 1: l(1) = l(0); break;
    case 2:
    case 3: l.setConstant(l(0)); break;
    case 4: l(1) = l(0) * (1 + 1e-10); break;
    default: break;
  }
  return l;
}

template <int D>
void push(std::vector<Real>& v, const Eigen::Matrix<double, D, D>& m) {
  for (int c = 0; c < D; ++c)
    for (int r = 0; r < D; ++r) v.push_back(Real(m(r, c)));
}

template <int D>
double gap_of(const V<D>& l, int k) {
  double g = INFINITY;
  for (int j = 0; j < D; ++j)
    if (j != k) g = std::fmin(g, std::fabs(double(l(k)) - double(l(j))));
  return g;
}

bool have_cuda_device() {
  int count = 0;
  return cudaGetDeviceCount(&count) == cudaSuccess && count > 0;
}

template <int D>
void run_and_compare() {
  if (!have_cuda_device()) GTEST_SKIP() << "no CUDA device";
  std::mt19937_64 rng(2024 + D);
  std::vector<Real> A, P, F;
  for (int i = 0; i < kN; ++i) {
    const bool no_rotation = i % 5 == 3;  // exactly c I (and F = c I)
    const auto Q0 = no_rotation ? Eigen::Matrix<double, D, D>::Identity().eval()
                                : random_rotation<D>(rng);
    const auto la = spectrum<D>(i, -10, 10, rng);
    push<D>(A, Eigen::Matrix<double, D, D>(Q0 * la.asDiagonal() * Q0.transpose()));
    const auto lp = spectrum<D>(i, 0.1, 10, rng);  // kappa <= 100
    push<D>(P, Eigen::Matrix<double, D, D>(Q0 * lp.asDiagonal() * Q0.transpose()));
    const auto ls = spectrum<D>(i, 0.5, 5, rng);  // stretches, kappa <= 10
    const auto R0 = no_rotation ? Q0 : random_rotation<D>(rng);
    push<D>(F, Eigen::Matrix<double, D, D>(R0 * Q0 * ls.asDiagonal() * Q0.transpose()));
  }

  const std::size_t nm = std::size_t(kN) * D * D, nv = std::size_t(kN) * D;
  DeviceArray dA(nm), dP(nm), dF(nm), dl(nv), dQ(nm), dL(nm), dR(nm), dU(nm);
  GEOSPH_CUDA_CHECK(cudaMemcpy(dA.p, A.data(), nm * sizeof(Real), cudaMemcpyHostToDevice));
  GEOSPH_CUDA_CHECK(cudaMemcpy(dP.p, P.data(), nm * sizeof(Real), cudaMemcpyHostToDevice));
  GEOSPH_CUDA_CHECK(cudaMemcpy(dF.p, F.data(), nm * sizeof(Real), cudaMemcpyHostToDevice));
  const Io<D> dio{dA.p, dP.p, dF.p, dl.p, dQ.p, dL.p, dR.p, dU.p};
  constexpr int block = 128;
  math_kernel<D><<<(kN + block - 1) / block, block>>>(dio, kN);
  GEOSPH_CUDA_CHECK(cudaGetLastError());
  GEOSPH_CUDA_CHECK(cudaDeviceSynchronize());

  std::vector<Real> gl(nv), gQ(nm), gL(nm), gR(nm), gU(nm);
  GEOSPH_CUDA_CHECK(cudaMemcpy(gl.data(), dl.p, nv * sizeof(Real), cudaMemcpyDeviceToHost));
  GEOSPH_CUDA_CHECK(cudaMemcpy(gQ.data(), dQ.p, nm * sizeof(Real), cudaMemcpyDeviceToHost));
  GEOSPH_CUDA_CHECK(cudaMemcpy(gL.data(), dL.p, nm * sizeof(Real), cudaMemcpyDeviceToHost));
  GEOSPH_CUDA_CHECK(cudaMemcpy(gR.data(), dR.p, nm * sizeof(Real), cudaMemcpyDeviceToHost));
  GEOSPH_CUDA_CHECK(cudaMemcpy(gU.data(), dU.p, nm * sizeof(Real), cudaMemcpyDeviceToHost));

  std::vector<Real> hl(nv), hQ(nm), hL(nm), hR(nm), hU(nm);
  const Io<D> hio{A.data(), P.data(), F.data(), hl.data(), hQ.data(), hL.data(), hR.data(),
                  hU.data()};
  for (int i = 0; i < kN; ++i) run_one<D>(hio, i);

  const double tol = kTolEps * double(geosph::math::epsilon<Real>());
  double worst_l = 0, worst_q = 0, worst_rec = 0, worst_log = 0, worst_r = 0, worst_u = 0;
  int bitwise_equal = 0;
  for (int i = 0; i < kN; ++i) {
    const M<D> a = load<D>(A.data(), i);
    const M<D> Qg = load<D>(gQ.data(), i), Qh = load<D>(hQ.data(), i);
    V<D> lg, lh;
    for (int k = 0; k < D; ++k) lg(k) = gl[i * D + k], lh(k) = hl[i * D + k];
    const double na = std::fmax(double(a.norm()), 1e-300);
    // Eigenvalues, relative to ||A||.
    const double el = double((lg - lh).cwiseAbs().maxCoeff()) / na;
    worst_l = std::fmax(worst_l, el);
    ASSERT_LE(el, tol) << "matrix " << i << ": eigenvalues";
    // Eigenvectors (up to sign) where the eigenvalue is separated by >= 1e-2 ||A||.
    for (int k = 0; k < D; ++k) {
      if (gap_of<D>(lh, k) < 1e-2 * na) continue;
      const double e = std::fmin(double((Qg.col(k) - Qh.col(k)).norm()),
                                 double((Qg.col(k) + Qh.col(k)).norm()));
      worst_q = std::fmax(worst_q, e);
      ASSERT_LE(e, tol) << "matrix " << i << ": eigenvector " << k;
    }
    // The device decomposition itself reconstructs A: backward error <= 6 eps on the host
    // (sym_eig_test, 3.4 eps seen); FMA only removes roundings. 16 eps, evaluated in Real (the
    // check's own rounding is ~D eps).
    const double erec = double((Qg * lg.asDiagonal() * Qg.transpose() - a).norm()) / na;
    worst_rec = std::fmax(worst_rec, erec);
    ASSERT_LE(erec, 16 * double(geosph::math::epsilon<Real>())) << "matrix " << i
                                                                << ": device reconstruction";
    // log, relative to ||log P|| + 1.
    const M<D> Lg = load<D>(gL.data(), i), Lh = load<D>(hL.data(), i);
    const double elog = double((Lg - Lh).norm()) / (1 + double(Lh.norm()));
    worst_log = std::fmax(worst_log, elog);
    ASSERT_LE(elog, tol) << "matrix " << i << ": sym_log";
    // polar, R absolute (|R| = sqrt(D)), U relative.
    const M<D> Rg = load<D>(gR.data(), i), Rh = load<D>(hR.data(), i);
    const M<D> Ug = load<D>(gU.data(), i), Uh = load<D>(hU.data(), i);
    const double er = double((Rg - Rh).norm());
    const double eu = double((Ug - Uh).norm() / Uh.norm());
    worst_r = std::fmax(worst_r, er);
    worst_u = std::fmax(worst_u, eu);
    ASSERT_LE(er, tol) << "matrix " << i << ": polar R";
    ASSERT_LE(eu, tol) << "matrix " << i << ": polar U";
    bitwise_equal += (lg == lh && Qg == Qh && Lg == Lh && Rg == Rh && Ug == Uh) ? 1 : 0;
  }
  std::printf("[ accuracy ] %dD device vs host, in eps: eigenvalues %.3g, eigenvectors %.3g, "
              "device reconstruction %.3g, log %.3g, R %.3g, U %.3g; bitwise equal %d / %d\n",
              D, worst_l / (tol / kTolEps), worst_q / (tol / kTolEps),
              worst_rec / (tol / kTolEps), worst_log / (tol / kTolEps),
              worst_r / (tol / kTolEps), worst_u / (tol / kTolEps), bitwise_equal, kN);
}

}  // namespace

TEST(MathGpu, DeviceMatchesHost2D) { run_and_compare<2>(); }
TEST(MathGpu, DeviceMatchesHost3D) { run_and_compare<3>(); }
