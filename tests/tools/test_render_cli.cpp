// eemc render: a contact sheet of a bundled clip has figure pixels; bad input fails cleanly and
// leaves no PNG behind.
#include <filesystem>
#include <fstream>

#include <catch2/catch.hpp>

#include "support/png_test_decode.hpp"
#include "support/shared_data.hpp"

using eemc::test::runCommand;

namespace {
const std::string kCli = EEMC_CLI_PATH;

std::string sampleWalk() {
  const std::string path = eemc::test::tmpPath("render_cli_walk.bvh");
  const auto r = runCommand(kCli + " sample-walk -o " + path + " --seconds 3");
  INFO(r.output);
  REQUIRE(r.status == 0);
  return path;
}
}  // namespace

TEST_CASE("CLI render: a bundled walk becomes a sheet with figures, ground and labels", "[render][cli]") {
  const std::string in = sampleWalk();
  const std::string out = eemc::test::tmpPath("render_cli.png");
  std::filesystem::remove(out);
  const auto r = runCommand(kCli + " render " + in + " " + in + " -o " + out + " --frames 5 --labels base,edit --ghost --title 'two rows'");
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.output, Catch::Contains("2 clips x 5 frames"));
  const auto png = eemc::test::decodePngFile(out);
  CHECK(png.width > 5 * 130);
  CHECK(png.height > 2 * 230);
  // Not blank, not one colour: figure colours (blue baseline, orange edit), dark label ink, background.
  int blue = 0, orange = 0, ink = 0, background = 0;
  for (int y = 0; y < png.height; ++y)
    for (int x = 0; x < png.width; ++x) {
      const auto p = png.at(x, y);
      if (p[2] > p[0] + 40 && p[2] > 80) ++blue;
      if (p[0] > p[2] + 80 && p[0] > 140) ++orange;
      if (p[0] < 60 && p[1] < 60 && p[2] < 60) ++ink;
      if (p[0] > 240 && p[1] > 240 && p[2] > 240) ++background;
    }
  INFO("blue " << blue << " orange " << orange << " ink " << ink << " background " << background);
  CHECK(blue > 5 * 800);
  CHECK(orange > 5 * 800);
  CHECK(ink > 300);
  CHECK(background > png.width * png.height / 2);
}

TEST_CASE("CLI render: errors are one line, non-zero, and never leave a PNG", "[render][cli][errors]") {
  const std::string in = sampleWalk();
  const std::string out = eemc::test::tmpPath("render_cli_bad.png");
  std::filesystem::remove(out);
  auto missing = runCommand(kCli + " render /nonexistent.bvh -o " + out);
  CHECK(missing.status == 1);
  CHECK_THAT(missing.output, Catch::Contains("/nonexistent.bvh"));
  const std::string malformed = eemc::test::tmpPath("render_cli_malformed.bvh");
  std::ofstream(malformed) << "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 zero 0\n";
  auto bad = runCommand(kCli + " render " + malformed + " -o " + out);
  CHECK(bad.status == 1);
  CHECK_THAT(bad.output, Catch::Contains("render_cli_malformed.bvh"));
  CHECK(runCommand(kCli + " render " + in + " -o " + out + " --frames 0").status == 2);
  CHECK(runCommand(kCli + " render " + in + " -o " + out + " --frames 65").status == 2);
  CHECK(runCommand(kCli + " render " + in + " -o " + out + " --frames x").status == 2);
  auto tooMany = runCommand(kCli + " render " + in + " -o " + out + " --frames 64 --cell 40x60");  // 3 s = 91 frames: fine
  CHECK(tooMany.status == 0);
  std::filesystem::remove(out);
  const std::string shortClip = eemc::test::tmpPath("render_cli_short.bvh");
  REQUIRE(runCommand(kCli + " sample-walk -o " + shortClip + " --seconds 0.1").status == 0);
  auto exceeds = runCommand(kCli + " render " + shortClip + " -o " + out + " --frames 8");
  CHECK(exceeds.status == 2);
  CHECK_THAT(exceeds.output, Catch::Contains("exceeds"));
  CHECK(runCommand(kCli + " render " + in + " -o " + out + " --labels a,b").status == 2);
  CHECK(runCommand(kCli + " render " + in).status == 2);
  CHECK(runCommand(kCli + " render -o " + out).status == 2);
  auto unwritable = runCommand(kCli + " render " + in + " -o /nonexistent-dir/out.png");
  CHECK(unwritable.status == 1);
  CHECK_THAT(unwritable.output, Catch::Contains("/nonexistent-dir/out.png"));
  CHECK_FALSE(std::filesystem::exists(out));
  for (const auto& e : std::filesystem::directory_iterator(std::string(EEMC_TEST_TMP_DIR)))
    CHECK(e.path().filename().string().rfind("render_cli_bad.png.tmp", 0) == std::string::npos);
}
