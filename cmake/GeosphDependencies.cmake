# Finds geosph's dependencies the standard way; a missing one stops configure with the Debian
# package that provides it.
include_guard(GLOBAL)

macro(geosph_require found what debian)
  if(NOT ${found})
    message(FATAL_ERROR "geosph needs ${what}: install the Debian package '${debian}' "
                        "(apt-get install ${debian}) or point CMAKE_PREFIX_PATH at it.")
  endif()
endmacro()

# ---- header/library dependencies ------------------------------------------------------------
# GEOSPH_DEPS_PREFIX: a folder made by scripts/device-pack (header-only Eigen, toml++, CLI11, fmt,
# nlohmann/json, GoogleTest sources and a static HDF5), for machines without a package registry.
set(GEOSPH_DEPS_PREFIX "" CACHE PATH "Vendored dependency prefix from scripts/device-pack")
if(GEOSPH_DEPS_PREFIX)
  include(GeosphVendoredDependencies)
else()
  find_package(Eigen3 3.3 CONFIG QUIET)
  geosph_require(Eigen3_FOUND "Eigen3" libeigen3-dev)
  find_package(fmt CONFIG QUIET)
  geosph_require(fmt_FOUND "fmt" libfmt-dev)
  find_package(tomlplusplus CONFIG QUIET)
  geosph_require(tomlplusplus_FOUND "toml++" libtomlplusplus-dev)
  find_package(CLI11 CONFIG QUIET)
  geosph_require(CLI11_FOUND "CLI11" libcli11-dev)
  find_package(nlohmann_json 3 CONFIG QUIET)
  geosph_require(nlohmann_json_FOUND "nlohmann/json" nlohmann-json3-dev)
  # xxHash, header-only (XXH_INLINE_ALL in core/src/io/checkpoint.cpp: the checkpoint's seal).
  find_path(GEOSPH_XXHASH_INCLUDE_DIR xxhash.h)
  geosph_require(GEOSPH_XXHASH_INCLUDE_DIR "xxHash (xxhash.h)" libxxhash-dev)
  set(HDF5_PREFER_PARALLEL OFF)
  find_package(HDF5 COMPONENTS C QUIET)
  geosph_require(HDF5_FOUND "HDF5 (C API)" libhdf5-dev)
  if(GEOSPH_TESTS)
    find_package(GTest QUIET)
    geosph_require(GTest_FOUND "GoogleTest" libgtest-dev)
  endif()
endif()
find_package(OpenMP REQUIRED COMPONENTS CXX)

# ---- CUDA (optional) ------------------------------------------------------------------------
set(GEOSPH_HAVE_CUDA OFF)
if(GEOSPH_CUDA STREQUAL "AUTO")
  include(CheckLanguage)
  check_language(CUDA)
  if(CMAKE_CUDA_COMPILER)
    set(GEOSPH_HAVE_CUDA ON)
  endif()
elseif(GEOSPH_CUDA)
  set(GEOSPH_HAVE_CUDA ON)
endif()
if(GEOSPH_HAVE_CUDA)
  if(NOT DEFINED CMAKE_CUDA_ARCHITECTURES)
    set(CMAKE_CUDA_ARCHITECTURES 90)
  endif()
  enable_language(CUDA)
  set(CMAKE_CUDA_STANDARD 17)
  set(CMAKE_CUDA_STANDARD_REQUIRED ON)
  find_package(CUDAToolkit REQUIRED)
endif()

# ---- Thrust/CCCL for sort, scan and reduce --------------------------------------------------
# CUDA build: the toolkit's CCCL (CUDA system on the device, OpenMP system on the host side).
# Host build: Debian's Thrust (OpenMP system). Never both in one build.
add_library(geosph_thrust INTERFACE)
if(GEOSPH_HAVE_CUDA)
  target_include_directories(geosph_thrust SYSTEM INTERFACE ${CUDAToolkit_INCLUDE_DIRS}/cccl)
  target_link_libraries(geosph_thrust INTERFACE CUDA::cudart)
else()
  find_path(GEOSPH_THRUST_INCLUDE thrust/version.h PATHS /usr/include)
  geosph_require(GEOSPH_THRUST_INCLUDE "Thrust (host OpenMP system)" libthrust-dev)
  target_include_directories(geosph_thrust SYSTEM INTERFACE ${GEOSPH_THRUST_INCLUDE})
  # No CUDA here: Thrust's "device" system is OpenMP, so nothing pulls in CUDA headers.
  target_compile_definitions(geosph_thrust INTERFACE THRUST_DEVICE_SYSTEM=THRUST_DEVICE_SYSTEM_OMP)
