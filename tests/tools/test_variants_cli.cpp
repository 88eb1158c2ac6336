// eemc variants and eemc features --variant on the shared data: the classifier's readings of
// constructed variants of labelled clips against the originals', and the errors for bad requests.
#include <algorithm>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include "support/shared_data.hpp"

using eemc::test::runCommand;

namespace {

const nlohmann::json& variantsOfAll() {
  static const nlohmann::json j = [] {
    std::string command = EEMC_CLI_PATH;    // appended, not chained (GCC 12 -Warray-bounds)
    command += " variants --json --data ";  // every labelled clip: about 2 s
    command += eemc::test::sharedDataDir();
    const auto r = runCommand(command, false);
    INFO(r.output.substr(0, 400));
    REQUIRE(r.status == 0);
    return nlohmann::json::parse(r.output);
  }();
  return j;
}

double within(const std::string& variant) {
  for (const auto& v : variantsOfAll()["variants"])
    if (v["name"] == variant) return v["within_tolerance"].get<double>();
  FAIL("no variant " << variant);
  return 0.0;
}

}  // namespace

TEST_CASE("CLI variants: rigs that choose other joints or units read the same", "[variants][cli][shared]") {
  REQUIRE(variantsOfAll()["clips"].get<int>() >= 400);
  // The chest is placed by the spine's proportions, so mapping it on the lower spine joint changes nothing;
  // units are detected; the shoulder roles feed no feature.
  CHECK(within("chest-on-spine") == 1.0);
  CHECK(within("inches") == 1.0);
  CHECK(within("shoulders-on-clavicles") == 1.0);
}

TEST_CASE("CLI variants: mirrored, retimed, turning, delayed and backward walks read within 0.1 of the original", "[variants][cli][shared]") {
  // The shipped classifier learned each of these clips' mirrored, reversed and retimed variants
  // (models/REPORT.md measures them on held-out clips); a turning walk is read in the body's own heading
  // frame; a delayed one (not trained on) closes its keyframe windows at other points of the gait cycle.
  // Backwards, the keyframes' order changes their context means; the clip-final reading leaves the
  // first second out (a start from standing, read with almost no context), which is what keeps a
  // backward clip's reading within 0.1 of the forward one's.
  for (const char* v : {"mirrored", "reversed", "tempo:0.85", "tempo:1.15", "turning:0.6", "delayed:2"}) {
    INFO(v);
    CHECK(within(v) >= 0.95);
  }
  for (const auto& v : variantsOfAll()["variants"]) {
    INFO(v["name"].get<std::string>());
    CHECK(v["walks"].get<int>() >= 150);
    CHECK(v["walks_within_tolerance"].get<double>() >= 0.95);
    CHECK(v["same_label"].get<double>() >= 0.97);
  }
}

TEST_CASE("CLI variants and features --variant: bad requests give one clear line", "[variants][cli][errors]") {
  const auto file = runCommand(std::string(EEMC_CLI_PATH) + " variants some.bvh");
  CHECK(file.status == 2);
  CHECK_THAT(file.output, Catch::Contains("variants takes no files"));
  const auto noData = runCommand(std::string(EEMC_CLI_PATH) + " variants --data /nonexistent");
  CHECK(noData.status == 1);
  CHECK_THAT(noData.output, Catch::Contains("/nonexistent: no .bvh clips found"));
  const std::string clip = eemc::test::sharedClip("dataset-1_walk_sad_001.bvh");
  const auto bogus = runCommand(std::string(EEMC_CLI_PATH) + " features --variant upside-down " + clip);
  CHECK(bogus.status == 2);
  CHECK_THAT(bogus.output, Catch::Contains("--variant: unknown variant 'upside-down'"));
  const auto rate = runCommand(std::string(EEMC_CLI_PATH) + " features --variant tempo:9 " + clip);
  CHECK(rate.status == 2);
  CHECK_THAT(rate.output, Catch::Contains("rate must be within [0.25, 4]"));
  const auto slow = runCommand(std::string(EEMC_CLI_PATH) + " features --variant tempo:0.5 " + clip, false);
  const auto plain = runCommand(std::string(EEMC_CLI_PATH) + " features " + clip, false);
  REQUIRE(slow.status == 0);
  REQUIRE(plain.status == 0);
  // Half the speed, twice the frames: about twice the keyframes.
  auto lines = [](const std::string& s) { return static_cast<double>(std::count(s.begin(), s.end(), '\n')); };
  CHECK(lines(slow.output) / lines(plain.output) == Approx(2.0).epsilon(0.05));
}
