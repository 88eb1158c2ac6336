# Examples double as headless CTest tests.
add_executable(eemc-example-restyle restyle/main.cpp)
target_link_libraries(eemc-example-restyle PRIVATE eemc::eemc eemc_dev_flags)
target_compile_definitions(eemc-example-restyle PRIVATE EEMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(eemc-example-engine-loop engine_loop/main.cpp)
target_link_libraries(eemc-example-engine-loop PRIVATE eemc::eemc eemc_dev_flags)
target_compile_definitions(eemc-example-engine-loop PRIVATE EEMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The physics example needs Bullet (eemc::physics).
if(TARGET eemc_physics)
  add_executable(eemc-example-physics physics/main.cpp)
  target_link_libraries(eemc-example-physics PRIVATE eemc::physics eemc_dev_flags)
  target_compile_definitions(eemc-example-physics PRIVATE EEMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()

if(EEMC_BUILD_TESTS)
  if(TARGET eemc-example-physics)
    file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/physics-out)
    add_test(NAME example_physics COMMAND eemc-example-physics --seconds 4 --out ${CMAKE_CURRENT_BINARY_DIR}/physics-out)
  endif()
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/restyle-out)
  add_test(NAME example_restyle COMMAND eemc-example-restyle --out ${CMAKE_CURRENT_BINARY_DIR}/restyle-out)
  add_test(NAME example_engine_loop COMMAND eemc-example-engine-loop)
endif()
