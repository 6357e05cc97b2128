# geosph::parallel — ranks and the spatial decomposition (docs/parallel.md): Communicator (MPI's C
# API when the build found MPI, one rank otherwise), recursive coordinate bisection, migration
# and ghosts of host particle sets. No MPI type in its headers: one rank needs no MPI at run time.
add_library(geosph_parallel src/decomposition.cpp src/exchange.cpp)
add_library(geosph::parallel ALIAS geosph_parallel)
target_include_directories(geosph_parallel PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(geosph_parallel PUBLIC geosph::core)
if(NOT DEFINED MPI_C_FOUND)
  find_package(MPI COMPONENTS C QUIET)
endif()
if(MPI_C_FOUND)
  set(GEOSPH_HAVE_MPI ON CACHE INTERNAL "the parallel module uses MPI")
  target_sources(geosph_parallel PRIVATE src/communicator_mpi.cpp)
  target_compile_definitions(geosph_parallel PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
  target_link_libraries(geosph_parallel PRIVATE MPI::MPI_C)
else()
  set(GEOSPH_HAVE_MPI OFF CACHE INTERNAL "the parallel module uses MPI")
  target_sources(geosph_parallel PRIVATE src/communicator_serial.cpp)
endif()
