cmake_minimum_required(VERSION 3.16)
project(eemc_pack_game LANGUAGES CXX)
# A game that loads the pack and runs controllers, built by run_consumer_test.cmake where Eigen and
# nlohmann_json cannot be found (CMAKE_DISABLE_FIND_PACKAGE_*): against an install of the library and
# the pack alone (find_package ... COMPONENTS runtime), and through FetchContent.
if(EEMC_VIA_FETCHCONTENT)
  include(FetchContent)
  FetchContent_Declare(eemc SOURCE_DIR ${EEMC_VIA_FETCHCONTENT})
  FetchContent_MakeAvailable(eemc)
else()
  # run_consumer_test.cmake also asks for a component that does not exist, which must be refused.
  # It may also ask for the whole library as an optional component, which must then be left out.
  set(EEMC_GAME_COMPONENT runtime CACHE STRING "The eemc component the game asks for")
  set(EEMC_GAME_OPTIONAL_COMPONENTS "" CACHE STRING "Optional eemc components the game asks for")
  find_package(eemc CONFIG REQUIRED COMPONENTS ${EEMC_GAME_COMPONENT} OPTIONAL_COMPONENTS ${EEMC_GAME_OPTIONAL_COMPONENTS})
  if(EEMC_GAME_OPTIONAL_COMPONENTS STREQUAL "full" AND eemc_full_FOUND)
    message(FATAL_ERROR "pack_game: the optional component full was found without Eigen and nlohmann_json")
  endif()
endif()

# What the runtime target brings, all of it: glm and EEMC's own headers, nothing else.
foreach(heavy eemc::eemc Eigen3::Eigen nlohmann_json::nlohmann_json)
  if(TARGET ${heavy})
    message(FATAL_ERROR "pack_game: ${heavy} exists, though the game asked for the runtime only")
  endif()
endforeach()
get_target_property(runtime_links eemc::runtime INTERFACE_LINK_LIBRARIES)
if(NOT runtime_links STREQUAL "glm::glm")
  message(FATAL_ERROR "pack_game: eemc::runtime links '${runtime_links}', expected glm::glm alone")
endif()
get_target_property(runtime_includes eemc::runtime INTERFACE_INCLUDE_DIRECTORIES)
set(glm_includes "")
if(TARGET glm::glm)  # through FetchContent, glm's imported target lives in EEMC's directory
  get_target_property(glm_includes glm::glm INTERFACE_INCLUDE_DIRECTORIES)
endif()
get_target_property(runtime_definitions eemc::runtime INTERFACE_COMPILE_DEFINITIONS)
if(runtime_definitions)
  message(FATAL_ERROR "pack_game: eemc::runtime sets '${runtime_definitions}': its pack reader must be compiled once, by the game")
endif()
message(STATUS "pack_game: eemc::runtime links ${runtime_links}, includes ${runtime_includes} (glm: ${glm_includes})")

add_executable(pack_game main.cpp model_pack.cpp)
target_link_libraries(pack_game PRIVATE eemc::runtime)
# Every header each file opens, on the build's output: run_consumer_test.cmake refuses the build if
# one of them is Eigen's or nlohmann/json's.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(pack_game PRIVATE -H)
else()
  message(FATAL_ERROR "pack_game: the header check needs GCC or Clang (-H)")
endif()
if(NOT EXISTS "${eemc_MODELS_DIR}/eemc-models.pack")
  message(FATAL_ERROR "eemc_MODELS_DIR (${eemc_MODELS_DIR}) holds no eemc-models.pack")
endif()
target_compile_definitions(pack_game PRIVATE EEMC_GAME_PACK="${eemc_MODELS_DIR}/eemc-models.pack")
