find_package(Catch2 2 REQUIRED)

# Every tests/**/test_*.cpp joins one executable, so modules can add tests without touching this file.
# The folders mirror include/eemc/ (tests/core/ for include/eemc/core/, ...); tools/ holds the CLI's.
file(GLOB_RECURSE EEMC_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
list(FILTER EEMC_TEST_SOURCES EXCLUDE REGEX "/(consumer|fuzz|portability|strict_warnings|data)/")
# The physics tests need Bullet (eemc::physics); without it they are left out.
if(NOT TARGET eemc_physics)
  list(FILTER EEMC_TEST_SOURCES EXCLUDE REGEX "/test_physics[^/]*\\.cpp$")
endif()
add_executable(eemc-tests main.cpp ${EEMC_TEST_SOURCES})
target_link_libraries(eemc-tests PRIVATE eemc::eemc Catch2::Catch2 eemc_dev_flags eemc_data_dir)
if(TARGET eemc_physics)
  target_link_libraries(eemc-tests PRIVATE eemc::physics)
endif()
target_include_directories(eemc-tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
# The renderer tests draw with eemc_render; the CLI tests also check the option parser's headers.
target_include_directories(eemc-tests PRIVATE ${PROJECT_SOURCE_DIR}/tools/eemc)
target_link_libraries(eemc-tests PRIVATE eemc_render)
# Tests keep assert() and Eigen's checks on in every build type, and can detect Eigen heap use:
# eigen_test_config.hpp must precede every Eigen include, so it opens the precompiled header, which
# every test translation unit gets first. (The heavy third-party headers parse once, not 40 times.)
target_compile_options(eemc-tests PRIVATE -UNDEBUG)
# -O3 builds (CMake's Release) compile the tests at -O2: the same IEEE arithmetic without -ffast-math, so
# the same results, and about a sixth less compile time per test file (31.7 -> 26.4 s for
# test_emotion_controller_state.cpp). The library's own programs and eemc-bench keep the build's flags.
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  target_compile_options(eemc-tests PRIVATE -O2)
endif()
target_precompile_headers(eemc-tests PRIVATE
  ${CMAKE_CURRENT_SOURCE_DIR}/support/eigen_test_config.hpp
  <catch2/catch.hpp> <nlohmann/json.hpp> <Eigen/Core> <Eigen/Cholesky> <glm/gtc/quaternion.hpp>
  <string> <vector> <filesystem> <span>)
# main.cpp instantiates Catch2's runner (CATCH_CONFIG_MAIN before catch.hpp), so it cannot share it.
set_source_files_properties(main.cpp PROPERTIES SKIP_PRECOMPILE_HEADERS ON SKIP_UNITY_BUILD_INCLUSION ON)
# EEMC_UNITY_TESTS: the test files compiled eight to a translation unit (the sanitizer pass of
# scripts/test.sh), so the library code they share is instantiated once per eight files, not per file.
option(EEMC_UNITY_TESTS "Compile eemc-tests as unity batches of eight files" OFF)
if(EEMC_UNITY_TESTS)
  set_target_properties(eemc-tests PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
endif()
target_compile_definitions(eemc-tests PRIVATE
  EEMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  EEMC_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  EEMC_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
if(TARGET eemc-cli)
  target_compile_definitions(eemc-tests PRIVATE EEMC_CLI_PATH="$<TARGET_FILE:eemc-cli>")
  add_dependencies(eemc-tests eemc-cli)
endif()
file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)

# The ThreadSanitizer pass needs only the [threads] tests: a small binary of the files that hold
# them builds in a fraction of the time of eemc-tests (not built by default).
add_executable(eemc-tests-threads EXCLUDE_FROM_ALL main.cpp models/test_model_threads.cpp test_emotion_controller.cpp test_crowd_update.cpp
               support/test_alloc_counter.cpp support/test_shipped_models.cpp synthesis/test_synthesis_budget.cpp)
target_link_libraries(eemc-tests-threads PRIVATE eemc::eemc Catch2::Catch2 eemc_dev_flags eemc_data_dir)
target_include_directories(eemc-tests-threads PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_options(eemc-tests-threads PRIVATE -UNDEBUG "SHELL:-include ${CMAKE_CURRENT_SOURCE_DIR}/support/eigen_test_config.hpp")
target_compile_definitions(eemc-tests-threads PRIVATE
  EEMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  EEMC_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  EEMC_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
# One CTest test per test file, selected by Catch2's file-name tags. (Discovering test cases by name
# broke on names with ';' or ']', and a filter that matches nothing must fail, never pass quietly.)
foreach(source ${EEMC_TEST_SOURCES})
  get_filename_component(name ${source} NAME_WE)
  add_test(NAME ${name} COMMAND eemc-tests --filenames-as-tags "[#${name}]" --warn NoTests
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(${name} PROPERTIES ENVIRONMENT "EEMC_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endforeach()

# Tests mirror headers: each public header has a test file of its name that includes it.
add_test(NAME every_header_has_a_test COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_header_tests.cmake)

# The module folders keep their layering (docs/architecture.md, "Module folders").
add_test(NAME module_layers COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/check_module_layers.cmake)

# The sources follow .clang-format, checked with the version that formatted them (Debian 12's 14).
find_program(EEMC_CLANG_FORMAT NAMES clang-format-14)
if(EEMC_CLANG_FORMAT)
  add_test(NAME clang_format COMMAND ${CMAKE_COMMAND} -DCLANG_FORMAT=${EEMC_CLANG_FORMAT} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                                     -P ${CMAKE_CURRENT_SOURCE_DIR}/check_format.cmake)
elseif(DEFINED ENV{CI})
  add_test(NAME clang_format_tool_missing COMMAND ${CMAKE_COMMAND} -E false)
endif()

# What a game's per-frame code includes compiles no JSON parser and no Eigen (docs/engine-integration.md).
add_test(NAME controller_headers_are_light
  COMMAND ${CMAKE_COMMAND} -DCOMPILER=${CMAKE_CXX_COMPILER} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/light_headers -P ${CMAKE_CURRENT_SOURCE_DIR}/check_light_headers.cmake)

# Each public header must compile on its own: one generated translation unit per header.
# (physics/ needs Bullet: checked below; impl/ folders are bodies, included by their headers.)
file(GLOB_RECURSE EEMC_PUBLIC_HEADERS CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/include
     ${PROJECT_SOURCE_DIR}/include/eemc/*.hpp)
list(FILTER EEMC_PUBLIC_HEADERS EXCLUDE REGEX "(^eemc/physics/|/impl/)")
set(EEMC_HEADER_TUS "")
foreach(header ${EEMC_PUBLIC_HEADERS})
  string(REGEX REPLACE "^eemc/(.*)\\.hpp$" "\\1" name ${header})
  string(REPLACE "/" "_" name ${name})
  set(tu ${CMAKE_CURRENT_BINARY_DIR}/header_alone/${name}.cpp)
  file(CONFIGURE OUTPUT ${tu} CONTENT "#include <${header}>\n#include <${header}>\n")
  list(APPEND EEMC_HEADER_TUS ${tu})
endforeach()
add_library(eemc-header-alone OBJECT ${EEMC_HEADER_TUS})
target_link_libraries(eemc-header-alone PRIVATE eemc::eemc eemc_dev_flags)
target_compile_options(eemc-header-alone PRIVATE -Werror)
add_test(NAME header_alone_compiles
  COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target eemc-header-alone)

# The physics headers (they need Bullet) get the same check, linked with eemc::physics.
if(TARGET eemc_physics)
  file(GLOB EEMC_PHYSICS_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/eemc/physics/*.hpp)
  set(EEMC_PHYSICS_HEADER_TUS "")
  foreach(header ${EEMC_PHYSICS_HEADERS})
    get_filename_component(name ${header} NAME_WE)
    set(tu ${CMAKE_CURRENT_BINARY_DIR}/header_alone/physics_${name}.cpp)
    file(CONFIGURE OUTPUT ${tu} CONTENT "#include <eemc/physics/${name}.hpp>\n#include <eemc/physics/${name}.hpp>\n")
    list(APPEND EEMC_PHYSICS_HEADER_TUS ${tu})
  endforeach()
  add_library(eemc-physics-header-alone OBJECT ${EEMC_PHYSICS_HEADER_TUS})
  target_link_libraries(eemc-physics-header-alone PRIVATE eemc::physics eemc_dev_flags)
  target_compile_options(eemc-physics-header-alone PRIVATE -Werror)
  add_test(NAME physics_header_alone_compiles
    COMMAND ${CMAKE_COMMAND} --build ${CMAKE_BINARY_DIR} --target eemc-physics-header-alone)
endif()

# An engine builds us with its own strict warnings and -Werror: the umbrella header and controllers on
# the bundled skeleton and on a left-handed engine rig must compile clean with GCC and with Clang.
set(EEMC_STRICT_FLAGS -std=c++20 -fsyntax-only -Werror -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion)
get_target_property(EEMC_STRICT_EIGEN Eigen3::Eigen INTERFACE_INCLUDE_DIRECTORIES)
find_program(EEMC_STRICT_GXX NAMES g++ g++-12)
find_program(EEMC_STRICT_CLANGXX NAMES clang++ clang++-14)
foreach(compiler GXX CLANGXX)
  set(name gcc)
  if(compiler STREQUAL "CLANGXX")
    set(name clang)
  endif()
  if(EEMC_STRICT_${compiler})
    add_test(NAME strict_warnings_${name}
      COMMAND ${EEMC_STRICT_${compiler}} ${EEMC_STRICT_FLAGS} -I${PROJECT_SOURCE_DIR}/include -I${CMAKE_CURRENT_SOURCE_DIR}
              -isystem ${EEMC_STRICT_EIGEN}
              ${CMAKE_CURRENT_SOURCE_DIR}/strict_warnings/controller_use.cpp)
  elseif(DEFINED ENV{CI})
    add_test(NAME strict_warnings_${name}_compiler_missing COMMAND ${CMAKE_COMMAND} -E false)
  endif()
endforeach()

# The README's "In a game" snippet, pasted into a game's function, compiles without a warning.
add_test(NAME readme_game_snippet
  COMMAND ${CMAKE_COMMAND} -DCOMPILER=${CMAKE_CXX_COMPILER} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/readme_snippet -P ${CMAKE_CURRENT_SOURCE_DIR}/readme/check_readme_snippet.cmake)

# Toolchains an engine may use: Clang with libc++ (no floating-point from_chars in libc++ 14), and glm's
# SIMD types (GLM_FORCE_INTRINSICS). Each builds and runs tests/portability/portable_use.cpp.
set(EEMC_LIBCXX_WORKS OFF)
if(EEMC_STRICT_CLANGXX)
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/libcxx_probe.cpp "#include <vector>\nint main() { return static_cast<int>(std::vector<int>{}.size()); }\n")
  execute_process(COMMAND ${EEMC_STRICT_CLANGXX} -stdlib=libc++ ${CMAKE_CURRENT_BINARY_DIR}/libcxx_probe.cpp -o ${CMAKE_CURRENT_BINARY_DIR}/libcxx_probe
                  RESULT_VARIABLE probe OUTPUT_QUIET ERROR_QUIET)
  if(probe EQUAL 0)
    set(EEMC_LIBCXX_WORKS ON)
  endif()
endif()
if(EEMC_LIBCXX_WORKS)
  add_test(NAME portable_build_libcxx
    COMMAND ${CMAKE_COMMAND} -DCOMPILER=${EEMC_STRICT_CLANGXX} "-DFLAGS=-stdlib=libc++" -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/portable_libcxx -P ${CMAKE_CURRENT_SOURCE_DIR}/portability/run_portable_build.cmake)
  set_tests_properties(portable_build_libcxx PROPERTIES TIMEOUT 600)
  if(EEMC_STRICT_GXX)
    add_test(NAME readings_across_toolchains
      COMMAND ${CMAKE_COMMAND} -DGXX=${EEMC_STRICT_GXX} -DCLANGXX=${EEMC_STRICT_CLANGXX} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
              -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/toolchain_readings -P ${CMAKE_CURRENT_SOURCE_DIR}/portability/compare_toolchain_readings.cmake)
    set_tests_properties(readings_across_toolchains PROPERTIES TIMEOUT 900)
  endif()
elseif(DEFINED ENV{CI})
  # clang++ with libc++ (Debian: clang libc++-dev libc++abi-dev) is part of the suite: missing is a failure.
  add_test(NAME portable_build_libcxx_toolchain_missing COMMAND ${CMAKE_COMMAND} -E false)
endif()
add_test(NAME portable_build_glm_intrinsics
  COMMAND ${CMAKE_COMMAND} -DCOMPILER=${CMAKE_CXX_COMPILER} "-DFLAGS=-DGLM_FORCE_INTRINSICS" -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/portable_glm_simd -P ${CMAKE_CURRENT_SOURCE_DIR}/portability/run_portable_build.cmake)
set_tests_properties(portable_build_glm_intrinsics PROPERTIES TIMEOUT 600)

# A consumer project builds against the package both ways: installed (find_package) and add_subdirectory.
add_test(NAME package_consumer
  COMMAND ${CMAKE_COMMAND} -DEEMC_SOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(package_consumer PROPERTIES TIMEOUT 600)
