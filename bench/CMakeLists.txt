# Benchmarks: drivers that time the hot paths and append rows to bench/results/*.csv. They are
# never run by ctest (performance is not a test); scripts/bench-device runs them on the GPU.
add_executable(geosph_bench_neighbours neighbours/main.cpp neighbours/gather_host.cpp)
if(GEOSPH_HAVE_CUDA)
  target_sources(geosph_bench_neighbours PRIVATE neighbours/gather_cuda.cu)
endif()
target_include_directories(geosph_bench_neighbours PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(geosph_bench_neighbours PRIVATE geosph::app CLI11::CLI11 fmt::fmt)
add_subdirectory(linalg)
# Accuracy of the consolidation rate (u–w–p) against the series: cost and error side by side.
add_executable(geosph_bench_consolidation consolidation/main.cpp)
target_include_directories(geosph_bench_consolidation PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(geosph_bench_consolidation PRIVATE geosph::app CLI11::CLI11 fmt::fmt)
# V7 (Terzaghi) over a grid of knobs (d, dt, projection, PPE tolerance, AMG reuse, skin): docs/speed-accuracy.md.
add_executable(geosph_bench_terzaghi consolidation/terzaghi_front.cpp)
target_include_directories(geosph_bench_terzaghi PRIVATE ${PROJECT_SOURCE_DIR}/tests/support ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(geosph_bench_terzaghi PRIVATE geosph::app CLI11::CLI11 fmt::fmt)
# The TL solid on MPI ranks (docs/parallel.md "Scaling"): run under mpiexec.
if(GEOSPH_HAVE_MPI)
  add_executable(geosph_bench_solid_ranks parallel/solid_ranks.cpp)
  target_link_libraries(geosph_bench_solid_ranks PRIVATE geosph::parallel geosph::solid CLI11::CLI11 OpenMP::OpenMP_CXX)
endif()
# The plastic strain a cut alone leaves, per projection and variant (issue 27 item 7, docs/fluid.md).
add_executable(geosph_bench_cut_yield consolidation/cut_yield.cpp)
target_link_libraries(geosph_bench_cut_yield PRIVATE geosph::app CLI11::CLI11 fmt::fmt)
