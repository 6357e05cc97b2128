# The geosph program: `geosph run | check | info`, a client of the scene module (the case-file
# reader and the builders live there). The run driver (output, run.json, resume, exit codes) is a
# library (geosph_app) so that tests can drive it without a process.
if(GEOSPH_HAVE_PETSC)
  set(GEOSPH_PETSC_DESCRIPTION "found ${PETSC_VERSION} (PPE backend 'petsc')")
else()
  set(GEOSPH_PETSC_DESCRIPTION "not in this build")
endif()
if(GEOSPH_HAVE_HYPRE)
  set(GEOSPH_HYPRE_DESCRIPTION "found ${HYPRE_LIBRARY} (PPE backend 'hypre')")
else()
  set(GEOSPH_HYPRE_DESCRIPTION "not in this build")
endif()
configure_file(src/build_info.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/build_info.hpp @ONLY)

file(GLOB GEOSPH_APP_CXX CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(geosph_app STATIC ${GEOSPH_APP_CXX})
# The revision is taken at build time, every build (cmake/git_revision.cmake).
set(GEOSPH_GIT_REVISION_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/git_revision.cpp)
add_custom_target(geosph_git_revision
                  COMMAND ${CMAKE_COMMAND} -DSRC=${PROJECT_SOURCE_DIR} -DOUT=${GEOSPH_GIT_REVISION_CPP}
                          -P ${PROJECT_SOURCE_DIR}/cmake/git_revision.cmake
                  BYPRODUCTS ${GEOSPH_GIT_REVISION_CPP}
                  COMMENT "git revision for build_info")
target_sources(geosph_app PRIVATE ${GEOSPH_GIT_REVISION_CPP})
add_dependencies(geosph_app geosph_git_revision)
add_library(geosph::app ALIAS geosph_app)
target_include_directories(geosph_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src
                                             ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(geosph_app PUBLIC geosph::scene PRIVATE fmt::fmt tomlplusplus::tomlplusplus)

add_executable(geosph geosph/main.cpp)
target_link_libraries(geosph PRIVATE geosph_app CLI11::CLI11 fmt::fmt)
install(TARGETS geosph RUNTIME DESTINATION bin)
