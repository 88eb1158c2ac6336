# The readings a game branches on (every keyframe's PAD and label margin, the fitted coefficients and the
# effort; from double poses and from an engine's float poses) agree to 1e-4 across the toolchains an
# engine may use: portable_use.cpp built with GCC (the reference), Clang with libstdc++ and Clang with
# libc++, each compared with the reference's readings.
# cmake -DGXX=g++ -DCLANGXX=clang++ -DSOURCE_DIR=<repo> -DWORK_DIR=<dir> -P compare_toolchain_readings.cmake
set(script ${CMAKE_CURRENT_LIST_DIR}/run_portable_build.cmake)
function(run_build name compiler flags reference)
  set(extra "")
  if(reference)
    set(extra -DREADINGS_REFERENCE=${reference})
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -DCOMPILER=${compiler} "-DFLAGS=${flags}" -DSOURCE_DIR=${SOURCE_DIR} -DWORK_DIR=${WORK_DIR}/${name}
                          ${extra} -P ${script}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "${name}: ${out}${err}")
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${name} failed")
  endif()
endfunction()
run_build(gcc ${GXX} "" "")
run_build(clang ${CLANGXX} "" ${WORK_DIR}/gcc/readings.txt)
run_build(clang_libcxx ${CLANGXX} "-stdlib=libc++" ${WORK_DIR}/gcc/readings.txt)
