# Builds tests/consumer/project against EEMC twice: installed + find_package, and add_subdirectory.
# Invoked by CTest with -DEEMC_SOURCE_DIR=... -DWORK_DIR=...
file(REMOVE_RECURSE ${WORK_DIR})
set(project_dir ${EEMC_SOURCE_DIR}/tests/consumer/project)

function(run)
  execute_process(COMMAND ${ARGV} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGV}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()

# 1. Install the library alone into a prefix.
run(${CMAKE_COMMAND} -S ${EEMC_SOURCE_DIR} -B ${WORK_DIR}/eemc-build -DEEMC_BUILD_TOOLS=OFF -DEEMC_BUILD_TESTS=OFF
    -DEEMC_BUILD_BENCH=OFF -DEEMC_BUILD_EXAMPLES=OFF -DEEMC_INSTALL=ON -DCMAKE_INSTALL_PREFIX=${WORK_DIR}/prefix)
run(${CMAKE_COMMAND} --install ${WORK_DIR}/eemc-build)
foreach(f share/cmake/eemc/eemcConfig.cmake share/cmake/eemc/eemcConfigVersion.cmake include/eemc/eemc.hpp
          share/eemc/models/eemc-models.json share/eemc/models/expression.json share/doc/eemc/LICENSE)
  if(NOT EXISTS ${WORK_DIR}/prefix/${f})
    message(FATAL_ERROR "install is missing ${f}")
  endif()
endforeach()

if(EXISTS ${WORK_DIR}/prefix/include/eemc/physics)
  message(FATAL_ERROR "install ships include/eemc/physics, which needs Bullet the package does not export")
endif()

# 2. Consumer via find_package(eemc CONFIG REQUIRED).
run(${CMAKE_COMMAND} -S ${project_dir} -B ${WORK_DIR}/via-package -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/via-package)
run(${WORK_DIR}/via-package/consumer)

# 3. Consumer via add_subdirectory(eemc).
run(${CMAKE_COMMAND} -S ${project_dir} -B ${WORK_DIR}/via-subdir -DEEMC_VIA_SUBDIRECTORY=${EEMC_SOURCE_DIR} -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/via-subdir)
run(${WORK_DIR}/via-subdir/consumer)
