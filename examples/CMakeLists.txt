# Examples double as headless CTest tests.

# What the BVH examples share: their command line and input (common/example_input.hpp).
add_library(eemc_example_common INTERFACE)
target_include_directories(eemc_example_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(eemc_example_common INTERFACE eemc::eemc eemc_data_dir)
target_compile_definitions(eemc_example_common INTERFACE EEMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(eemc-example-restyle restyle/main.cpp)
target_link_libraries(eemc-example-restyle PRIVATE eemc_example_common eemc_dev_flags)

# The mock game builds as a game would: on eemc::runtime (no JSON parser, no Eigen), with the controller
# and the pack reader each compiled in one file of their own.
add_executable(eemc-example-engine-loop engine_loop/main.cpp engine_loop/controllers.cpp engine_loop/model_pack.cpp)
target_link_libraries(eemc-example-engine-loop PRIVATE eemc::runtime eemc_dev_flags eemc_data_dir)
target_compile_definitions(eemc-example-engine-loop PRIVATE EEMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# The physics example needs Bullet (eemc::physics).
if(TARGET eemc_physics)
  add_executable(eemc-example-physics physics/main.cpp)
  target_link_libraries(eemc-example-physics PRIVATE eemc::physics eemc_example_common eemc_dev_flags)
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

# The interactive viewer (examples/viewer): built when GLFW, OpenGL, Dear ImGui (with the backend
# sources libimgui-dev ships) and zlib are all found. In CI (environment CI set) a missing
# dependency is a failing test, never a quiet skip.
option(EEMC_BUILD_VIEWER "Build eemc-viewer (GLFW + OpenGL 3 + Dear ImGui)" ON)
if(EEMC_BUILD_VIEWER)
  set(EEMC_VIEWER_MISSING "")
  find_package(glfw3 3.3 QUIET)
  if(NOT TARGET glfw)
    list(APPEND EEMC_VIEWER_MISSING "GLFW 3.3 (libglfw3-dev)")
  endif()
  set(OpenGL_GL_PREFERENCE GLVND)
  find_package(OpenGL QUIET)
  if(NOT TARGET OpenGL::GL)
    list(APPEND EEMC_VIEWER_MISSING "OpenGL (libgl-dev)")
  endif()
  find_package(ZLIB QUIET)
  if(NOT TARGET ZLIB::ZLIB)
    list(APPEND EEMC_VIEWER_MISSING "zlib (zlib1g-dev)")
  endif()
  find_package(PkgConfig QUIET)
  if(PKG_CONFIG_FOUND)
    pkg_check_modules(EEMC_IMGUI QUIET imgui)
  endif()
  set(EEMC_IMGUI_BACKENDS_DIR /usr/share/doc/libimgui-dev/examples/backends CACHE PATH "Dear ImGui backend sources (imgui_impl_glfw.cpp, imgui_impl_opengl3.cpp)")
  find_path(EEMC_IMGUI_BACKENDS_INCLUDE_DIR imgui_impl_opengl3.h PATHS ${EEMC_IMGUI_INCLUDE_DIRS} PATH_SUFFIXES backends NO_DEFAULT_PATH)
  if(NOT EEMC_IMGUI_FOUND OR NOT EXISTS ${EEMC_IMGUI_BACKENDS_DIR}/imgui_impl_glfw.cpp OR NOT EXISTS ${EEMC_IMGUI_BACKENDS_DIR}/imgui_impl_opengl3.cpp
     OR NOT EEMC_IMGUI_BACKENDS_INCLUDE_DIR)
    list(APPEND EEMC_VIEWER_MISSING "Dear ImGui with its GLFW/OpenGL3 backend sources (libimgui-dev)")
  endif()
  if(EEMC_VIEWER_MISSING)
    list(JOIN EEMC_VIEWER_MISSING ", " missing)
    message(STATUS "EEMC viewer: not built, missing ${missing} (scripts/install-deps.sh installs them)")
    if(EEMC_BUILD_TESTS AND DEFINED ENV{CI})
      add_test(NAME viewer_dependencies_missing COMMAND ${CMAKE_COMMAND} -E false)
    endif()
  else()
    set(EEMC_IMGUI_BACKEND_SOURCES ${EEMC_IMGUI_BACKENDS_DIR}/imgui_impl_glfw.cpp ${EEMC_IMGUI_BACKENDS_DIR}/imgui_impl_opengl3.cpp)
    set(EEMC_IMGUI_LIBRARIES ${EEMC_IMGUI_LINK_LIBRARIES})
    if(NOT EEMC_IMGUI_LIBRARIES)
      set(EEMC_IMGUI_LIBRARIES ${EEMC_IMGUI_LDFLAGS})
    endif()
    message(STATUS "EEMC viewer: building eemc-viewer (GLFW ${glfw3_VERSION}, Dear ImGui ${EEMC_IMGUI_VERSION})")
    add_subdirectory(viewer)
  endif()
endif()
