find_package(benchmark REQUIRED)
# Every bench/bench_*.cpp joins the one eemc-bench executable; --benchmark_filter selects.
file(GLOB EEMC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(eemc-bench ${EEMC_BENCH_SOURCES})
target_link_libraries(eemc-bench PRIVATE eemc::eemc benchmark::benchmark_main eemc_dev_flags)
target_compile_definitions(eemc-bench PRIVATE EEMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
