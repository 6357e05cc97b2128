#!/usr/bin/env bash
# hypre 2.32.0 built with CUDA (SM 90, no MPI, shared libHYPRE) for geosph's `hypre` Poisson
# backend in device memory. Two steps, because the GPU machine has no network:
#
#   scripts/build-hypre-cuda.sh fetch [DIR]
#       (here, with the Debian source registry) downloads hypre_2.32.0.orig.tar.gz from Debian's
#       trixie source package (apt-get source --download-only hypre=2.32.0-4) into DIR
#       (default .devpkg/, git-ignored).
#
#   scripts/build-hypre-cuda.sh build TARBALL PREFIX [--pack FILE.tar.xz] [--configure-only]
#       (anywhere with CUDA 13, CMake >= 3.21, g++ >= 12; e.g. the GPU machine) unpacks TARBALL,
#       applies the CUDA 13 fixes of ../shared/docs/gpu-and-performance.md, builds with all cores
#       and installs into PREFIX (include/, lib/libHYPRE.so); --pack also writes PREFIX as .tar.xz.
#
# The CUDA 13 fixes (hypre 2.32.0 predates CCCL 3):
#   1. a compatibility header forced into every CUDA compile (CMAKE_CUDA_FLAGS="-include FILE")
#      defining what CCCL 3 removed from namespace thrust: unary_function, binary_function,
#      identity<T> (and identity<void>), not1 (whose wrapper holds the predicate `mutable`:
#      hypre's predicates have a non-const operator());
#   2. make_reverse_iterator( qualified as thrust::make_reverse_iterator( in
#      IJ_mv/IJVector_parcsr_device.c and IJ_mv/IJMatrix_parcsr_device.c;
#   3. the two cudaMemPrefetchAsync calls of utilities/memory.c in the CUDA 13 form
#      cudaMemPrefetchAsync(ptr, size, cudaMemLocation{type, id}, 0 /*flags*/, stream).
# Then geosph: cmake --preset cuda -DGEOSPH_HYPRE_CUDA_ROOT=PREFIX (see docs/linalg.md).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
version=2.32.0
debver=2.32.0-4

