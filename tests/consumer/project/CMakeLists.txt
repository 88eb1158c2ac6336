cmake_minimum_required(VERSION 3.16)
project(eemc_consumer LANGUAGES CXX)
# Built twice by run_consumer_test.cmake: against the installed package and via add_subdirectory.
if(EEMC_VIA_SUBDIRECTORY)
  add_subdirectory(${EEMC_VIA_SUBDIRECTORY} eemc)
else()
  find_package(eemc CONFIG REQUIRED)
endif()
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE eemc::eemc)
# Both ways of getting EEMC say where its models are.
foreach(file eemc-models.json eemc-models.pack)
  if(NOT EXISTS "${eemc_MODELS_DIR}/${file}")
    message(FATAL_ERROR "eemc_MODELS_DIR (${eemc_MODELS_DIR}) holds no ${file}")
  endif()
endforeach()
target_compile_definitions(consumer PRIVATE EEMC_CONSUMER_MODELS="${eemc_MODELS_DIR}/eemc-models.json"
                                            EEMC_CONSUMER_PACK="${eemc_MODELS_DIR}/eemc-models.pack")
