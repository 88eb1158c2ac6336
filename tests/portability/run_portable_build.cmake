# Builds tests/portability/portable_use.cpp with one toolchain and runs it on the shipped models; with
# READINGS_REFERENCE (another build's readings.txt) it also compares its readings with those.
# cmake -DCOMPILER=clang++ "-DFLAGS=-stdlib=libc++" -DSOURCE_DIR=<repo> -DWORK_DIR=<dir> [-DREADINGS_REFERENCE=<file>] -P run_portable_build.cmake
file(MAKE_DIRECTORY ${WORK_DIR})
separate_arguments(flags UNIX_COMMAND "${FLAGS}")
execute_process(
  COMMAND ${COMPILER} -std=c++20 -O1 -Werror -Wall ${flags} -I${SOURCE_DIR}/include
          ${SOURCE_DIR}/tests/portability/portable_use.cpp -o ${WORK_DIR}/portable_use
  RESULT_VARIABLE built OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT built EQUAL 0)
  message(FATAL_ERROR "${COMPILER} ${FLAGS}: the build failed:\n${out}${err}")
endif()
execute_process(COMMAND ${WORK_DIR}/portable_use ${SOURCE_DIR}/models ${WORK_DIR} ${READINGS_REFERENCE}
                RESULT_VARIABLE ran OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "${out}${err}")
if(NOT ran EQUAL 0)
  message(FATAL_ERROR "${COMPILER} ${FLAGS}: portable_use failed (${ran})")
endif()
