#!/usr/bin/env bash
# PETSc 3.22 built with CUDA (SM 90, no MPI: MPIUNI, shared libpetsc) against the CUDA hypre of
# scripts/build-hypre-cuda.sh, for the PPE assembled and solved in PETSc on the GPU (issue 19,
# "PETSc on the GPU path": MATAIJCUSPARSE, PCHYPRE with the device hypre). Two steps, because the
# GPU machine has no network:
#
#   scripts/build-petsc-cuda.sh fetch [DIR]
#       (here, with the Debian source registry) downloads petsc_3.22.5+dfsg1.orig.tar.xz from
#       Debian's trixie source package into DIR (default .devpkg/, git-ignored).
#
#   scripts/build-petsc-cuda.sh build TARBALL HYPRE_PREFIX PREFIX [--pack FILE.tar.xz]
#       (anywhere with CUDA 13, g++ >= 12, python3, LAPACK/BLAS: liblapack-dev) unpacks TARBALL,
#       applies the CUDA 13 fixes below, configures, builds with all cores, installs into PREFIX
#       (include/, lib/libpetsc.so, lib/pkgconfig/PETSc.pc); --pack also writes PREFIX as .tar.xz.
#
# The CUDA 13 fixes (PETSc 3.22 predates it):
#   1. CUDA 13 ships NVTX 3 only (header-only, include/nvtx3/): configure's CUDA check links
#      libnvToolsExt, which is gone, so the check fails ("--with-cuda-dir=... did not work");
#      the library is dropped from config/BuildSystem/config/packages/cuda.py's list, and
#   2. the NVTX log handler (src/sys/logging/handler/impls/nvtx/lognvtx.c) includes
#      <nvtx3/nvToolsExt.h> instead of <nvToolsExt.h>;
#   3. CCCL 3 (CUDA 13) removed thrust::unary_function and thrust::identity, which curand2.cu and
#      aijcusparse.cu use: the compatibility header of scripts/build-hypre-cuda.sh is forced into
#      every CUDA compile (CUDAPPFLAGS="-include FILE"), after -I CUDA/include/cccl: CUDA 13 keeps
#      CCCL there, and without it Debian's thrust 1.x (libthrust-dev, /usr/include/thrust, which
#      the host build uses) is found for some of PETSc's thrust includes, mixed with CCCL 3's;
#   4. cudaDeviceProp lost clockRate and memoryClockRate in CUDA 13: the three lines of the device
#      view (-device_view) that print them are dropped (src/sys/objects/device/impls/cupm/cupmdevice.cxx);
#   5. cuFFT 12 (CUDA 13) dropped CUFFT_INCOMPLETE_PARAMETER_LIST, CUFFT_PARSE_ERROR and
#      CUFFT_LICENSE_ERROR: their cases leave PetscCUFFTGetErrorName (src/sys/error/err.c);
#   6. CCCL 3 removed thrust/async: aijcusparse.cu includes <thrust/async/for_each.h> (which then
#      resolves to Debian's thrust 1.x and breaks the compile) and uses nothing of it: the include
#      and its unused PETSC_HAVE_THRUST_ASYNC define go.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
version=3.22.5
tarname=petsc_${version}+dfsg1.orig.tar.xz

usage() { sed -n '2,22p' "$0" | sed 's/^# \{0,1\}//'; exit 2; }

fetch() {
  local dir=${1:-$here/.devpkg}
  mkdir -p "$dir"
  if [[ -f $dir/$tarname ]]; then echo "build-petsc-cuda: $dir/$tarname already there"; return 0; fi
  if ! grep -rqs "deb-src" /etc/apt/sources.list.d/geosph-trixie-src.sources; then
    [[ $(id -u) == 0 ]] || { echo "build-petsc-cuda: need root to add the trixie deb-src entry" >&2; exit 1; }
    printf 'Types: deb-src\nURIs: http://deb.debian.org/debian\nSuites: trixie\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n' \
      > /etc/apt/sources.list.d/geosph-trixie-src.sources
    apt-get update -qq
  fi
  (cd "$dir" && apt-get source --download-only petsc/trixie || true)
  [[ -f $dir/$tarname ]] || { echo "build-petsc-cuda: apt-get source did not deliver $tarname" >&2; exit 1; }
  rm -f "$dir"/petsc_*.debian.tar.* "$dir"/petsc_*.dsc
  echo "build-petsc-cuda: fetched $dir/$tarname ($(du -h "$dir/$tarname" | cut -f1))"
}

