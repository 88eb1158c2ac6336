# Every C++ file of ours follows .clang-format: any finding of `clang-format --dry-run` fails.
# Run as: cmake -DCLANG_FORMAT=<clang-format> -DSOURCE_DIR=<repo> -P check_format.cmake
set(files "")
foreach(dir include tools tests bench examples)
  file(GLOB_RECURSE found ${SOURCE_DIR}/${dir}/*.hpp ${SOURCE_DIR}/${dir}/*.cpp ${SOURCE_DIR}/${dir}/*.h)
  list(APPEND files ${found})
endforeach()
list(FILTER files EXCLUDE REGEX "^${SOURCE_DIR}/tests/data/")
list(LENGTH files count)
execute_process(COMMAND ${CLANG_FORMAT} --dry-run --Werror ${files} RESULT_VARIABLE rc ERROR_VARIABLE findings)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "clang-format finds ${count} files not formatted (run clang-format -i on them):\n${findings}")
endif()
message(STATUS "${count} files formatted")
