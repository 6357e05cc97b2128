# geosph::fluid — u–w–p pore water (method.md §6): pointwise physics (header-only GEOSPH_HD
# functions in include/geosph/fluid/uwp.hpp), drivers per space (src/water_*), and the host PPE
# set-up (src/ppe.cpp); the PPE itself is assembled and solved by linalg.
file(GLOB GEOSPH_FLUID_CXX CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(geosph_fluid ${GEOSPH_FLUID_CXX})
if(GEOSPH_HAVE_CUDA)
  file(GLOB GEOSPH_FLUID_CU CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cu)
  target_sources(geosph_fluid PRIVATE ${GEOSPH_FLUID_CU})
endif()
add_library(geosph::fluid ALIAS geosph_fluid)
target_include_directories(geosph_fluid PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(geosph_fluid PUBLIC geosph::core geosph::linalg)
