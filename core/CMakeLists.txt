# geosph::core — execution spaces, small-tensor math, kernel, particles, neighbours, I/O, config.
# Each sub-folder of src/ is one sub-module; files are picked up by folder so that adding a file
# to a sub-module needs no edit here.
file(GLOB_RECURSE GEOSPH_CORE_CXX CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(geosph_core ${GEOSPH_CORE_CXX})
if(GEOSPH_HAVE_CUDA)
  file(GLOB_RECURSE GEOSPH_CORE_CU CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cu)
  target_sources(geosph_core PRIVATE ${GEOSPH_CORE_CU})
  target_link_libraries(geosph_core PUBLIC CUDA::cudart)
  set_target_properties(geosph_core PROPERTIES CUDA_SEPARABLE_COMPILATION OFF)
endif()
add_library(geosph::core ALIAS geosph_core)
target_include_directories(geosph_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(geosph_core
  PUBLIC geosph_options Eigen3::Eigen fmt::fmt OpenMP::OpenMP_CXX
  PRIVATE $<BUILD_INTERFACE:geosph_thrust>  # header-only, not part of the installed package
          tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json hdf5::hdf5)
target_include_directories(geosph_core PRIVATE $<BUILD_INTERFACE:${GEOSPH_XXHASH_INCLUDE_DIR}>)  # header-only xxHash
# The pass times name a pass by its file relative to the source tree (exec/pass_times.cpp).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/exec/pass_times.cpp PROPERTIES
  COMPILE_DEFINITIONS "GEOSPH_SOURCE_ROOT=\"${PROJECT_SOURCE_DIR}/\"")