endif()
target_compile_definitions(geosph_thrust INTERFACE THRUST_HOST_SYSTEM=THRUST_HOST_SYSTEM_CPP)

# ---- PETSc and hypre (switchable) -----------------------------------------------------------
set(GEOSPH_HAVE_PETSC OFF)
# Debian's PETSc and hypre (and the CUDA hypre we build) use double scalars; a float build of
# geosph leaves the petsc and hypre Poisson backends out (eigen-cg remains, in float) rather than
# converting every PPE each step. docs/linalg.md.
if(GEOSPH_REAL STREQUAL "float" AND (GEOSPH_PETSC OR GEOSPH_HYPRE OR GEOSPH_HYPRE_CUDA_ROOT))
  message(STATUS "geosph: GEOSPH_REAL=float: the petsc and hypre Poisson backends are left out (their scalar is double)")
  set(GEOSPH_PETSC OFF)
  set(GEOSPH_HYPRE OFF)
  set(GEOSPH_HYPRE_CUDA_ROOT "")
endif()
if(GEOSPH_PETSC)
  find_package(PkgConfig QUIET)
  if(PkgConfig_FOUND)
    pkg_check_modules(PETSC QUIET IMPORTED_TARGET PETSc)
  endif()
  geosph_require(PETSC_FOUND "PETSc (pkg-config PETSc)" petsc-dev)
  set(GEOSPH_HAVE_PETSC ON)
endif()
set(GEOSPH_HAVE_HYPRE OFF)
set(GEOSPH_HYPRE_IS_CUDA OFF)
# A CUDA-built hypre (scripts/build-hypre-cuda.sh) for the GPU build: used when this points at its
# prefix, even where GEOSPH_HYPRE is OFF (the cuda preset). Where it is empty or lacks hypre, the
# CUDA build simply has no hypre backend (CI compiles the cuda preset without one).
set(GEOSPH_HYPRE_CUDA_ROOT "" CACHE PATH "Prefix of a CUDA-built hypre (include/HYPRE.h, lib/libHYPRE.so)")
if(GEOSPH_HYPRE_CUDA_ROOT)
  set(HYPRE_ROOT ${GEOSPH_HYPRE_CUDA_ROOT})
  find_package(GeosphHypre)
  if(HYPRE_FOUND AND HYPRE_USING_CUDA)
    set(GEOSPH_HAVE_HYPRE ON)
    set(GEOSPH_HYPRE_IS_CUDA ON)
    if(NOT GEOSPH_HAVE_CUDA)
      message(FATAL_ERROR "GEOSPH_HYPRE_CUDA_ROOT=${GEOSPH_HYPRE_CUDA_ROOT} is a CUDA-built hypre: configure with GEOSPH_CUDA=ON (preset cuda)")
    endif()
    message(STATUS "geosph: CUDA-built hypre ${HYPRE_VERSION} from ${GEOSPH_HYPRE_CUDA_ROOT}")
  elseif(HYPRE_FOUND)
    message(WARNING "GEOSPH_HYPRE_CUDA_ROOT=${GEOSPH_HYPRE_CUDA_ROOT}: hypre ${HYPRE_VERSION} there is not CUDA-built; not used")
  else()
    message(WARNING "GEOSPH_HYPRE_CUDA_ROOT=${GEOSPH_HYPRE_CUDA_ROOT} holds no hypre (include/HYPRE.h, lib/libHYPRE.so); the hypre backend is left out")
  endif()
elseif(GEOSPH_HYPRE)
  find_package(GeosphHypre)
  geosph_require(HYPRE_FOUND "hypre" libhypre-dev)
  set(GEOSPH_HAVE_HYPRE ON)
