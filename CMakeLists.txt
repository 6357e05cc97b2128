cmake_minimum_required(VERSION 3.24)
project(geosph VERSION 0.1.0 LANGUAGES C CXX)

# ---- options -------------------------------------------------------------------------------
set(GEOSPH_CUDA AUTO CACHE STRING "Build the CUDA backend: AUTO (when nvcc is found), ON or OFF")
option(GEOSPH_PETSC "Build the PETSc Poisson backend" ON)
option(GEOSPH_HYPRE "Build against hypre" ON)
option(GEOSPH_TESTS "Build the tests" ON)
option(GEOSPH_BENCH "Build the benchmarks" ON)
set(GEOSPH_REAL "double" CACHE STRING "Floating-point type of the physics: double or float")
set_property(CACHE GEOSPH_REAL PROPERTY STRINGS double float)
option(BUILD_SHARED_LIBS "Build the module libraries (geosph_core, ...) as shared libraries" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GNUInstallDirs)
# Shared module libraries: the installed geosph program finds them next to itself.
if(BUILD_SHARED_LIBS AND NOT DEFINED CMAKE_INSTALL_RPATH)
  file(RELATIVE_PATH _geosph_bin_to_lib ${CMAKE_INSTALL_FULL_BINDIR} ${CMAKE_INSTALL_FULL_LIBDIR})
  set(CMAKE_INSTALL_RPATH "$ORIGIN/${_geosph_bin_to_lib}")
endif()
include(GeosphDependencies)

# ---- modules -------------------------------------------------------------------------------
add_subdirectory(core)
add_subdirectory(parallel)
add_subdirectory(solid)
add_subdirectory(fluid)
add_subdirectory(linalg)
add_subdirectory(coupling)
add_subdirectory(scene)
add_subdirectory(apps)
# find_package(GeoSPH) / pkg-config geosph for other projects (docs/api/package.md).
include(GeosphInstall)

if(GEOSPH_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GEOSPH_BENCH)
  add_subdirectory(bench)
endif()
# The Python module geosph (python/, docs/api/python.md; option GEOSPH_PYTHON).
include(GeosphPython)

message(STATUS "geosph: real=${GEOSPH_REAL} cuda=${GEOSPH_HAVE_CUDA} petsc=${GEOSPH_HAVE_PETSC} hypre=${GEOSPH_HAVE_HYPRE}")
