# eemc-viewer: GLFW + OpenGL 3.3 + Dear ImGui (Debian libglfw3-dev, libgl-dev, libimgui-dev; the
# ImGui GLFW/OpenGL3 backends are compiled from the sources libimgui-dev ships as documentation).
# Included by examples/CMakeLists.txt only when every dependency was found.
add_executable(eemc-viewer main.cpp ${EEMC_IMGUI_BACKEND_SOURCES})
target_include_directories(eemc-viewer PRIVATE ${EEMC_IMGUI_INCLUDE_DIRS} ${EEMC_IMGUI_BACKENDS_INCLUDE_DIR})
target_link_libraries(eemc-viewer PRIVATE eemc::eemc eemc_dev_flags eemc_render glfw OpenGL::GL ${EEMC_IMGUI_LIBRARIES})
target_compile_definitions(eemc-viewer PRIVATE EEMC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Third-party backend sources: no warnings flags of ours.
set_source_files_properties(${EEMC_IMGUI_BACKEND_SOURCES} PROPERTIES COMPILE_OPTIONS "-w")
# Physics mode (physics_source.hpp) when the Bullet character was built; else the toggle stays disabled.
if(TARGET eemc_physics)
  target_link_libraries(eemc-viewer PRIVATE eemc::physics)
  target_compile_definitions(eemc-viewer PRIVATE EEMC_VIEWER_HAVE_PHYSICS=1)
  message(STATUS "EEMC viewer: physics mode enabled (eemc::physics)")
else()
  message(STATUS "EEMC viewer: physics mode disabled (no eemc::physics: Bullet not found or EEMC_BUILD_PHYSICS=OFF)")
endif()

add_executable(eemc-viewer-check screenshot_check.cpp)
target_link_libraries(eemc-viewer-check PRIVATE eemc::eemc eemc_dev_flags eemc_render)

if(EEMC_BUILD_TESTS)
  # No display: a clear one-line error and no PNG (needs no X server).
  add_test(NAME viewer_without_display_fails_cleanly
    COMMAND ${CMAKE_COMMAND} -E env DISPLAY= WAYLAND_DISPLAY= $<TARGET_FILE:eemc-viewer> --screenshot ${CMAKE_CURRENT_BINARY_DIR}/no-display.png)
  set_tests_properties(viewer_without_display_fails_cleanly PROPERTIES WILL_FAIL TRUE)
  find_program(EEMC_XVFB_RUN xvfb-run)
  if(EEMC_XVFB_RUN)
    set(shot ${CMAKE_CURRENT_BINARY_DIR}/viewer-test.png)
    add_test(NAME viewer_screenshot
      COMMAND ${CMAKE_COMMAND} -DXVFB_RUN=${EEMC_XVFB_RUN} -DVIEWER=$<TARGET_FILE:eemc-viewer>
              -DCHECK=$<TARGET_FILE:eemc-viewer-check> -DOUT=${shot} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_screenshot_test.cmake)
    set_tests_properties(viewer_screenshot PROPERTIES TIMEOUT 300)
    if(TARGET eemc_physics)
      # Physics mode: the Sad edit on the simulated body; the run must report the simulation active.
      add_test(NAME viewer_physics_screenshot
        COMMAND ${CMAKE_COMMAND} -DXVFB_RUN=${EEMC_XVFB_RUN} -DVIEWER=$<TARGET_FILE:eemc-viewer>
                -DCHECK=$<TARGET_FILE:eemc-viewer-check> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/viewer-physics-test.png
                -P ${CMAKE_CURRENT_SOURCE_DIR}/run_physics_screenshot_test.cmake)
      set_tests_properties(viewer_physics_screenshot PROPERTIES TIMEOUT 300)
    endif()
    # The check must be able to fail: a contact sheet has figures but no ImGui panel and no blue/orange pair in 3D.
    add_test(NAME viewer_check_rejects_non_viewer_image
      COMMAND eemc-viewer-check ${PROJECT_SOURCE_DIR}/docs/images/before-after.png)
    set_tests_properties(viewer_check_rejects_non_viewer_image PROPERTIES WILL_FAIL TRUE)
  elseif(DEFINED ENV{CI})
    # CI must not pass quietly without the screenshot test.
    add_test(NAME viewer_screenshot_needs_xvfb_run COMMAND ${CMAKE_COMMAND} -E false)
  else()
    message(STATUS "EEMC viewer: xvfb-run not found, the headless screenshot test is not registered")
  endif()
endif()