patch_sources() {
  local src=$1 py=$1/config/BuildSystem/config/packages/cuda.py nvtx=$1/src/sys/logging/handler/impls/nvtx/lognvtx.c
  sed -i -e "s/\[\['libcudart.a','libnvToolsExt.a'\],/[['libcudart.a'],/" -e "s/\['cudart.lib','nvToolsExt.lib'\]\]/['cudart.lib']]/" "$py"
  sed -i 's|#include <nvToolsExt.h>|#include <nvtx3/nvToolsExt.h>|' "$nvtx"
  sed -i '/dprop_.clockRate)/d; /dprop_.memoryClockRate/d' "$src/src/sys/objects/device/impls/cupm/cupmdevice.cxx"
  local e
  for e in CUFFT_INCOMPLETE_PARAMETER_LIST CUFFT_PARSE_ERROR CUFFT_LICENSE_ERROR; do
    sed -i "/^  case $e:\$/{N;d}" "$src/src/sys/error/err.c"
  done
  ! grep -q "CUFFT_PARSE_ERROR" "$src/src/sys/error/err.c" || { echo "build-petsc-cuda: err.c not patched" >&2; exit 1; }
  local cus=$src/src/mat/impls/aij/seq/seqcusparse/aijcusparse.cu
  python3 - "$cus" <<'PY'
import sys
p = sys.argv[1]
s = open(p).read()
old = """#if PETSC_CPP_VERSION >= 14
  #define PETSC_HAVE_THRUST_ASYNC 1
  // thrust::for_each(thrust::cuda::par.on()) requires C++14
  #include <thrust/async/for_each.h>
#endif
"""
s = s.replace(old, "// (thrust/async is gone in CCCL 3, CUDA 13; nothing here used it: scripts/build-petsc-cuda.sh)\n", 1)
open(p, "w").write(s)
PY
  ! grep -q "include <thrust/async" "$cus" || { echo "build-petsc-cuda: $cus not patched" >&2; exit 1; }
  ! grep -q nvToolsExt.a "$py" || { echo "build-petsc-cuda: libnvToolsExt still in $py" >&2; exit 1; }
  ! grep -q ClockRate "$src/src/sys/objects/device/impls/cupm/cupmdevice.cxx" || { echo "build-petsc-cuda: cupmdevice.cxx not patched" >&2; exit 1; }
  grep -q '<nvtx3/nvToolsExt.h>' "$nvtx" || { echo "build-petsc-cuda: $nvtx not patched" >&2; exit 1; }
}

build() {
  local tarball=${1:?tarball} hypre=${2:?hypre prefix} prefix=${3:?prefix}; shift 3
  local pack=""
  while [[ $# -gt 0 ]]; do
    case $1 in
      --pack) pack=$2; shift 2 ;;
      *) usage ;;
    esac
  done
  tarball=$(readlink -f "$tarball"); hypre=$(readlink -f "$hypre"); mkdir -p "$prefix"; prefix=$(readlink -f "$prefix")
  [[ -f $hypre/lib/libHYPRE.so ]] || { echo "build-petsc-cuda: no $hypre/lib/libHYPRE.so (scripts/build-hypre-cuda.sh build)" >&2; exit 1; }
  local work=${PETSC_BUILD_WORK:-/tmp/geosph-petsc-cuda}
  rm -rf "$work" && mkdir -p "$work"
  tar -xJf "$tarball" -C "$work"
  local src; src=$(ls -d "$work"/petsc-*/ | head -1); src=${src%/}
  patch_sources "$src"
  "$here/scripts/build-hypre-cuda.sh" compat-header "$work/cccl3_compat.h"
  export PATH=/usr/local/cuda/bin:$PATH
  (cd "$src" && python3 ./configure --prefix="$prefix" PETSC_ARCH=arch-cuda \
     --with-mpi=0 --with-cuda=1 --with-cuda-dir=/usr/local/cuda --with-cuda-arch=90 \
     --with-hypre-dir="$hypre" --with-blaslapack-lib="-llapack -lblas" \
     --with-fc=0 --with-fortran-bindings=0 --with-debugging=0 --with-x=0 --with-shared-libraries=1 \
     --with-cxx-dialect=17 --with-cuda-dialect=17 COPTFLAGS=-O2 CXXOPTFLAGS=-O2 CUDAOPTFLAGS=-O2 \
     CUDAPPFLAGS="-I/usr/local/cuda/include/cccl -include $work/cccl3_compat.h")
  make -C "$src" PETSC_DIR="$src" PETSC_ARCH=arch-cuda MAKE_NP="$(nproc)" all
  make -C "$src" PETSC_DIR="$src" PETSC_ARCH=arch-cuda install
  echo "build-petsc-cuda: installed into $prefix"
  if [[ -n $pack ]]; then
    tar -C "$prefix" -cJf "$pack" include lib
    echo "build-petsc-cuda: packed $pack ($(du -h "$pack" | cut -f1))"
  fi
}

case ${1:-} in
  fetch) shift; fetch "$@" ;;
  build) shift; build "$@" ;;
  *) usage ;;
esac
