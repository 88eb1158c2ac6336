// eemc edit: output structure, report, and bad input. (Whether edits read as their emotion is
// measured by eemc evaluate-edits against the actors' takes, not asserted here.)
#include <cmath>
#include <filesystem>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/offline/role_track.hpp>

#include "support/shared_data.hpp"

using namespace eemc;
using eemc::test::runCommand;

TEST_CASE("CLI edit: same hierarchy, channels, frames and frame time; root path kept", "[edit][cli]") {
  const std::string in = test::sharedClip("dataset-1_walk_normal_001.bvh");
  const std::string out = test::tmpPath("edit_sad.bvh");
  std::filesystem::remove(out);
  const auto r = runCommand(std::string(EEMC_CLI_PATH) + " edit " + in + " --emotion sad --json -o " + out, false);
  INFO(r.output);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.output);
  CHECK(j["emotion"] == "Sad");
  CHECK(j["target"][0].get<double>() == Approx(-0.6));
  CHECK(j["coefficients"].size() == 7);
  CHECK(j["before"]["pad"].size() == 3);
  CHECK(j["after"]["pad"].size() == 3);
  CHECK(j["ik"]["hinge_violations"] == 0);
  CHECK(j["timings"]["restyle_ms"].get<double>() > 0.0);

  auto a = readBvhFile(in), b = readBvhFile(out);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  REQUIRE(a->skeleton.jointCount() == b->skeleton.jointCount());
  for (int jt = 0; jt < a->skeleton.jointCount(); ++jt) {
    CHECK(a->skeleton.jointName(jt) == b->skeleton.jointName(jt));
    CHECK(a->skeleton.parent(jt) == b->skeleton.parent(jt));
    CHECK(std::vector<Channel>(a->skeleton.channels(jt).begin(), a->skeleton.channels(jt).end()) ==
          std::vector<Channel>(b->skeleton.channels(jt).begin(), b->skeleton.channels(jt).end()));
  }
  CHECK(a->frameCount == b->frameCount);
  CHECK(a->frameTime == b->frameTime);
  CHECK(a->values != b->values);  // it did edit

  auto ta = roleTrackOf(*a), tb = roleTrackOf(*b);
  REQUIRE(ta.ok());
  REQUIRE(tb.ok());
  double worstHorizontal = 0.0;
  for (std::size_t f = 0; f < ta->frames.size(); ++f) {
    const Vec3 d = tb->frames[f][index(Role::kPelvis)] - ta->frames[f][index(Role::kPelvis)];
    worstHorizontal = std::max(worstHorizontal, std::hypot(d.x, d.z));
  }
  CHECK(worstHorizontal <= 0.01);
}

TEST_CASE("CLI edit: --tempo on plays the edit at its suggested tempo: Sad lasts longer and travels slower", "[edit][cli]") {
  const std::string in = test::sharedClip("dataset-1_walk_normal_001.bvh");
  const std::string out = test::tmpPath("edit_sad_tempo.bvh");
  std::filesystem::remove(out);
  const auto r = runCommand(std::string(EEMC_CLI_PATH) + " edit " + in + " --emotion sad --tempo on --json -o " + out, false);
  INFO(r.output);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.output);
  CHECK(j["tempo"]["applied"] == true);
  const double rate = j["tempo"]["suggested_playback_rate"].get<double>(), speed = j["tempo"]["suggested_speed_scale"].get<double>();
  REQUIRE(rate < 0.9);  // the sad actor walks slower
  REQUIRE(speed < rate);
  auto a = readBvhFile(in), b = readBvhFile(out);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(b->frameTime == a->frameTime);
  // Played at `rate`: as many frames as the input's span over the rate, the first included.
  CHECK(b->frameCount == static_cast<int>(std::floor((a->frameCount - 1) / rate)) + 1);
  auto ta = roleTrackOf(*a), tb = roleTrackOf(*b);
  REQUIRE(ta.ok());
  REQUIRE(tb.ok());
  auto travel = [](const RoleTrack& t) {
    const Vec3 d = t.frames.back()[index(Role::kPelvis)] - t.frames.front()[index(Role::kPelvis)];
    return std::hypot(d.x, d.z) / (static_cast<double>(t.frames.size() - 1) * t.frameTime);
  };
  CHECK(travel(*tb) / travel(*ta) == Approx(speed).margin(0.1));  // the root's mean speed, scaled as suggested
  CHECK(j["after"]["display"] == "Sad");
}

TEST_CASE("CLI edit: --pad, --intensity 0 and text output", "[edit][cli]") {
  const std::string in = test::sharedClip("dataset-1_walk_normal_001.bvh");
  const std::string out = test::tmpPath("edit_zero.bvh");
  const auto r = runCommand(std::string(EEMC_CLI_PATH) + " edit " + in + " --pad 0.3,0.3,0.9 --intensity 0 -o " + out);
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.output, Catch::Contains("before:"));
  CHECK_THAT(r.output, Catch::Contains("after:"));
  auto a = readBvhFile(in), b = readBvhFile(out);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  // Intensity 0 shows the baseline; values only pass through pose -> channels (equivalent angles).
  auto ta = roleTrackOf(*a), tb = roleTrackOf(*b);
  double worst = 0.0;
  for (std::size_t f = 0; f < ta->frames.size(); ++f)
    for (std::size_t r2 = 0; r2 < kRoleCount; ++r2) worst = std::max(worst, glm::length(ta->frames[f][r2] - tb->frames[f][r2]));
  CHECK(worst < 1e-9);
}

TEST_CASE("CLI edit: bad input fails with one line and writes nothing", "[edit][cli][errors]") {
  const std::string in = test::sharedClip("dataset-1_walk_normal_001.bvh");
  const std::string out = test::tmpPath("edit_bad.bvh");
  std::filesystem::remove(out);
  const std::string cli = std::string(EEMC_CLI_PATH) + " edit " + in;
  auto unknown = runCommand(cli + " --emotion grumpy -o " + out);
  CHECK(unknown.status == 1);
  CHECK_THAT(unknown.output, Catch::Contains("unknown emotion 'grumpy'"));
  auto range = runCommand(cli + " --pad 0.3,1.5,0 -o " + out);
  CHECK(range.status == 1);
  CHECK_THAT(range.output, Catch::Contains("[-1, 1]"));
  auto malformed = runCommand(cli + " --pad 0.3,x,0 -o " + out);
  CHECK(malformed.status == 2);
  auto both = runCommand(cli + " --pad 0,0,0 --emotion sad -o " + out);
  CHECK(both.status == 2);
  CHECK_THAT(both.output, Catch::Contains("not both"));
  auto neither = runCommand(cli + " -o " + out);
  CHECK(neither.status == 2);
  CHECK_THAT(neither.output, Catch::Contains("needs one of --emotion NAME or --pad P,A,D"));
  auto noOut = runCommand(cli + " --emotion sad");
  CHECK(noOut.status == 2);
  auto intensity = runCommand(cli + " --emotion sad --intensity 2 -o " + out);
  CHECK(intensity.status == 2);
  for (const char* bad : {"0", "101", "2.5", "x"}) {
    auto iterations = runCommand(cli + " --emotion sad --ik-iterations " + bad + " -o " + out);
    CHECK(iterations.status == 2);
    CHECK_THAT(iterations.output, Catch::Contains("--ik-iterations"));
  }
  auto models = runCommand(cli + " --emotion sad --models /nonexistent -o " + out);
  CHECK(models.status == 1);
  CHECK_FALSE(std::filesystem::exists(out));
}
