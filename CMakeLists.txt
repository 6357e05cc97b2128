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

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(GeosphDependencies)

# ---- modules -------------------------------------------------------------------------------
add_subdirectory(core)
add_subdirectory(solid)
add_subdirectory(fluid)
add_subdirectory(linalg)
add_subdirectory(coupling)
add_subdirectory(apps)

if(GEOSPH_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(GEOSPH_BENCH)
  add_subdirectory(bench)
endif()

message(STATUS "geosph: real=${GEOSPH_REAL} cuda=${GEOSPH_HAVE_CUDA} petsc=${GEOSPH_HAVE_PETSC} hypre=${GEOSPH_HAVE_HYPRE}")
