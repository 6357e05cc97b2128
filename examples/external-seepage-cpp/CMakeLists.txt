# examples/external-seepage-cpp: a seepage model of one's own (a grid head solver) coupled to
# geosph's soil
# (docs/api/seepage.md). Build it against an installed geosph:
#   cmake -S examples/external-seepage-cpp -B build/external-seepage -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build/external-seepage && build/external-seepage/external_seepage
# (the package test, tests/package/run_package_test.cmake, does this against a fresh install).
cmake_minimum_required(VERSION 3.24)
# C as well: the static libraries link HDF5 and MPI, which CMake finds through the C compiler.
project(external_seepage LANGUAGES C CXX)

find_package(GeoSPH 0.1 REQUIRED COMPONENTS coupling)
add_executable(external_seepage main.cpp)
target_link_libraries(external_seepage PRIVATE GeoSPH::coupling)
