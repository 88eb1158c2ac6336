# Builds the consumer projects against EEMC: tests/consumer/project (the whole library) installed +
# find_package and through add_subdirectory; tests/consumer/pack_game (a game that loads the pack and
# runs controllers) against an install of the library and the pack alone, and through FetchContent,
# both where Eigen and nlohmann_json cannot be found.
# Invoked by CTest with -DEEMC_SOURCE_DIR=... -DWORK_DIR=...
file(REMOVE_RECURSE ${WORK_DIR})
set(project_dir ${EEMC_SOURCE_DIR}/tests/consumer/project)
set(game_dir ${EEMC_SOURCE_DIR}/tests/consumer/pack_game)
# What a game without those libraries looks like to CMake: find_package(Eigen3) and
# find_package(nlohmann_json) find nothing, though both are installed on this machine.
set(no_heavy_packages -DCMAKE_DISABLE_FIND_PACKAGE_Eigen3=ON -DCMAKE_DISABLE_FIND_PACKAGE_nlohmann_json=ON)

function(run)
  execute_process(COMMAND ${ARGV} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "command failed (${rc}): ${ARGV}\n${out}\n${err}")
  endif()
  message(STATUS "${out}")
endfunction()

# The bytes of every file under `dir`.
function(bytes_under dir out_var)
  file(GLOB_RECURSE files LIST_DIRECTORIES false ${dir}/*)
  set(total 0)
  foreach(f ${files})
    file(SIZE ${f} size)
    math(EXPR total "${total} + ${size}")
  endforeach()
  set(${out_var} ${total} PARENT_SCOPE)
endfunction()

# Builds pack_game in `build_dir` (configured already) and refuses it if any of its files opened an
# Eigen or nlohmann/json header: the build's output lists every header each file includes (-H).
function(build_pack_game build_dir)
  execute_process(COMMAND ${CMAKE_COMMAND} --build ${build_dir} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "pack_game failed to build in ${build_dir}:\n${out}\n${err}")
  endif()
  set(trace "${out}${err}")
  # The trace must be there for its absence of heavy headers to mean anything.
  foreach(expected "eemc/io/model_pack.hpp" "eemc/emotion_controller.hpp" "eemc/io/impl/model_pack_codec.hpp" "glm/")
    string(FIND "${trace}" "${expected}" at)
    if(at EQUAL -1)
      message(FATAL_ERROR "pack_game's build output lists no ${expected}: the header trace (-H) is missing\n${trace}")
    endif()
  endforeach()
  foreach(heavy "/eigen3/" "/Eigen/" "/nlohmann/")
    string(FIND "${trace}" "${heavy}" at)
    if(at GREATER -1)
      message(FATAL_ERROR "pack_game included a ${heavy} header:\n${trace}")
    endif()
  endforeach()
  message(STATUS "pack_game (${build_dir}): built without one Eigen or nlohmann/json header")
endfunction()

# 1. Install the library into a prefix, all of it; and into another only the components a game takes.
run(${CMAKE_COMMAND} -S ${EEMC_SOURCE_DIR} -B ${WORK_DIR}/eemc-build -DEEMC_BUILD_TOOLS=OFF -DEEMC_BUILD_TESTS=OFF
    -DEEMC_BUILD_BENCH=OFF -DEEMC_BUILD_EXAMPLES=OFF -DEEMC_INSTALL=ON -DCMAKE_INSTALL_PREFIX=${WORK_DIR}/prefix)
run(${CMAKE_COMMAND} --install ${WORK_DIR}/eemc-build)
foreach(f share/cmake/eemc/eemcConfig.cmake share/cmake/eemc/eemcConfigVersion.cmake include/eemc/eemc.hpp
          share/eemc/models/eemc-models.json share/eemc/models/expression.json share/eemc/models/eemc-models.pack
          share/doc/eemc/LICENSE)
  if(NOT EXISTS ${WORK_DIR}/prefix/${f})
    message(FATAL_ERROR "install is missing ${f}")
  endif()
endforeach()
if(EXISTS ${WORK_DIR}/prefix/include/eemc/physics)
  message(FATAL_ERROR "install ships include/eemc/physics, which needs Bullet the package does not export")
endif()

set(game_prefix ${WORK_DIR}/prefix-game)
run(${CMAKE_COMMAND} --install ${WORK_DIR}/eemc-build --component library --prefix ${game_prefix})
bytes_under(${game_prefix} library_bytes)
run(${CMAKE_COMMAND} --install ${WORK_DIR}/eemc-build --component models-pack --prefix ${game_prefix})
bytes_under(${game_prefix}/share/eemc/models pack_bytes)
file(GLOB game_json ${game_prefix}/share/eemc/models/*.json)
if(game_json OR NOT EXISTS ${game_prefix}/share/eemc/models/eemc-models.pack OR NOT EXISTS ${game_prefix}/include/eemc/emotion_controller.hpp)
  message(FATAL_ERROR "the library and models-pack components should give the headers and the pack, no JSON: ${game_json}")
endif()
run(${CMAKE_COMMAND} --install ${WORK_DIR}/eemc-build --component models-json --prefix ${WORK_DIR}/prefix-json)
bytes_under(${WORK_DIR}/prefix-json json_bytes)
if(EXISTS ${WORK_DIR}/prefix-json/share/eemc/models/eemc-models.pack OR NOT EXISTS ${WORK_DIR}/prefix-json/share/eemc/models/eemc-models.json)
  message(FATAL_ERROR "the models-json component should hold the JSON bundle and not the pack")
endif()
message(STATUS "installed bytes: library ${library_bytes}, models-pack ${pack_bytes}, models-json ${json_bytes}")
# EEMC_INSTALL_JSON_MODELS=OFF: a plain install leaves the JSON bundle out.
run(${CMAKE_COMMAND} -S ${EEMC_SOURCE_DIR} -B ${WORK_DIR}/eemc-build-no-json -DEEMC_BUILD_TOOLS=OFF -DEEMC_BUILD_TESTS=OFF
    -DEEMC_BUILD_BENCH=OFF -DEEMC_BUILD_EXAMPLES=OFF -DEEMC_INSTALL=ON -DEEMC_INSTALL_JSON_MODELS=OFF
    -DCMAKE_INSTALL_PREFIX=${WORK_DIR}/prefix-no-json)
run(${CMAKE_COMMAND} --install ${WORK_DIR}/eemc-build-no-json)
file(GLOB no_json_json ${WORK_DIR}/prefix-no-json/share/eemc/models/*.json)
if(no_json_json OR NOT EXISTS ${WORK_DIR}/prefix-no-json/share/eemc/models/eemc-models.pack)
  message(FATAL_ERROR "EEMC_INSTALL_JSON_MODELS=OFF should install the pack and no JSON: ${no_json_json}")
endif()

# 2. The whole library via find_package(eemc CONFIG REQUIRED).
run(${CMAKE_COMMAND} -S ${project_dir} -B ${WORK_DIR}/via-package -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/via-package)
run(${WORK_DIR}/via-package/consumer)

# 3. Without Eigen and nlohmann_json the whole library is refused (this proves the switches above take
# effect), and the pack game, asking for the runtime component only, builds and runs.
execute_process(COMMAND ${CMAKE_COMMAND} -S ${project_dir} -B ${WORK_DIR}/full-without-deps -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix
                        ${no_heavy_packages} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(FIND "${out}${err}" "Eigen3" names_eigen)
if(rc EQUAL 0 OR names_eigen EQUAL -1)
  message(FATAL_ERROR "find_package(eemc) of the whole library should fail, naming Eigen3, where Eigen3 cannot be found:\n${out}\n${err}")
endif()
execute_process(COMMAND ${CMAKE_COMMAND} -S ${game_dir} -B ${WORK_DIR}/game-unknown-component -DCMAKE_PREFIX_PATH=${game_prefix}
                        -DEEMC_GAME_COMPONENT=pak RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
string(FIND "${out}${err}" "eemc has no component 'pak'" names_component)
if(rc EQUAL 0 OR names_component EQUAL -1)
  message(FATAL_ERROR "find_package(eemc COMPONENTS pak) should fail, naming the component:\n${out}\n${err}")
endif()

run(${CMAKE_COMMAND} -S ${game_dir} -B ${WORK_DIR}/game-via-package -DCMAKE_PREFIX_PATH=${game_prefix} -DCMAKE_BUILD_TYPE=Release
    -DEEMC_GAME_OPTIONAL_COMPONENTS=full ${no_heavy_packages})
build_pack_game(${WORK_DIR}/game-via-package)
run(${WORK_DIR}/game-via-package/pack_game)

# 4. The pack game through FetchContent of the source tree, the same way.
run(${CMAKE_COMMAND} -S ${game_dir} -B ${WORK_DIR}/game-via-fetchcontent -DEEMC_VIA_FETCHCONTENT=${EEMC_SOURCE_DIR} -DCMAKE_BUILD_TYPE=Release
    ${no_heavy_packages})
build_pack_game(${WORK_DIR}/game-via-fetchcontent)
run(${WORK_DIR}/game-via-fetchcontent/pack_game)

# 5. The whole library via add_subdirectory(eemc).
run(${CMAKE_COMMAND} -S ${project_dir} -B ${WORK_DIR}/via-subdir -DEEMC_VIA_SUBDIRECTORY=${EEMC_SOURCE_DIR} -DCMAKE_BUILD_TYPE=Release)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/via-subdir)
run(${WORK_DIR}/via-subdir/consumer)
