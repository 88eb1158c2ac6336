# The headers a game's per-frame code includes parse no JSON library, no linear algebra library and no
# file streams: <eemc/emotion_controller.hpp> and <eemc/io/model_pack.hpp> (which only declares the
# pack reader) must not pull in nlohmann/json, Eigen, <filesystem> or <fstream>.
# Run as: cmake -DCOMPILER=<c++> -DSOURCE_DIR=<repo> -DWORK_DIR=<dir> -P check_light_headers.cmake
file(MAKE_DIRECTORY ${WORK_DIR})
foreach(header eemc/emotion_controller.hpp eemc/io/model_pack.hpp)
  string(MAKE_C_IDENTIFIER ${header} name)
  set(tu ${WORK_DIR}/${name}.cpp)
  file(WRITE ${tu} "#include <${header}>\n")
  execute_process(COMMAND ${COMPILER} -std=c++20 -H -fsyntax-only -I${SOURCE_DIR}/include ${tu}
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE included)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${header} does not compile alone:\n${included}")
  endif()
  # -H lists one included file a line; the check means something only if the list is there.
  string(FIND "${included}" "/eemc/core/result.hpp" listed)
  if(listed EQUAL -1)
    message(FATAL_ERROR "${COMPILER} -H listed no included headers:\n${included}")
  endif()
  foreach(heavy nlohmann Eigen)
    string(FIND "${included}" "/${heavy}/" at)
    if(at GREATER -1)
      message(FATAL_ERROR "${header} includes ${heavy} headers:\n${included}")
    endif()
  endforeach()
  foreach(stream filesystem fstream)
    if("${included}\n" MATCHES "/${stream}\n")
      message(FATAL_ERROR "${header} includes <${stream}>:\n${included}")
    endif()
  endforeach()
  message(STATUS "${header}: no nlohmann/json, no Eigen, no <filesystem>, no <fstream>")
endforeach()
