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
  int headers = 0, io = 0;
  for (const std::string sub : {"", "io/"}) {
    for (const auto& e : std::filesystem::directory_iterator(dir / sub)) {
      const std::string name = sub + e.path().filename().string();
      if (e.path().extension() != ".hpp" || name == "eemc.hpp") continue;
      ++(sub.empty() ? headers : io);
      INFO(name);
      CHECK(umbrella.find("#include <eemc/" + name + ">") != std::string::npos);
    }
  }
  CHECK(headers >= 10);
  CHECK(io >= 5);
}
