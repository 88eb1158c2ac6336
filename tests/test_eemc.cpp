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
  // Every public header: the top level and each module folder, but not the bodies in impl/ nor physics/
  // (it needs Bullet, which the umbrella header does not).
  int headers = 0, modules = 0;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    const std::string name = std::filesystem::relative(e.path(), dir).generic_string();
    if (e.is_directory() && name.find('/') == std::string::npos && name != "impl" && name != "physics") ++modules;
    if (e.path().extension() != ".hpp" || name == "eemc.hpp") continue;
    if (name.find("impl/") != std::string::npos || name.rfind("physics/", 0) == 0) continue;
    ++headers;
    INFO(name);
    CHECK(umbrella.find("#include <eemc/" + name + ">") != std::string::npos);
  }
  CHECK(headers >= 50);
  CHECK(modules >= 9);
}
