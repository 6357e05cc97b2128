#pragma once
// Drivers of the particle-Laplacian assembly (laplacian.hpp), written once for every space and
// instantiated in laplacian_host.cpp (Serial, OpenMP) and laplacian_cuda.cu (Cuda).
// Passes: [local moment m_i] -> count entries per row (+ row pattern hash) -> exclusive scan ->
// fill (diagonal, off-diagonals without Dirichlet columns, lift, sort by column).
#include <stdexcept>
#include <string>

#include "geosph/core/exec/algorithms.hpp"
#include "geosph/core/exec/for_each.hpp"
#include "geosph/linalg/laplacian.hpp"
#include "geosph/linalg/laplacian_pair.hpp"

namespace geosph::linalg {

namespace detail {

template <class T>
void ensure(exec::Array<T>& a, exec::MemorySpace space, Index n, const char* label) {
  if (a.size() < n || a.space() != space) a = exec::Array<T>(space, n, label);
}

constexpr Index kDirichlet = Index(BoundaryKind::dirichlet);

/// Row-pattern hash: cheap, order-sensitive, only used to detect that the sparsity changed.
GEOSPH_HD inline std::uint32_t mix(std::uint32_t h, std::uint32_t v) {
  h ^= v + 0x9e3779b9u + (h << 6) + (h >> 2);
  return h;
}

}  // namespace detail

template <int D, class Space>
void assemble_laplacian(Space space, const LaplacianInputs<D>& in, PoissonSystem& out) {
  if (!in.neighbours) throw std::invalid_argument("geosph linalg: assemble_laplacian needs a neighbour list");
  const Index n = in.x.size();
  const auto& list = *in.neighbours;
  if (list.n != n || in.volume.size() != n || in.kappa.size() != n || in.kind.size() != n ||
      in.dirichlet_value.size() != n)
    throw std::invalid_argument("geosph linalg: assemble_laplacian: positions (" + std::to_string(n) +
                                "), volumes, kappa, boundary kinds, Dirichlet values and the neighbour list (" +
                                std::to_string(list.n) + " rows) must have one entry per particle");
  if (in.exchange.size() != 0 && in.exchange.size() != n)
    throw std::invalid_argument("geosph linalg: assemble_laplacian: the exchange coefficients need one entry per particle or none");
  const auto mem = Space::memory;
  auto& A = out.A;
  const Real eta2 = (in.eta_factor * in.kernel.h) * (in.eta_factor * in.kernel.h);
  const CubicSpline<D> w = in.kernel;
  const auto x = in.x;
  const auto V = in.volume;
  const auto kap = in.kappa;
  const auto kind = in.kind;
  const auto g = in.dirichlet_value;
  const auto ex = in.exchange;
  const bool has_exchange = ex.size() == n && n > 0;
  const auto off = list.offsets_view();
  const auto nb = list.indices_view();

  // ---- normalisation -----------------------------------------------------------------------
  Real nglobal = 1;
  out.lattice_factor = 1;
  const bool local = in.form == LaplacianForm::morris_local_normalised;
  if (in.form == LaplacianForm::morris_lattice_normalised) {
    if (!(in.spacing > 0))
      throw std::invalid_argument("geosph linalg: the morris_lattice_normalised Laplacian needs the particle spacing (> 0)");
    out.lattice_factor = lattice_second_moment<D>(w, in.spacing, in.eta_factor);
    nglobal = 1 / out.lattice_factor;
  }
  detail::ensure(out.moment, mem, local ? n : 0, "laplacian moment");
  auto m = out.moment.view();
  if (local) {
    exec::for_each(space, n, [=] GEOSPH_HD(Index i) {
      Real s = 0;
      for (Index k = off[i]; k < off[i + 1]; ++k) {
        const Index j = nb[k];
        const Real r2 = (x[i] - x[j]).squaredNorm();
        s += V[j] * pair_weight<D>(w, r2, eta2) * r2;
      }
      m[i] = s / Real(D);
    });
  }

  // ---- count ---------------------------------------------------------------------------------
  A.rows = RowPartition::serial(n);
  detail::ensure(A.row_nnz, mem, n, "laplacian row nnz");
  detail::ensure(A.offsets, mem, n + 1, "laplacian offsets");
  detail::ensure(A.row_ids, mem, n, "laplacian row ids");
  detail::ensure(out.hash_scratch, mem, n, "laplacian row hash");
  detail::ensure(out.flags, mem, n, "laplacian flags");
  auto& hash = out.hash_scratch;
  auto& changed = out.flags;
  const bool had_hash = out.row_hash.size() == n && out.row_hash.space() == mem && out.hash_valid;
  auto nnz = A.row_nnz.view();
  auto rid = A.row_ids.view();
  auto hv = exec::View<Index>{hash.data(), n};
  auto ch = exec::View<Index>{changed.data(), n};
  auto old = out.row_hash.view();
  const GlobalIndex first = A.rows.first;
  exec::for_each(space, n, [=] GEOSPH_HD(Index i) {
    Index c = 1;
    std::uint32_t h = detail::mix(0u, std::uint32_t(i));
    if (kind[i] != detail::kDirichlet)
      for (Index k = off[i]; k < off[i + 1]; ++k) {
        const Index j = nb[k];
        if (kind[j] != detail::kDirichlet) {
          ++c;
          h = detail::mix(h, std::uint32_t(j));
        }
      }
    nnz[i] = c;
    rid[i] = first + GlobalIndex(i);
    hv[i] = Index(h);
    ch[i] = had_hash ? Index(old[i] != Index(h)) : Index(1);
  });
  const bool pattern_changed = !had_hash || exec::count_nonzero(space, exec::View<const Index>(ch)) > 0;
  std::swap(out.row_hash, out.hash_scratch);

  // ---- scan ----------------------------------------------------------------------------------
  auto offs = A.offsets.view();
  const std::int64_t total = exec::exclusive_scan(space, exec::View<const Index>(nnz), exec::View<Index>{offs.ptr, n});
  if (total > std::int64_t(0x7fffffff))
    throw std::runtime_error("geosph linalg: the Poisson matrix has more than 2^31 entries (32-bit indices)");
  const Index tot = Index(total);
  exec::for_each(space, 1, [=] GEOSPH_HD(Index) { offs[n] = tot; });
  A.nnz = total;

  // ---- fill ----------------------------------------------------------------------------------
  detail::ensure(A.cols, mem, tot, "laplacian cols");
  detail::ensure(A.values, mem, tot, "laplacian values");
  detail::ensure(out.lift, mem, n, "laplacian lift");
  detail::ensure(out.source_scale, mem, n, "laplacian source scale");
  auto cols = A.cols.view();
  auto vals = A.values.view();
  auto lift = out.lift.view();
  auto scale = out.source_scale.view();
  exec::for_each(space, n, [=] GEOSPH_HD(Index i) {
    const Index row = offs[i];
    Index k = row + 1;
    Real diag = 0, l = 0;
    const bool dir_i = kind[i] == detail::kDirichlet;
    for (Index e = off[i]; e < off[i + 1]; ++e) {
      const Index j = nb[e];
      const Real r2 = (x[i] - x[j]).squaredNorm();
      const Real nij = local ? Real(2) / (m[i] + m[j]) : nglobal;
      const Real c = pair_coefficient(nij, V[i], V[j], kap[i], kap[j], pair_weight<D>(w, r2, eta2));
      diag += c;
      if (dir_i) continue;
      if (kind[j] == detail::kDirichlet) {
        l += c * g[j];
      } else {
        cols[k] = first + GlobalIndex(j);
        vals[k] = -c;
        ++k;
      }
    }
    cols[row] = first + GlobalIndex(i);
    if (dir_i) {
      if (!(diag > 0)) diag = 1;  // isolated Dirichlet particle: p_i = g_i still holds
      vals[row] = diag;
      lift[i] = diag * g[i];
      scale[i] = 0;
    } else {
      vals[row] = has_exchange ? diag + V[i] * ex[i] : diag;
      lift[i] = l;
      scale[i] = V[i];
    }
    sort_row(cols.ptr + row, vals.ptr + row, k - row);
  });
  // Dirichlet row count (for reports) through the backend's reduction.
  auto fl = exec::View<Index>{out.flags.data(), n};
  exec::for_each(space, n, [=] GEOSPH_HD(Index i) { fl[i] = Index(kind[i] == detail::kDirichlet); });
  out.dirichlet_rows = Index(exec::count_nonzero(space, exec::View<const Index>(fl)));
  out.hash_valid = true;
  ++A.revision;
  if (pattern_changed) ++A.structure_revision;
}

template <class Space>
void build_rhs(Space space, const PoissonSystem& sys, exec::View<const Real> f, exec::View<Real> b) {
  const Index n = sys.A.local_rows();
  if (f.size() != n || b.size() != n)
    throw std::invalid_argument("geosph linalg: build_rhs: f and b need one entry per row (" + std::to_string(n) + ")");
  const auto s = sys.source_scale.view();
  const auto l = sys.lift.view();
  exec::for_each(space, n, [=] GEOSPH_HD(Index i) { b[i] = -s[i] * f[i] + l[i]; });
}

}  // namespace geosph::linalg

#define GEOSPH_INSTANTIATE_LAPLACIAN(SPACE)                                                               \
  template void geosph::linalg::assemble_laplacian<2, SPACE>(SPACE, const geosph::linalg::LaplacianInputs<2>&, \
                                                             geosph::linalg::PoissonSystem&);             \
  template void geosph::linalg::assemble_laplacian<3, SPACE>(SPACE, const geosph::linalg::LaplacianInputs<3>&, \
                                                             geosph::linalg::PoissonSystem&);             \
  template void geosph::linalg::build_rhs<SPACE>(SPACE, const geosph::linalg::PoissonSystem&,              \
                                                 geosph::exec::View<const geosph::Real>, geosph::exec::View<geosph::Real>);
