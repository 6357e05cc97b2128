# A project that uses an installed geosph (tests/package/run_package_test.cmake builds it against
# a fresh install, with no access to geosph's source tree). Also the example consumer of
# docs/api/package.md.
cmake_minimum_required(VERSION 3.24)
# C as well: the static libraries link HDF5 and MPI, which CMake finds through the C compiler.
project(geosph_consumer LANGUAGES C CXX)

find_package(GeoSPH 0.1 REQUIRED COMPONENTS core solid fluid linalg coupling)
foreach(t GeoSPH::core GeoSPH::solid GeoSPH::fluid GeoSPH::linalg GeoSPH::coupling)
  if(NOT TARGET ${t})
    message(FATAL_ERROR "find_package(GeoSPH) did not define ${t}")
  endif()
endforeach()
message(STATUS "GeoSPH ${GeoSPH_VERSION} from ${GeoSPH_DIR} (real=${GeoSPH_REAL} cuda=${GeoSPH_HAVE_CUDA} shared=${GeoSPH_SHARED_LIBS})")

add_executable(geosph_consumer consumer.cpp)
# coupling: the external seepage model (part 4 of consumer.cpp); it brings solid, fluid, linalg.
target_link_libraries(geosph_consumer PRIVATE GeoSPH::coupling)
