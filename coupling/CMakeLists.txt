# geosph::coupling — the coupled time loop (include/geosph/coupling/coupled_stepper.hpp) and the
# seepage-model interface (seepage.hpp): the built-in u–w–p module or an external model.
file(GLOB GEOSPH_COUPLING_CXX CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(geosph_coupling ${GEOSPH_COUPLING_CXX})
if(GEOSPH_HAVE_CUDA)
  file(GLOB GEOSPH_COUPLING_CU CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cu)
  target_sources(geosph_coupling PRIVATE ${GEOSPH_COUPLING_CU})
endif()
add_library(geosph::coupling ALIAS geosph_coupling)
target_include_directories(geosph_coupling PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(geosph_coupling PUBLIC geosph::solid geosph::fluid geosph::linalg)
