cmake_minimum_required(VERSION 3.16)
project(eemc VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Emotionally Expressive Motion Controller: header-only C++ library")

# Top-level builds get tools, tests, benches and examples; a parent project that
# add_subdirectory()s or FetchContent()s us gets only the library target by default.
if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(EEMC_IS_TOP_LEVEL ON)
else()
  set(EEMC_IS_TOP_LEVEL OFF)
endif()

option(EEMC_BUILD_TOOLS "Build the eemc command-line tool" ${EEMC_IS_TOP_LEVEL})
option(EEMC_BUILD_TESTS "Build the Catch2 test suite" ${EEMC_IS_TOP_LEVEL})
option(EEMC_BUILD_BENCH "Build eemc-bench (Google Benchmark)" ${EEMC_IS_TOP_LEVEL})
option(EEMC_BUILD_EXAMPLES "Build the examples" ${EEMC_IS_TOP_LEVEL})
option(EEMC_INSTALL "Generate the install target" ${EEMC_IS_TOP_LEVEL})
set(EEMC_SANITIZE "" CACHE STRING "Sanitizers for tools/tests, e.g. address,undefined or thread")

include(GNUInstallDirs)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(glm REQUIRED)
find_package(nlohmann_json 3.9 REQUIRED)

add_library(eemc INTERFACE)
add_library(eemc::eemc ALIAS eemc)
target_compile_features(eemc INTERFACE cxx_std_20)
target_include_directories(eemc INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# No glm macros are set for consumers: the headers use only glm's stable API (no GLM_ENABLE_EXPERIMENTAL)
# and build with the game's own glm settings (GLM_FORCE_INTRINSICS included; a test builds that way).
target_link_libraries(eemc INTERFACE Eigen3::Eigen glm::glm nlohmann_json::nlohmann_json)

# Physics (docs/physics.md): Bullet's btMultiBody humanoid, a separate target because it needs Bullet
# (Debian: libbullet-dev). Its headers live in include/eemc/physics/ and are not in <eemc/eemc.hpp>.
option(EEMC_BUILD_PHYSICS "Build the Bullet physics character (eemc::physics) when Bullet is found" ON)
if(EEMC_BUILD_PHYSICS)
  find_package(Bullet QUIET)
  if(BULLET_FOUND)
    add_library(eemc_physics INTERFACE)
    add_library(eemc::physics ALIAS eemc_physics)
    target_link_libraries(eemc_physics INTERFACE eemc ${BULLET_LIBRARIES})
    target_include_directories(eemc_physics SYSTEM INTERFACE ${BULLET_INCLUDE_DIRS})
    message(STATUS "eemc: Bullet found (${BULLET_INCLUDE_DIRS}): eemc::physics, eemc physics, its tests and example enabled")
  else()
    message(WARNING "eemc: Bullet not found (Debian: apt-get install libbullet-dev): the physics character, "
                    "'eemc physics', its tests, bench and example are not built")
  endif()
endif()

if(EEMC_IS_TOP_LEVEL)
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
    set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
  endif()
endif()

# Where our own programs find the Bandai-Namco data when $EEMC_DATA is not set (tools/common/eemc_data_dir.hpp).
set(EEMC_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data/bandai" CACHE PATH
    "Bandai-Namco data directory the CLI, examples, benches and tests default to ($EEMC_DATA overrides it at run time)")
add_library(eemc_data_dir INTERFACE)
target_include_directories(eemc_data_dir INTERFACE ${PROJECT_SOURCE_DIR}/tools/common)
target_compile_definitions(eemc_data_dir INTERFACE EEMC_DEFAULT_DATA_DIR="${EEMC_DATA_DIR}")

# The software renderer (tools/render/: raster images, a 5x7 font, PNG in and out, contact sheets) that
# the CLI, the viewer and the tests draw with; PNGs are deflated by zlib (Debian zlib1g-dev).
if(EEMC_BUILD_TOOLS OR EEMC_BUILD_TESTS)
  find_package(ZLIB REQUIRED)
elseif(EEMC_BUILD_EXAMPLES)
  find_package(ZLIB QUIET)  # the viewer is skipped without it
endif()
if(TARGET ZLIB::ZLIB)
  add_library(eemc_render INTERFACE)
  target_include_directories(eemc_render INTERFACE ${PROJECT_SOURCE_DIR}/tools)
  target_link_libraries(eemc_render INTERFACE eemc::eemc ZLIB::ZLIB)
endif()

# Warnings and sanitizers for our own executables (never imposed on consumers).
add_library(eemc_dev_flags INTERFACE)
target_compile_options(eemc_dev_flags INTERFACE -Wall -Wextra -Wpedantic)
if(EEMC_SANITIZE)
  target_compile_options(eemc_dev_flags INTERFACE -fsanitize=${EEMC_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(eemc_dev_flags INTERFACE -fsanitize=${EEMC_SANITIZE})
endif()

if(EEMC_BUILD_TESTS)
  enable_testing()  # before the examples, which register themselves as tests
endif()
if(EEMC_BUILD_TOOLS)
  add_subdirectory(tools/eemc)
endif()
if(EEMC_BUILD_EXAMPLES AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/examples/CMakeLists.txt)
  add_subdirectory(examples)
endif()
if(EEMC_BUILD_TESTS)
  add_subdirectory(tests)
endif()
if(EEMC_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# Where the shipped models are, for a consumer that builds us in (add_subdirectory, FetchContent): a
# cache entry, because FetchContent adds the directory from inside a function.
set(eemc_MODELS_DIR "${CMAKE_CURRENT_SOURCE_DIR}/models" CACHE INTERNAL "EEMC's shipped model bundle (eemc-models.json)")

if(EEMC_INSTALL)
  include(CMakePackageConfigHelpers)
  # The physics headers need Bullet, which the package does not export: they serve the tools and
  # examples of a source build only.
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN physics EXCLUDE)
  install(TARGETS eemc EXPORT eemcTargets)
  set(EEMC_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/eemc)
  install(EXPORT eemcTargets NAMESPACE eemc:: DESTINATION ${EEMC_CMAKE_DIR})
  set(EEMC_MODELS_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/eemc/models)
  configure_package_config_file(cmake/eemcConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/eemcConfig.cmake INSTALL_DESTINATION ${EEMC_CMAKE_DIR} PATH_VARS EEMC_MODELS_INSTALL_DIR)
  # Header-only: the package fits any architecture.
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/eemcConfigVersion.cmake
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/eemcConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/eemcConfigVersion.cmake
    DESTINATION ${EEMC_CMAKE_DIR})
  # The shipped model bundle, found by consumers through eemc_MODELS_DIR.
  install(DIRECTORY models/ DESTINATION ${EEMC_MODELS_INSTALL_DIR} FILES_MATCHING PATTERN "*.json" PATTERN "*.pack" PATTERN "REPORT.md")
  install(FILES LICENSE README.md CHANGELOG.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
endif()
