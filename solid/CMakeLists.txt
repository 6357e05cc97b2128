# geosph::solid — mixed TL/UL SPH solid: constitutive laws (header-only GEOSPH_HD functions),
# corrected operators and the neighbour-pass drivers. Sources under src/ are picked up by folder.
file(GLOB_RECURSE GEOSPH_SOLID_CXX CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
if(GEOSPH_SOLID_CXX)
  add_library(geosph_solid ${GEOSPH_SOLID_CXX})
  if(GEOSPH_HAVE_CUDA)
    file(GLOB_RECURSE GEOSPH_SOLID_CU CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cu)
    target_sources(geosph_solid PRIVATE ${GEOSPH_SOLID_CU})
  endif()
  target_include_directories(geosph_solid PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  target_link_libraries(geosph_solid PUBLIC geosph::core)
  # Register hints of the CUDA passes (solid/src/tl/tl_solid_impl.hpp), e.g. "UPDATE=2" or
  # "GATHER=3;FORCE=2;UPDATE=2": variants to time against the defaults on the GPU machine
  # (scripts/device-prebuild VARIANTS, scripts/device-profile); only this library recompiles.
  set(GEOSPH_SOLID_REGISTER_HINTS "" CACHE STRING "CUDA register hints of the solid's passes, NAME=BLOCKS;...")
  foreach(hint IN LISTS GEOSPH_SOLID_REGISTER_HINTS)
    target_compile_definitions(geosph_solid PRIVATE GEOSPH_MIN_BLOCKS_${hint})
  endforeach()
else()
  add_library(geosph_solid INTERFACE)
  target_include_directories(geosph_solid INTERFACE
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
  target_link_libraries(geosph_solid INTERFACE geosph::core)
endif()
add_library(geosph::solid ALIAS geosph_solid)
