# Dependencies from a prefix made by scripts/device-pack (used on the GPU machine, which has no
# package registry). Provides the same target names as the Debian packages' CMake configs.
set(_p ${GEOSPH_DEPS_PREFIX})
foreach(_h eigen3/Eigen/Core toml++/toml.h CLI/CLI.hpp fmt/format.h nlohmann/json.hpp hdf5.h xxhash.h)
  if(NOT EXISTS ${_p}/include/${_h})
    message(FATAL_ERROR "GEOSPH_DEPS_PREFIX=${_p} lacks include/${_h}: rerun scripts/device-pack")
  endif()
endforeach()

add_library(Eigen3::Eigen INTERFACE IMPORTED)
set_target_properties(Eigen3::Eigen PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${_p}/include/eigen3)
add_library(tomlplusplus::tomlplusplus INTERFACE IMPORTED)
set_target_properties(tomlplusplus::tomlplusplus PROPERTIES
  INTERFACE_INCLUDE_DIRECTORIES ${_p}/include INTERFACE_COMPILE_DEFINITIONS TOML_HEADER_ONLY=1)
add_library(fmt::fmt INTERFACE IMPORTED)
set_target_properties(fmt::fmt PROPERTIES
  INTERFACE_INCLUDE_DIRECTORIES ${_p}/include INTERFACE_COMPILE_DEFINITIONS FMT_HEADER_ONLY=1)
add_library(CLI11::CLI11 INTERFACE IMPORTED)
set_target_properties(CLI11::CLI11 PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${_p}/include)
add_library(nlohmann_json::nlohmann_json INTERFACE IMPORTED)
set_target_properties(nlohmann_json::nlohmann_json PROPERTIES INTERFACE_INCLUDE_DIRECTORIES ${_p}/include)
find_library(_hdf5 NAMES hdf5 libhdf5.a PATHS ${_p}/lib NO_DEFAULT_PATH REQUIRED)
add_library(hdf5::hdf5 STATIC IMPORTED)
set_target_properties(hdf5::hdf5 PROPERTIES IMPORTED_LOCATION ${_hdf5}
  INTERFACE_INCLUDE_DIRECTORIES ${_p}/include INTERFACE_LINK_LIBRARIES "dl;m")
set(HDF5_FOUND ON)
set(GEOSPH_XXHASH_INCLUDE_DIR ${_p}/include)
if(GEOSPH_TESTS)
  set(INSTALL_GTEST OFF CACHE BOOL "" FORCE)
  set(BUILD_GMOCK OFF CACHE BOOL "" FORCE)
  add_subdirectory(${_p}/gtest-src ${CMAKE_BINARY_DIR}/_deps/googletest EXCLUDE_FROM_ALL)
  # googletest 1.12 defines the GTest:: aliases itself.
  if(NOT TARGET GTest::gtest_main)
    add_library(GTest::gtest_main ALIAS gtest_main)
  endif()
endif()
