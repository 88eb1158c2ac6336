find_package(benchmark REQUIRED)
# Every bench/bench_*.cpp joins the one eemc-bench executable; --benchmark_filter selects.
file(GLOB EEMC_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
if(NOT TARGET eemc_physics)  # BM_Physics* need Bullet
  list(FILTER EEMC_BENCH_SOURCES EXCLUDE REGEX "/bench_physics\\.cpp$")
endif()
add_executable(eemc-bench ${EEMC_BENCH_SOURCES})
target_link_libraries(eemc-bench PRIVATE eemc::eemc benchmark::benchmark_main eemc_dev_flags eemc_data_dir)
if(TARGET eemc_physics)
  target_link_libraries(eemc-bench PRIVATE eemc::physics)
endif()
target_compile_definitions(eemc-bench PRIVATE EEMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# XGBoost's C API (Debian: libxgboost-dev) for the BM_GbtPredict*_xgboost comparison; skipped when absent.
find_path(EEMC_XGBOOST_INCLUDE_DIR xgboost/c_api.h)
find_library(EEMC_XGBOOST_LIBRARY xgboost)
if(EEMC_XGBOOST_INCLUDE_DIR AND EEMC_XGBOOST_LIBRARY)
  message(STATUS "eemc-bench: XGBoost C API found (${EEMC_XGBOOST_LIBRARY}), BM_GbtPredict*_xgboost enabled")
  target_sources(eemc-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/xgboost/bench_gbt_xgboost.cpp)
  target_include_directories(eemc-bench SYSTEM PRIVATE ${EEMC_XGBOOST_INCLUDE_DIR})
  target_link_libraries(eemc-bench PRIVATE ${EEMC_XGBOOST_LIBRARY})
else()
  message(STATUS "eemc-bench: XGBoost C API not found (libxgboost-dev), BM_GbtPredict*_xgboost skipped")
endif()

# bench/ab must keep building against the headers it measures: an A/A run of it (2 rounds), which also
# checks that two builds of the same headers in one process compute the same poses. Needs the captured
# walk, like the Captured benches, and fails when it is missing.
if(EEMC_BUILD_TESTS AND UNIX)
  add_test(NAME bench_ab_same_headers
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ab/run.sh ${PROJECT_SOURCE_DIR}/include ${PROJECT_SOURCE_DIR}/include 2)
  set_tests_properties(bench_ab_same_headers PROPERTIES
                       PASS_REGULAR_EXPRESSION "; 0 of 7 workloads with different poses" TIMEOUT 900)
endif()
