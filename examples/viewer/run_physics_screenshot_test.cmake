# CTest driver of viewer_physics_screenshot: headless render in physics mode (--physics) under
# xvfb-run, then the pixel check. The viewer must report that the simulation was active, ran for
# the frames' time and did not fall. -DPHYSICS_FLAG=OFF drops --physics (to see the test fail).
file(REMOVE ${OUT})
set(flag --physics)
if(DEFINED PHYSICS_FLAG AND NOT PHYSICS_FLAG)
  set(flag)
endif()
execute_process(
  COMMAND ${XVFB_RUN} -a -s "-screen 0 1280x720x24" ${VIEWER} --screenshot ${OUT} --frames 60 --emotion sad ${flag}
  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err TIMEOUT 240)
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "eemc-viewer --screenshot --physics failed (exit ${rc})")
endif()
if(NOT out MATCHES "physics: active, simulated ([0-9]+\\.[0-9]+) s, fell no")
  message(FATAL_ERROR "the run does not report an active physics simulation that did not fall")
endif()
# 60 frames of the 30 fps bundled walk: about 2 s of simulated time.
if(CMAKE_MATCH_1 LESS 1.5)
  message(FATAL_ERROR "the simulation advanced only ${CMAKE_MATCH_1} s in 60 frames (expected about 2 s)")
endif()
if(NOT EXISTS ${OUT})
  message(FATAL_ERROR "no screenshot written")
endif()
execute_process(COMMAND ${CHECK} ${OUT} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message("${out}${err}")
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the physics-mode screenshot lacks character or UI pixels")
endif()
