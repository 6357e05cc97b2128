# Tests mirror the source tree. Host tests: every tests/unit/**/*_test.cpp is one executable.
# GPU tests (tests/gpu/*_test.cu) exist only in the CUDA build and carry the label `gpu`.
include(GoogleTest)
# Every test runs with OMP_WAIT_POLICY=PASSIVE (GEOSPH_TEST_ENVIRONMENT, also on the Python
# tests): `ctest -j$(nproc)` runs OpenMP tests side by side, each with nproc threads, and libgomp's
# default spinning at barriers then waits out other processes' time slices at every parallel
# region. On 2 cores python_solid_case took 4.7 s alone, 34 s beside package_consumer and 296 s in
# CI (the consumer timed out at 300 s); with passive waits 9 s beside it. Alone it costs ~30%.
set(GEOSPH_TEST_ENVIRONMENT "OMP_WAIT_POLICY=PASSIVE" CACHE INTERNAL "environment of every test")
# The cuda preset leaves the host tests out (GEOSPH_HOST_TESTS=OFF): CI runs them in the host
# build, and compiling them twice on 2 cores would only cost time.
option(GEOSPH_HOST_TESTS "Build the host unit tests" ON)
set(GEOSPH_HOST_TESTS_LIST "")
if(GEOSPH_HOST_TESTS)
  file(GLOB_RECURSE GEOSPH_HOST_TESTS_LIST CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/*_test.cpp)
endif()
foreach(src ${GEOSPH_HOST_TESTS_LIST})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE geosph::app geosph_test_support GTest::gtest_main
                                         hdf5::hdf5 nlohmann_json::nlohmann_json)
  if(name STREQUAL "io_hdf5_test")
    target_include_directories(${name} PRIVATE ${GEOSPH_XXHASH_INCLUDE_DIR})  # (it checks the seal's XXH3)
  endif()
  # validation.md section E: the cheap extremes also carry the label `extremes` (ctest -L extremes)
  if(name MATCHES "extremes")
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit;extremes" ENVIRONMENT "${GEOSPH_TEST_ENVIRONMENT}")
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "unit" ENVIRONMENT "${GEOSPH_TEST_ENVIRONMENT}")
  endif()
endforeach()
# The program on MPI ranks (program_ranks_test runs `mpiexec -n N geosph run`): where mpiexec is.
if(TARGET program_ranks_test AND GEOSPH_HAVE_MPI AND MPIEXEC_EXECUTABLE)
  target_compile_definitions(program_ranks_test PRIVATE GEOSPH_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
# The stale-hypre-error test calls hypre itself (Debian's CPU hypre, the one PETSc uses).
if(TARGET linalg_solver_test AND GEOSPH_HAVE_HYPRE AND NOT GEOSPH_HYPRE_IS_CUDA)
  target_link_libraries(linalg_solver_test PRIVATE HYPRE::HYPRE MPI::MPI_C)
  target_compile_definitions(linalg_solver_test PRIVATE GEOSPH_TEST_HYPRE_ERRORS=1 OMPI_SKIP_MPICXX=1)
endif()

add_library(geosph_test_support INTERFACE)
target_include_directories(geosph_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_compile_definitions(geosph_test_support INTERFACE
  GEOSPH_SOURCE_DIR="${PROJECT_SOURCE_DIR}" GEOSPH_BINARY_DIR="${PROJECT_BINARY_DIR}")

if(GEOSPH_HAVE_CUDA)
  file(GLOB GEOSPH_GPU_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gpu/*_test.cu
                                               ${CMAKE_CURRENT_SOURCE_DIR}/gpu/*_test.cpp)
  foreach(src ${GEOSPH_GPU_TESTS})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE geosph::app geosph_test_support GTest::gtest_main)
    # Discovery would run the binary at build time, which needs a GPU: register it whole.
    add_test(NAME ${name} COMMAND ${name})
    set_tests_properties(${name} PROPERTIES LABELS "gpu")
  endforeach()
endif()

# The decomposition module on MPI ranks (tests/mpi, docs/parallel.md): one executable run by
# mpiexec on 1, 2 and 4 ranks (--oversubscribe: CI has 2 cores), one OpenMP thread a rank. Where
# the build has MPI (GEOSPH_HAVE_MPI) and mpiexec is installed (openmpi-bin); host tests (not in the
# cuda preset, like the unit tests).
if(GEOSPH_HOST_TESTS AND GEOSPH_HAVE_MPI AND MPIEXEC_EXECUTABLE)
  file(GLOB GEOSPH_MPI_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/mpi/*.cpp)
  add_executable(parallel_mpi_test ${GEOSPH_MPI_TEST_SOURCES})
  target_link_libraries(parallel_mpi_test PRIVATE geosph::parallel geosph::scene geosph_test_support GTest::gtest)
  foreach(ranks 1 2 4)
    add_test(NAME parallel_mpi_n${ranks}
             COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${ranks} --oversubscribe $<TARGET_FILE:parallel_mpi_test>)
    # Open MPI refuses root (CI runs as root) unless told; shared memory without the CMA
    # single-copy path, which containers without ptrace rights refuse; PROCESSORS keeps ctest -j
    # from piling other tests onto the ranks.
    set_tests_properties(parallel_mpi_n${ranks} PROPERTIES LABELS "mpi" TIMEOUT 300 PROCESSORS ${ranks}
                         ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_btl_vader_single_copy_mechanism=none;OMP_NUM_THREADS=1;${GEOSPH_TEST_ENVIRONMENT}")
  endforeach()
endif()

# The installed package (docs/api/package.md): installs this build into a scratch prefix, then
# builds and runs tests/package/consumer against it with find_package(GeoSPH) and with pkg-config,
# and each project of examples/ named in EXAMPLES with find_package(GeoSPH).
# Needs the libraries and the geosph program built (cmake --build first), like every test. Not in
# CUDA builds yet: an installed CUDA build has not been tried by a consumer (docs/api/package.md).
if(NOT GEOSPH_HAVE_CUDA)
  find_program(GEOSPH_PKG_CONFIG NAMES pkg-config pkgconf)
  add_test(NAME package_consumer
           COMMAND ${CMAKE_COMMAND}
                   -DGEOSPH_SOURCE_DIR=${PROJECT_SOURCE_DIR} -DGEOSPH_BINARY_DIR=${PROJECT_BINARY_DIR}
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package-work
                   -DCONSUMER_DIR=${CMAKE_CURRENT_SOURCE_DIR}/package/consumer
                   "-DGENERATOR=${CMAKE_GENERATOR}" -DMAKE_PROGRAM=${CMAKE_MAKE_PROGRAM}
                   -DCXX_COMPILER=${CMAKE_CXX_COMPILER} -DBUILD_CONFIG=$<CONFIG>
                   -DLIBDIR=${CMAKE_INSTALL_LIBDIR} -DSHARED=${BUILD_SHARED_LIBS}
                   -DPKG_CONFIG=${GEOSPH_PKG_CONFIG}
                   "-DEXAMPLES=drive-solid-cpp:drive_solid,external-seepage-cpp:external_seepage"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run_package_test.cmake)
  set_tests_properties(package_consumer PROPERTIES LABELS "package" TIMEOUT 300 ENVIRONMENT "${GEOSPH_TEST_ENVIRONMENT}")
endif()

# The generated API reference (docs/api/Doxyfile, scripts/api-reference): built, with no reference
# that resolves to nothing. Where Debian's doxygen is installed (scripts/install-deps installs it).
find_program(GEOSPH_DOXYGEN doxygen)
if(GEOSPH_DOXYGEN)
  add_test(NAME api_reference COMMAND ${PROJECT_SOURCE_DIR}/scripts/api-reference ${CMAKE_CURRENT_BINARY_DIR}/api-reference)
  set_tests_properties(api_reference PROPERTIES LABELS "docs" TIMEOUT 120)
endif()

# Fuzz harnesses (tests/fuzz, issue 26): our own mutation engine over the case reader and the
# checkpoint reader / --resume. CI runs a short pass of each (label `fuzz`); scripts/sanitize runs
# the long ones (1e6 inputs each) in the sanitizer build and records the result.
if(GEOSPH_HOST_TESTS)
  foreach(name fuzz_case fuzz_checkpoint)
    add_executable(geosph_${name} fuzz/${name}.cpp)
    target_link_libraries(geosph_${name} PRIVATE geosph::app)
    target_include_directories(geosph_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/fuzz)
  endforeach()
  # A few thousand inputs: seconds here, a smoke test of the harness and of the readers.
  add_test(NAME fuzz_case_short
           COMMAND geosph_fuzz_case --inputs 20000 --seed 16 --findings ${CMAKE_CURRENT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR}/cases)
  add_test(NAME fuzz_checkpoint_short
           COMMAND geosph_fuzz_checkpoint --inputs 3000 --seed 16 --resume-every 10
                   --findings ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(fuzz_case_short fuzz_checkpoint_short PROPERTIES LABELS "fuzz" TIMEOUT 600
                       ENVIRONMENT "${GEOSPH_TEST_ENVIRONMENT}")
endif()
