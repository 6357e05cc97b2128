# examples/drive-solid-cpp: geosph's solid driven from another program, with no case file
# (docs/api/scene.md). Build it against an installed geosph:
#   cmake -S examples/drive-solid-cpp -B build/drive-solid -DCMAKE_PREFIX_PATH=<prefix>
#   cmake --build build/drive-solid && build/drive-solid/drive_solid
# (the package test, tests/package/run_package_test.cmake, does this against a fresh install).
cmake_minimum_required(VERSION 3.24)
# C as well: the static libraries link HDF5 and MPI, which CMake finds through the C compiler.
project(drive_solid LANGUAGES C CXX)

find_package(GeoSPH 0.1 REQUIRED COMPONENTS scene)
add_executable(drive_solid main.cpp)
target_link_libraries(drive_solid PRIVATE GeoSPH::scene)
