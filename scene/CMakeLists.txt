# geosph::scene — a case as data and the builders that turn it into a run: the case description
# (include/geosph/scene/case_spec.hpp, what a case file says, as typed structs, and read_case, the
# TOML reader that fills it), the solid and coupled soil-water cases built from it (particle kinds,
# materials, initial stress and velocities, supports, loads, the geostatic stage and the
# excavation: solid_case.hpp, water_case.hpp), the probes every case writes (probes.hpp) and the
# kinematic demo (demo_stepper.hpp). The geosph program and library users build runs through it
# alike (docs/api/scene.md).
file(GLOB GEOSPH_SCENE_CXX CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(geosph_scene ${GEOSPH_SCENE_CXX})
if(GEOSPH_HAVE_CUDA)
  file(GLOB GEOSPH_SCENE_CU CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cu)
  target_sources(geosph_scene PRIVATE ${GEOSPH_SCENE_CU})
endif()
add_library(geosph::scene ALIAS geosph_scene)
target_include_directories(geosph_scene PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(geosph_scene PUBLIC geosph::core geosph::parallel geosph::coupling PRIVATE fmt::fmt)
