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
find_package(glm REQUIRED)
# Eigen and nlohmann/json serve the whole library (eemc::eemc: the JSON model readers, the tools);
# eemc::runtime, what a game that loads the pack and runs controllers needs, uses neither. A parent
# project without them still gets eemc::runtime.
if(EEMC_IS_TOP_LEVEL OR EEMC_BUILD_TOOLS OR EEMC_BUILD_TESTS OR EEMC_BUILD_BENCH OR EEMC_BUILD_EXAMPLES OR EEMC_INSTALL)
  set(EEMC_FULL_LOOKUP REQUIRED)
else()
  set(EEMC_FULL_LOOKUP QUIET)
endif()
find_package(Eigen3 3.3 ${EEMC_FULL_LOOKUP} NO_MODULE)
find_package(nlohmann_json 3.9 ${EEMC_FULL_LOOKUP})

# The per-frame runtime: the controller, the models and the pack reader, whose body one source file of
# the game compiles (#define EEMC_MODEL_PACK_IMPLEMENTATION before #include <eemc/io/model_pack.hpp>).
add_library(eemc_runtime INTERFACE)
add_library(eemc::runtime ALIAS eemc_runtime)
set_target_properties(eemc_runtime PROPERTIES EXPORT_NAME runtime)
target_compile_features(eemc_runtime INTERFACE cxx_std_20)
target_include_directories(eemc_runtime INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# No glm macros are set for consumers: the headers use only glm's stable API (no GLM_ENABLE_EXPERIMENTAL)
# and build with the game's own glm settings (GLM_FORCE_INTRINSICS included; a test builds that way).
target_link_libraries(eemc_runtime INTERFACE glm::glm)

# The whole library, header-only: the pack reader compiles inline wherever it is included.
if(TARGET Eigen3::Eigen AND TARGET nlohmann_json::nlohmann_json)
  add_library(eemc INTERFACE)
  add_library(eemc::eemc ALIAS eemc)
  target_link_libraries(eemc INTERFACE eemc_runtime Eigen3::Eigen nlohmann_json::nlohmann_json)
  target_compile_definitions(eemc INTERFACE EEMC_MODEL_PACK_HEADER_ONLY)
else()
  message(STATUS "eemc: Eigen3 or nlohmann_json not found: only eemc::runtime (the controller and the pack reader), no eemc::eemc")
endif()

# Physics (docs/physics.md): Bullet's btMultiBody humanoid, a separate target because it needs Bullet
# (Debian: libbullet-dev). Its headers live in include/eemc/physics/ and are not in <eemc/eemc.hpp>.
option(EEMC_BUILD_PHYSICS "Build the Bullet physics character (eemc::physics) when Bullet is found" ON)
if(EEMC_BUILD_PHYSICS)
  find_package(Bullet QUIET)
  if(BULLET_FOUND AND TARGET eemc)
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

# Install components: `library` (headers, CMake package, licence), `models-pack` (the pack a game
# ships, 2.8 MB) and `models-json` (the JSON bundle the trainer writes and the pack is made from,
# 7.1 MB). A plain install takes all three; a game takes the first two alone with
# `cmake --install <build> --component library` and `--component models-pack`.
option(EEMC_INSTALL_JSON_MODELS "Install the JSON model bundle (component models-json) beside the pack" ON)
if(EEMC_INSTALL)
  include(CMakePackageConfigHelpers)
  # The physics headers need Bullet, which the package does not export: they serve the tools and
  # examples of a source build only.
  install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT library PATTERN physics EXCLUDE)
  install(TARGETS eemc_runtime EXPORT eemcRuntimeTargets)
  install(TARGETS eemc EXPORT eemcTargets)
  set(EEMC_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/eemc)
  # Two export files, so that the runtime component's targets name neither Eigen nor nlohmann_json.
  install(EXPORT eemcRuntimeTargets NAMESPACE eemc:: DESTINATION ${EEMC_CMAKE_DIR} COMPONENT library)
  install(EXPORT eemcTargets NAMESPACE eemc:: DESTINATION ${EEMC_CMAKE_DIR} COMPONENT library)
  set(EEMC_MODELS_INSTALL_DIR ${CMAKE_INSTALL_DATADIR}/eemc/models)
  configure_package_config_file(cmake/eemcConfig.cmake.in
    ${CMAKE_CURRENT_BINARY_DIR}/eemcConfig.cmake INSTALL_DESTINATION ${EEMC_CMAKE_DIR} PATH_VARS EEMC_MODELS_INSTALL_DIR)
  # Header-only: the package fits any architecture.
  write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/eemcConfigVersion.cmake
    COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
  install(FILES ${CMAKE_CURRENT_BINARY_DIR}/eemcConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/eemcConfigVersion.cmake
    DESTINATION ${EEMC_CMAKE_DIR} COMPONENT library)
  # The shipped model bundle, found by consumers through eemc_MODELS_DIR.
  install(FILES models/eemc-models.pack DESTINATION ${EEMC_MODELS_INSTALL_DIR} COMPONENT models-pack)
  if(EEMC_INSTALL_JSON_MODELS)
    install(DIRECTORY models/ DESTINATION ${EEMC_MODELS_INSTALL_DIR} COMPONENT models-json
            FILES_MATCHING PATTERN "*.json" PATTERN "REPORT.md")
  endif()
  install(FILES LICENSE README.md CHANGELOG.md DESTINATION ${CMAKE_INSTALL_DOCDIR} COMPONENT library)
endif()
