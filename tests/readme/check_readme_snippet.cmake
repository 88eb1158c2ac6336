# The README's "In a game" snippet compiles without a warning when pasted into a game's function:
# the first ```cpp block after "## In a game", its #include lines at the top of a file, the rest as the
# body of a function that has the game's skeleton, buffers and logger (readme_game_prelude.hpp).
# Run as: cmake -DCOMPILER=<c++> -DSOURCE_DIR=<repo> -DWORK_DIR=<dir> -P check_readme_snippet.cmake
file(READ ${SOURCE_DIR}/README.md readme)
string(FIND "${readme}" "\n## In a game\n" section)
if(section EQUAL -1)
  message(FATAL_ERROR "README.md has no \"## In a game\" section")
endif()
string(SUBSTRING "${readme}" ${section} -1 readme)
string(FIND "${readme}" "```cpp\n" open)
if(open EQUAL -1)
  message(FATAL_ERROR "README.md's \"In a game\" section has no ```cpp block")
endif()
math(EXPR open "${open} + 7")
string(SUBSTRING "${readme}" ${open} -1 readme)
string(FIND "${readme}" "```" close)
string(SUBSTRING "${readme}" 0 ${close} snippet)
# One line per list element; the code's own ';' travel as a placeholder meanwhile.
string(REPLACE ";" "@SEMICOLON@" snippet "${snippet}")
string(REPLACE "\n" ";" lines "${snippet}")
set(includes "")
set(body "")
foreach(line IN LISTS lines)
  string(REPLACE "@SEMICOLON@" ";" line "${line}")
  if(line MATCHES "^#include ")
    string(APPEND includes "${line}\n")
  else()
    string(APPEND body "  ${line}\n")
  endif()
endforeach()
file(MAKE_DIRECTORY ${WORK_DIR})
set(tu ${WORK_DIR}/readme_in_a_game.cpp)
file(WRITE ${tu} "#include \"readme/readme_game_prelude.hpp\"\n${includes}\nnamespace game {\n\n"
                 "int onFrame(const std::string& modelsDir, const MySkeleton& skeleton, const Frame& frame) {\n"
                 "  const auto& [baselineTranslations, baselineRotations, editedTranslations, editedRotations, dt] = frame;\n"
                 "${body}  return 0;\n}\n\n}  // namespace game\n")
execute_process(COMMAND ${COMPILER} -std=c++20 -fsyntax-only -Werror -Wall -Wextra -Wpedantic -I${SOURCE_DIR}/include -I${SOURCE_DIR}/tests
                        ${tu}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "README.md's \"In a game\" snippet does not compile clean when pasted (${tu}):\n${err}")
endif()
message(STATUS "README.md's \"In a game\" snippet compiles with -Wall -Wextra -Wpedantic -Werror")
