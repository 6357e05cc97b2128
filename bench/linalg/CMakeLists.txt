# PPE assembly + AMG benchmark (added from linalg/CMakeLists.txt so that bench/CMakeLists.txt
# stays untouched while other modules edit it; move the add_subdirectory there when convenient).
add_executable(geosph_bench_linalg ${CMAKE_CURRENT_LIST_DIR}/main.cpp)
target_link_libraries(geosph_bench_linalg PRIVATE geosph::app geosph::linalg CLI11::CLI11 fmt::fmt)
