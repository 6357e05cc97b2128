#pragma once
// Distributed-ready CSR matrices on a memory space (docs/linalg.md "Matrix type").
//
// A CsrMatrix holds the rows one process owns, with their *global* row ids and *global* column
// ids. With one rank (all that runs today) global == local and first_row == 0; the types keep the
// distinction so that a later MPI split only changes how the partition is filled, not the backends.
// Within a row, columns are sorted ascending (PETSc's and Eigen's CSR want that; hypre accepts it).
#include <cstdint>
#include <string>
#include <vector>

#include "geosph/core/exec/memory.hpp"
#include "geosph/core/types.hpp"

namespace geosph::linalg {

/// Global row/column id. 32 bits like hypre's HYPRE_BigInt and PETSc's PetscInt in the builds we
/// use (neither has 64-bit indices); widen together with those when a run needs > 2^31 unknowns.
using GlobalIndex = std::int32_t;

/// The contiguous block of global rows one rank owns: [first, first + local).
struct RowPartition {
  GlobalIndex first = 0;   // first owned global row
  Index local = 0;         // rows owned by this rank
  GlobalIndex global = 0;  // rows over all ranks
  int rank = 0, ranks = 1;
  GlobalIndex last() const { return first + local - 1; }  // hypre's inclusive upper bound
  static RowPartition serial(Index n) { return {0, n, GlobalIndex(n), 0, 1}; }
};

struct CsrMatrix {
  RowPartition rows;
  exec::Array<GlobalIndex> row_ids;  // global id of each owned row (local)
  exec::Array<Index> row_nnz;        // entries per row (local); hypre's IJ interface wants it
  exec::Array<Index> offsets;        // local + 1 entries: row i is [offsets[i], offsets[i+1])
  exec::Array<GlobalIndex> cols;     // global column ids, sorted within each row (capacity >= nnz)
  exec::Array<Real> values;          // (capacity >= nnz)
  std::int64_t nnz = 0;
  /// Bumped by every assembly: solvers can tell a new matrix from the one they set up with.
  std::uint64_t revision = 0;
  /// Bumped when the sparsity pattern changed (another neighbour list, other Dirichlet rows).
  std::uint64_t structure_revision = 0;

  exec::MemorySpace space() const { return offsets.space(); }
  std::size_t bytes() const {
    return exec::bytes_of(row_ids) + exec::bytes_of(row_nnz) + exec::bytes_of(offsets) + exec::bytes_of(cols) + exec::bytes_of(values);
  }
  Index local_rows() const { return rows.local; }
};

/// A copy of `a` in `space` (host for tests and the host backends, device for hypre on the GPU).
CsrMatrix copy_to(const CsrMatrix& a, exec::MemorySpace space);

/// One rank's part of a matrix assembled over its local particles (owned first, then ghosts;
/// docs/parallel.md "The PPE on ranks"): the first `owned` rows of `local` (a square matrix over
/// the local particles, columns = local indices, as assemble_laplacian gives on one rank), with
/// every column j renamed to `global_of_local[j]` and sorted within its row, and the row
/// partition `part` (part.local == owned). Host memory. The ghosts' rows, assembled over cut
/// neighbourhoods, are dropped; an owned row's columns are complete when the ghosts hold every
/// neighbour. Throws std::invalid_argument for sizes that do not fit.
CsrMatrix owned_rows(const CsrMatrix& local, Index owned, const std::vector<GlobalIndex>& global_of_local, const RowPartition& part);

/// Checks the invariants (sizes, offsets monotone, columns sorted and in range, diagonal present)
/// on a host copy; throws std::logic_error naming the first violation.
void validate(const CsrMatrix& a);

}  // namespace geosph::linalg
