#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>

#include <eemc/eemc.hpp>

TEST_CASE("Umbrella header includes every public header", "[package]") {
  const std::filesystem::path dir = std::filesystem::path(EEMC_SOURCE_DIR) / "include" / "eemc";
  std::ifstream in(dir / "eemc.hpp");
  REQUIRE(in);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string umbrella = ss.str();
  int headers = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (e.path().extension() != ".hpp" || name == "eemc.hpp") continue;
    ++headers;
    INFO(name);
    CHECK(umbrella.find("#include <eemc/" + name + ">") != std::string::npos);
  }
  CHECK(headers >= 10);
}

TEST_CASE("version.hpp says the CMake project's version", "[package]") {
  std::ifstream in(std::string(EEMC_SOURCE_DIR) + "/CMakeLists.txt");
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