endif()
# A CUDA-built PETSc (scripts/build-petsc-cuda.sh: MPIUNI, CUDA, built against the CUDA hypre
# above) for the GPU build: the petsc backend then assembles and solves in device memory
# (docs/linalg.md, "PETSc with CUDA"). Needs GEOSPH_CUDA and GEOSPH_HYPRE_CUDA_ROOT (the hypre it
# was built with: one libHYPRE in the process).
set(GEOSPH_PETSC_CUDA_ROOT "" CACHE PATH "Prefix of a CUDA-built PETSc (include/petscksp.h, lib/libpetsc.so)")
set(GEOSPH_PETSC_IS_CUDA OFF)
if(GEOSPH_PETSC_CUDA_ROOT)
  if(NOT GEOSPH_HAVE_CUDA OR NOT GEOSPH_HYPRE_IS_CUDA)
    message(FATAL_ERROR "GEOSPH_PETSC_CUDA_ROOT needs the cuda preset and GEOSPH_HYPRE_CUDA_ROOT (the CUDA hypre it was built with)")
  endif()
  if(GEOSPH_HAVE_PETSC)
    message(FATAL_ERROR "GEOSPH_PETSC_CUDA_ROOT and GEOSPH_PETSC (Debian's PETSc) exclude each other")
  endif()
  find_path(GEOSPH_PETSC_CUDA_INCLUDE petscksp.h PATHS ${GEOSPH_PETSC_CUDA_ROOT}/include NO_DEFAULT_PATH)
  find_library(GEOSPH_PETSC_CUDA_LIBRARY petsc PATHS ${GEOSPH_PETSC_CUDA_ROOT}/lib NO_DEFAULT_PATH)
  if(NOT GEOSPH_PETSC_CUDA_INCLUDE OR NOT GEOSPH_PETSC_CUDA_LIBRARY)
    message(FATAL_ERROR "GEOSPH_PETSC_CUDA_ROOT=${GEOSPH_PETSC_CUDA_ROOT} holds no PETSc (include/petscksp.h, lib/libpetsc.so)")
  endif()
  add_library(PkgConfig::PETSC INTERFACE IMPORTED)  # (the name linalg links, as for Debian's)
  set_target_properties(PkgConfig::PETSC PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${GEOSPH_PETSC_CUDA_INCLUDE}
                        INTERFACE_LINK_LIBRARIES "${GEOSPH_PETSC_CUDA_LIBRARY};HYPRE::HYPRE")
  set(PETSC_VERSION "CUDA-built, ${GEOSPH_PETSC_CUDA_ROOT}")
  set(PETSC_LINK_LIBRARIES ${GEOSPH_PETSC_CUDA_LIBRARY})
  set(GEOSPH_HAVE_PETSC ON)
  set(GEOSPH_PETSC_IS_CUDA ON)
  message(STATUS "geosph: CUDA-built PETSc from ${GEOSPH_PETSC_CUDA_ROOT}")
endif()
# Debian's PETSc and hypre are MPI-built: their headers include mpi.h.
if((GEOSPH_HAVE_PETSC AND NOT GEOSPH_PETSC_IS_CUDA) OR (GEOSPH_HAVE_HYPRE AND NOT GEOSPH_HYPRE_IS_CUDA))
  find_package(MPI COMPONENTS C QUIET)
  geosph_require(MPI_C_FOUND "MPI (C)" libopenmpi-dev)
endif()

# ---- common compile settings ----------------------------------------------------------------
add_library(geosph_options INTERFACE)
if(GEOSPH_REAL STREQUAL "float")
  target_compile_definitions(geosph_options INTERFACE GEOSPH_REAL_FLOAT=1)
elseif(NOT GEOSPH_REAL STREQUAL "double")
  message(FATAL_ERROR "GEOSPH_REAL must be double or float, not '${GEOSPH_REAL}'")
endif()
if(GEOSPH_HAVE_CUDA)
  target_compile_definitions(geosph_options INTERFACE GEOSPH_HAVE_CUDA=1)
  # Eigen fixed-size types in device code: relaxed constexpr, and the defaulted-member warnings
  # (harmless, see docs/dependencies) silenced. -lineinfo: source lines for Nsight Compute's
  # per-line stall samples (line tables only: the same machine code).
  target_compile_options(geosph_options INTERFACE
    $<$<COMPILE_LANGUAGE:CUDA>:--expt-relaxed-constexpr --extended-lambda -lineinfo -Xcudafe=--diag_suppress=20012 -Xcudafe=--diag_suppress=20011 -Xcudafe=--diag_suppress=20014>)
endif()
# geosph's own warnings: not passed on to projects that use the installed package.
target_compile_options(geosph_options INTERFACE
  $<BUILD_INTERFACE:$<$<COMPILE_LANGUAGE:CXX>:-Wall -Wextra -Wno-unused-parameter>>)
