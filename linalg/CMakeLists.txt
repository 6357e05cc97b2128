# geosph::linalg — particle Poisson systems (assembly on every space) and their solvers:
# eigen-cg always, petsc when GEOSPH_HAVE_PETSC, hypre when GEOSPH_HAVE_HYPRE (Debian's CPU hypre,
# or a CUDA-built one given by GEOSPH_HYPRE_CUDA_ROOT: then matrices and AMG can live on the GPU).
set(GEOSPH_LINALG_SRC
  src/assembly/laplacian.cpp
  src/assembly/laplacian_host.cpp
  src/solvers/poisson_solver.cpp)
if(GEOSPH_HAVE_CUDA)
  list(APPEND GEOSPH_LINALG_SRC src/assembly/laplacian_cuda.cu)
endif()
add_library(geosph_linalg ${GEOSPH_LINALG_SRC})  # static unless BUILD_SHARED_LIBS
add_library(geosph::linalg ALIAS geosph_linalg)
target_include_directories(geosph_linalg PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>)
target_link_libraries(geosph_linalg PUBLIC geosph::core)
# mpi.h would pull in OpenMPI's deprecated C++ bindings (libmpi_cxx) into C++ files: only the C API
# is used.
target_compile_definitions(geosph_linalg PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)

if(GEOSPH_HAVE_PETSC)
  target_sources(geosph_linalg PRIVATE src/solvers/petsc_solver.cpp)
  target_compile_definitions(geosph_linalg PRIVATE GEOSPH_LINALG_PETSC=1)
  target_link_libraries(geosph_linalg PRIVATE PkgConfig::PETSC)
  if(NOT GEOSPH_PETSC_IS_CUDA)
    target_link_libraries(geosph_linalg PRIVATE MPI::MPI_C)  # Debian's PETSc is MPI-built (a CUDA one here is MPIUNI)
  endif()
endif()
if(GEOSPH_HAVE_HYPRE)
  target_sources(geosph_linalg PRIVATE src/solvers/hypre_solver.cpp)
  target_compile_definitions(geosph_linalg PRIVATE GEOSPH_LINALG_HYPRE=1)
  target_link_libraries(geosph_linalg PRIVATE HYPRE::HYPRE)
  if(GEOSPH_HYPRE_IS_CUDA)
    target_compile_definitions(geosph_linalg PRIVATE GEOSPH_LINALG_HYPRE_CUDA=1)
  else()
    target_link_libraries(geosph_linalg PRIVATE MPI::MPI_C)  # Debian's hypre is MPI-built
  endif()
endif()
