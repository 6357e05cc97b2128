// Host-only parts of the assembly: names of the forms, the lattice moment, CSR copies and checks.
#include <algorithm>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "geosph/linalg/csr.hpp"
#include "geosph/linalg/laplacian.hpp"
#include "geosph/linalg/laplacian_pair.hpp"

namespace geosph::linalg {

const char* to_string(LaplacianForm f) {
  switch (f) {
    case LaplacianForm::morris: return "morris";
    case LaplacianForm::morris_lattice_normalised: return "morris_lattice_normalised";
    case LaplacianForm::morris_local_normalised: return "morris_local_normalised";
  }
  return "?";
}

LaplacianForm parse_laplacian_form(const std::string& name) {
  for (auto f : {LaplacianForm::morris, LaplacianForm::morris_lattice_normalised, LaplacianForm::morris_local_normalised})
    if (name == to_string(f)) return f;
  throw std::invalid_argument("geosph linalg: unknown Laplacian form '" + name +
                              "' (morris, morris_lattice_normalised, morris_local_normalised)");
}

template <int D>
Real lattice_second_moment(const CubicSpline<D>& w, Real d, Real eta_factor) {
  if (!(d > 0)) throw std::invalid_argument("geosph linalg: lattice spacing must be > 0");
  const Real eta2 = (eta_factor * w.h) * (eta_factor * w.h);
  const int reach = int(w.radius() / d) + 1;
  Real vol = 1;
  for (int k = 0; k < D; ++k) vol *= d;
  double s = 0;
  const int kz = D == 3 ? reach : 0;
  for (int a = -reach; a <= reach; ++a)
    for (int b = -reach; b <= reach; ++b)
      for (int c = -kz; c <= kz; ++c) {
        if (a == 0 && b == 0 && c == 0) continue;
        const Real r2 = d * d * Real(a * a + b * b + c * c);
        if (r2 >= w.radius() * w.radius()) continue;  // outside the support, as in the list
        s += vol * pair_weight<D>(w, r2, eta2) * r2;
      }
  return Real(s / D);
}
template Real lattice_second_moment<2>(const CubicSpline<2>&, Real, Real);
template Real lattice_second_moment<3>(const CubicSpline<3>&, Real, Real);

CsrMatrix copy_to(const CsrMatrix& a, exec::MemorySpace space) {
  CsrMatrix b;
  b.rows = a.rows;
  b.nnz = a.nnz;
  b.revision = a.revision;
  b.structure_revision = a.structure_revision;
  b.row_ids = exec::Array<GlobalIndex>(space, a.row_ids.size(), "csr row ids");
  exec::deep_copy(b.row_ids, a.row_ids);
  b.row_nnz = exec::Array<Index>(space, a.row_nnz.size(), "csr row nnz");
  exec::deep_copy(b.row_nnz, a.row_nnz);
  b.offsets = exec::Array<Index>(space, a.offsets.size(), "csr offsets");
  exec::deep_copy(b.offsets, a.offsets);
  b.cols = exec::Array<GlobalIndex>(space, a.cols.size(), "csr cols");
  exec::deep_copy(b.cols, a.cols);
  b.values = exec::Array<Real>(space, a.values.size(), "csr values");
  exec::deep_copy(b.values, a.values);
  return b;
}

CsrMatrix owned_rows(const CsrMatrix& local0, Index owned, const std::vector<GlobalIndex>& global_of_local, const RowPartition& part) {
  const CsrMatrix h = local0.space() == exec::MemorySpace::host ? CsrMatrix{} : copy_to(local0, exec::MemorySpace::host);
  const CsrMatrix& local = local0.space() == exec::MemorySpace::host ? local0 : h;
  const Index n = local.rows.local;
  if (owned < 0 || owned > n || part.local != owned || std::size_t(n) != global_of_local.size())
    throw std::invalid_argument("owned_rows: " + std::to_string(owned) + " owned rows of " + std::to_string(n) + ", a partition of " +
                                std::to_string(part.local) + " rows and " + std::to_string(global_of_local.size()) + " global ids");
  CsrMatrix out;
  out.rows = part;
  out.revision = local.revision;
  out.structure_revision = local.structure_revision;
  const std::int64_t nnz = owned > 0 ? local.offsets.host(owned) : 0;
  out.nnz = nnz;
  out.row_ids = exec::Array<GlobalIndex>(exec::MemorySpace::host, owned, "csr row ids");
  out.row_nnz = exec::Array<Index>(exec::MemorySpace::host, owned, "csr row nnz");
  out.offsets = exec::Array<Index>(exec::MemorySpace::host, owned + 1, "csr offsets");
  out.cols = exec::Array<GlobalIndex>(exec::MemorySpace::host, Index(nnz), "csr cols");
  out.values = exec::Array<Real>(exec::MemorySpace::host, Index(nnz), "csr values");
  std::vector<std::pair<GlobalIndex, Real>> row;
  for (Index i = 0; i < owned; ++i) {
    const Index b = local.offsets.host(i), e = local.offsets.host(i + 1);
    row.clear();
    for (Index k = b; k < e; ++k) {
      const GlobalIndex c = local.cols.host(k) - local.rows.first;  // the local index
      if (c < 0 || c >= n) throw std::invalid_argument("owned_rows: row " + std::to_string(i) + " has column " + std::to_string(c) + " outside the local set");
      row.emplace_back(global_of_local[std::size_t(c)], local.values.host(k));
    }
    std::sort(row.begin(), row.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    out.offsets.host(i) = b;
    for (std::size_t k = 0; k < row.size(); ++k) out.cols.host(b + Index(k)) = row[k].first, out.values.host(b + Index(k)) = row[k].second;
    out.row_ids.host(i) = part.first + GlobalIndex(i);
    out.row_nnz.host(i) = e - b;
  }
  out.offsets.host(owned) = Index(nnz);
  return out;
}

void validate(const CsrMatrix& a0) {
  const CsrMatrix h = a0.space() == exec::MemorySpace::host ? CsrMatrix{} : copy_to(a0, exec::MemorySpace::host);
  const CsrMatrix& a = a0.space() == exec::MemorySpace::host ? a0 : h;
  auto fail = [](const std::string& what) { throw std::logic_error("geosph linalg: invalid CSR matrix: " + what); };
  const Index n = a.rows.local;
  if (a.offsets.size() != n + 1 || a.row_ids.size() < n || a.row_nnz.size() < n) fail("array sizes do not match the rows");
  if (a.offsets.host(0) != 0 || a.offsets.host(n) != a.nnz) fail("offsets do not span [0, nnz)");
  if (a.cols.size() < a.nnz || a.values.size() < a.nnz) fail("cols/values shorter than nnz");
  for (Index i = 0; i < n; ++i) {
    const Index b = a.offsets.host(i), e = a.offsets.host(i + 1);
    const std::string row = "row " + std::to_string(i);
    if (e < b) fail(row + ": offsets decrease");
    if (a.row_nnz.host(i) != e - b) fail(row + ": row_nnz differs from the offsets");
    if (a.row_ids.host(i) != a.rows.first + i) fail(row + ": global row id is not first + i");
    bool diag = false;
    for (Index k = b; k < e; ++k) {
      const GlobalIndex c = a.cols.host(k);
      if (c < 0 || c >= a.rows.global) fail(row + ": column " + std::to_string(c) + " out of range");
      if (k > b && !(a.cols.host(k - 1) < c)) fail(row + ": columns not strictly increasing");
      diag = diag || c == a.rows.first + i;
    }
    if (!diag) fail(row + ": no diagonal entry");
  }
}

}  // namespace geosph::linalg