usage() { sed -n '2,20p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }

fetch() {
  local dir=${1:-$here/.devpkg}
  mkdir -p "$dir"
  local tarball=$dir/hypre_$version.orig.tar.gz
  if [[ -f $tarball ]]; then echo "build-hypre-cuda: $tarball already there"; return 0; fi
  if ! grep -rqs "Suites: trixie" /etc/apt/sources.list.d/ || ! grep -rqs "deb-src" /etc/apt/sources.list.d/geosph-trixie-src.sources; then
    [[ $(id -u) == 0 ]] || { echo "build-hypre-cuda: need root to add the trixie deb-src entry" >&2; exit 1; }
    printf 'Types: deb-src\nURIs: http://deb.debian.org/debian\nSuites: trixie\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
      > /etc/apt/sources.list.d/geosph-trixie-src.sources
    apt-get update -qq
  fi
  # The Debian diff may fail to download; the orig tarball is all that is needed.
  (cd "$dir" && apt-get source --download-only "hypre=$debver" || true)
  [[ -f $tarball ]] || { echo "build-hypre-cuda: apt-get source did not deliver $tarball" >&2; exit 1; }
  rm -f "$dir"/hypre_"$debver".debian.tar.* "$dir"/hypre_"$debver".dsc
  echo "build-hypre-cuda: fetched $tarball ($(du -h "$tarball" | cut -f1))"
}

compat_header() {
  cat > "$1" <<'EOF'
// Forced into every CUDA compile of hypre 2.32.0 (scripts/build-hypre-cuda.sh): what CCCL 3
// (CUDA 13) removed from namespace thrust and hypre still uses.
#pragma once
#include <thrust/functional.h>
#include <thrust/iterator/reverse_iterator.h>
namespace thrust {
template <class Arg, class Result>
struct unary_function { using argument_type = Arg; using result_type = Result; };
template <class Arg1, class Arg2, class Result>
struct binary_function { using first_argument_type = Arg1; using second_argument_type = Arg2; using result_type = Result; };
template <class T = void>
struct identity {
  using argument_type = T; using result_type = T;
  __host__ __device__ const T& operator()(const T& x) const { return x; }
};
template <>
struct identity<void> {
  template <class T>
  __host__ __device__ T&& operator()(T&& x) const { return static_cast<T&&>(x); }
};
template <class Pred>
struct unary_negate {
  mutable Pred pred;  // hypre's predicates have a non-const operator()
  __host__ __device__ explicit unary_negate(const Pred& p) : pred(p) {}
  template <class T>
  __host__ __device__ bool operator()(const T& x) const { return !pred(x); }
};
template <class Pred>
__host__ __device__ unary_negate<Pred> not1(const Pred& p) { return unary_negate<Pred>(p); }
}  // namespace thrust
EOF
}

patch_sources() {
  local src=$1
  for f in IJ_mv/IJVector_parcsr_device.c IJ_mv/IJMatrix_parcsr_device.c; do
    [[ -f $src/$f ]] || { echo "build-hypre-cuda: $src/$f missing (not hypre $version?)" >&2; exit 1; }
    # Qualify the unqualified calls only (idempotent).
    sed -i -E 's/([^:_[:alnum:]])make_reverse_iterator\(/\1thrust::make_reverse_iterator(/g' "$src/$f"
  done
  local mem=$src/utilities/memory.c
  # CUDA 13: cudaMemPrefetchAsync(ptr, size, cudaMemLocation location, unsigned flags, stream).
  # hypre 2.32.0 passes a device id (or cudaCpuDeviceId) as the third argument, the stream as the
  # fourth (on the next line). Idempotent: the rewritten form no longer matches.
  sed -i \
    -e 's/cudaMemPrefetchAsync(ptr, size, hypre_HandleDevice(hypre_handle()),/cudaMemPrefetchAsync(ptr, size, cudaMemLocation{cudaMemLocationTypeDevice, hypre_HandleDevice(hypre_handle())}, 0 \/*flags*\/,/' \
    -e 's/cudaMemPrefetchAsync(ptr, size, cudaCpuDeviceId,/cudaMemPrefetchAsync(ptr, size, cudaMemLocation{cudaMemLocationTypeHost, 0}, 0 \/*flags*\/,/' "$mem"
  local n
  n=$(grep -c 'cudaMemPrefetchAsync(ptr, size, cudaMemLocation{' "$mem" || true)
  [[ $n == 2 ]] || { echo "build-hypre-cuda: expected 2 rewritten cudaMemPrefetchAsync calls in $mem, found $n" >&2; exit 1; }
  if grep -n 'make_reverse_iterator(' "$src"/IJ_mv/IJVector_parcsr_device.c "$src"/IJ_mv/IJMatrix_parcsr_device.c | grep -v 'thrust::make_reverse_iterator(' ; then
    echo "build-hypre-cuda: unqualified make_reverse_iterator left" >&2; exit 1
  fi
}

build() {
  local tarball=${1:?tarball}; local prefix=${2:?prefix}; shift 2
  local pack="" configure_only=0
  while [[ $# -gt 0 ]]; do
    case $1 in
      --pack) pack=$2; shift 2 ;;
      --configure-only) configure_only=1; shift ;;
      *) usage ;;
    esac
  done
  tarball=$(readlink -f "$tarball"); mkdir -p "$prefix"; prefix=$(readlink -f "$prefix")
  local work=${HYPRE_BUILD_WORK:-/tmp/geosph-hypre-cuda}
  rm -rf "$work" && mkdir -p "$work"
  tar -xzf "$tarball" -C "$work"
  local top; top=$(find "$work" -maxdepth 1 -mindepth 1 -type d | head -1)
  local src=$top/src
  [[ -f $src/CMakeLists.txt ]] || { echo "build-hypre-cuda: no src/CMakeLists.txt in $tarball" >&2; exit 1; }
  patch_sources "$src"
  compat_header "$work/hypre_cccl3_compat.h"
  export PATH=/usr/local/cuda/bin:$PATH
  local jobs; jobs=$(nproc)
  cmake -S "$src" -B "$work/build" -G "$(command -v ninja >/dev/null && echo Ninja || echo 'Unix Makefiles')" \
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_INSTALL_PREFIX="$prefix" \
    -DHYPRE_WITH_CUDA=ON -DHYPRE_CUDA_SM=90 -DHYPRE_SHARED=ON -DHYPRE_WITH_MPI=OFF \
    -DCMAKE_CXX_STANDARD=17 -DCMAKE_CUDA_STANDARD=17 \
    -DCMAKE_CUDA_FLAGS="-include $work/hypre_cccl3_compat.h" \
    -DCMAKE_POLICY_VERSION_MINIMUM=3.5
  if [[ $configure_only == 1 ]]; then echo "build-hypre-cuda: configured in $work/build"; return 0; fi
  cmake --build "$work/build" -j"$jobs"
  cmake --install "$work/build"
  [[ -f $prefix/lib/libHYPRE.so ]] || ls "$prefix"/lib*/libHYPRE* >/dev/null
  echo "build-hypre-cuda: installed into $prefix"
  if [[ -n $pack ]]; then
    mkdir -p "$(dirname "$pack")"
    tar -C "$prefix" -cJf "$pack" .
    echo "build-hypre-cuda: packed $pack ($(du -h "$pack" | cut -f1))"
  fi
}

case ${1:-} in
  fetch) shift; fetch "$@" ;;
  build) shift; build "$@" ;;
  compat-header) shift; compat_header "${1:?file}" ;;  # (scripts/build-petsc-cuda.sh forces it into PETSc's CUDA compiles too)
  *) usage ;;
esac
