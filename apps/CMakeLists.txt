# The geosph program: `geosph run | check | info`. The case-file reader and the run driver are a
# library (geosph_app) so that tests can drive them without a process.
execute_process(COMMAND git describe --always --dirty --abbrev=10
                WORKING_DIRECTORY ${PROJECT_SOURCE_DIR} OUTPUT_VARIABLE GEOSPH_GIT_REVISION
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT GEOSPH_GIT_REVISION AND DEFINED ENV{GEOSPH_GIT_REVISION})
  set(GEOSPH_GIT_REVISION "$ENV{GEOSPH_GIT_REVISION}")  # trees without .git (the GPU machine)
endif()
if(NOT GEOSPH_GIT_REVISION)
  set(GEOSPH_GIT_REVISION "unknown")
endif()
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
if(GEOSPH_HAVE_CUDA)
  file(GLOB GEOSPH_APP_CU CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cu)
  target_sources(geosph_app PRIVATE ${GEOSPH_APP_CU})
endif()
add_library(geosph::app ALIAS geosph_app)
target_include_directories(geosph_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src
                                             ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(geosph_app PUBLIC geosph::core geosph::coupling PRIVATE fmt::fmt)

add_executable(geosph geosph/main.cpp)
target_link_libraries(geosph PRIVATE geosph_app CLI11::CLI11 fmt::fmt)
install(TARGETS geosph RUNTIME DESTINATION bin)
