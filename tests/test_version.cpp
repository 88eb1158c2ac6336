// version.hpp: the library's version, the same as the CMake project's.
#include <fstream>
#include <sstream>
#include <string>

#include <catch2/catch.hpp>

#include <eemc/version.hpp>

TEST_CASE("version.hpp says the CMake project's version", "[package]") {
  std::string path = EEMC_SOURCE_DIR;  // then append: GCC 12 at -O2 warns falsely (-Warray-bounds) on literal + literal
  path += "/CMakeLists.txt";
  std::ifstream in(path);
  REQUIRE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string cmake = ss.str();
  const auto at = cmake.find("project(eemc VERSION ");
  REQUIRE(at != std::string::npos);
  const auto start = at + std::string("project(eemc VERSION ").size();
  const std::string version = cmake.substr(start, cmake.find_first_of(" \n)", start) - start);
  CHECK(version == eemc::kVersionString);
  CHECK(version == std::to_string(EEMC_VERSION_MAJOR) + "." + std::to_string(EEMC_VERSION_MINOR) + "." + std::to_string(EEMC_VERSION_PATCH));
}
