// Host PPE adapter: Morris Laplacian with Dirichlet elimination, Eigen CG + incomplete Cholesky.
#include "geosph/fluid/ppe_adapter.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/IterativeLinearSolvers>
#include <Eigen/SparseCore>

namespace geosph::fluid {

template <int D>
Real lattice_second_moment(const CubicSpline<D>& w, Real d, Real eta2) {
  const int reach = int(std::ceil(w.radius() / d)) + 1;
  double sum = 0;
  const double vol = std::pow(double(d), D);
  if constexpr (D == 2) {
    for (int a = -reach; a <= reach; ++a)
      for (int b = -reach; b <= reach; ++b) {
        if (a == 0 && b == 0) continue;
        const double r2 = double(d) * d * (a * a + b * b);
        sum += vol * morris_weight<D>(w, Real(r2), eta2) * r2;
      }
  } else {
    for (int a = -reach; a <= reach; ++a)
      for (int b = -reach; b <= reach; ++b)
        for (int c = -reach; c <= reach; ++c) {
          if (a == 0 && b == 0 && c == 0) continue;
          const double r2 = double(d) * d * (a * a + b * b + c * c);
          sum += vol * morris_weight<D>(w, Real(r2), eta2) * r2;
        }
  }
  return Real(sum / D);
}

template <int D>
PpeReport solve_ppe_host(const PpeHostProblem<D>& P, const PpeOptions& opts, Real* p) {
  PpeReport rep;
  std::vector<Index> unknown(std::size_t(P.n), -1);
  Index nu = 0;
  for (Index i = 0; i < P.n; ++i) {
    if (P.kind[i] == 0) unknown[std::size_t(i)] = nu++;
    else if (P.kind[i] == 1) ++rep.dirichlet;
  }
  rep.unknowns = nu;
  for (Index i = 0; i < P.n; ++i) p[i] = P.kind[i] == 1 ? P.value[i] : (P.kind[i] == 2 ? Real(0) : p[i]);
  if (nu == 0) {
    rep.converged = true;
    return rep;
  }
  // Rows scaled by V_i: A = -V_i L (symmetric positive definite once a Dirichlet particle is
  // connected), b = -V_i f + Dirichlet lift.
  std::vector<Eigen::Triplet<double>> trip;
  trip.reserve(std::size_t(P.offsets[P.n]) + std::size_t(nu));
  Eigen::VectorXd b = Eigen::VectorXd::Zero(nu), x0(nu);
  for (Index i = 0; i < P.n; ++i) {
    const Index r = unknown[std::size_t(i)];
    if (r < 0) continue;
    double diag = 0;
    for (Index k = P.offsets[i]; k < P.offsets[i + 1]; ++k) {
      const Index j = P.indices[k];
      if (j == i || P.kind[j] == 2) continue;
      const Real r2 = (P.x[i] - P.x[j]).squaredNorm();
      if (r2 >= P.w.radius() * P.w.radius()) continue;
      const double c = double(P.norm) * P.V[i] * P.V[j] * (P.K[i] + P.K[j]) * morris_weight<D>(P.w, r2, P.eta2);
      diag += c;
      if (P.kind[j] == 1) b[r] += c * P.value[j];
      else trip.emplace_back(r, unknown[std::size_t(j)], -c);
    }
    trip.emplace_back(r, r, diag > 0 ? diag : 1.0);  // an isolated wet particle: p stays as given
    b[r] += -double(P.V[i]) * P.f[i];
    x0[r] = p[i];
  }
  Eigen::SparseMatrix<double> A(nu, nu);
  A.setFromTriplets(trip.begin(), trip.end());
  Eigen::ConjugateGradient<Eigen::SparseMatrix<double>, Eigen::Lower | Eigen::Upper,
                           Eigen::IncompleteCholesky<double>> cg;
  cg.setTolerance(opts.rtol);
  cg.setMaxIterations(opts.max_iterations);
  cg.compute(A);
  if (cg.info() != Eigen::Success) throw std::runtime_error("PPE: incomplete Cholesky failed (matrix not SPD?)");
  Eigen::VectorXd sol = cg.solveWithGuess(b, x0);
  rep.iterations = int(cg.iterations());
  rep.relative_residual = cg.error();
  rep.converged = cg.info() == Eigen::Success && sol.allFinite();
  if (!sol.allFinite())
    throw std::runtime_error("PPE: non-finite solution after " + std::to_string(rep.iterations) + " iterations");
  for (Index i = 0; i < P.n; ++i)
    if (unknown[std::size_t(i)] >= 0) p[i] = Real(sol[unknown[std::size_t(i)]]);
  return rep;
}

template Real lattice_second_moment<2>(const CubicSpline<2>&, Real, Real);
template Real lattice_second_moment<3>(const CubicSpline<3>&, Real, Real);
template PpeReport solve_ppe_host<2>(const PpeHostProblem<2>&, const PpeOptions&, Real*);
template PpeReport solve_ppe_host<3>(const PpeHostProblem<3>&, const PpeOptions&, Real*);

}  // namespace geosph::fluid
