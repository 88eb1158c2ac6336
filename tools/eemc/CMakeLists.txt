# The CLI target is eemc-cli (the name eemc belongs to the library); the binary is <build>/bin/eemc.
file(GLOB EEMC_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(eemc-cli ${EEMC_CLI_SOURCES})
set_target_properties(eemc-cli PROPERTIES OUTPUT_NAME eemc)
target_link_libraries(eemc-cli PRIVATE eemc::eemc eemc_dev_flags eemc_data_dir)
target_compile_definitions(eemc-cli PRIVATE EEMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_precompile_headers(eemc-cli PRIVATE <nlohmann/json.hpp> <Eigen/Core> <glm/gtc/quaternion.hpp> <string> <vector>)
if(TARGET eemc_physics)
  target_link_libraries(eemc-cli PRIVATE eemc::physics)
  target_compile_definitions(eemc-cli PRIVATE EEMC_HAVE_PHYSICS=1)
endif()
# `eemc render` writes PNGs: zlib deflates them (Debian zlib1g-dev).
find_package(ZLIB REQUIRED)
target_link_libraries(eemc-cli PRIVATE ZLIB::ZLIB)
