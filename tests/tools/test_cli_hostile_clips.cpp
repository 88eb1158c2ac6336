// Clips and command lines a hostile mod or a careless pipeline hands the CLI: each gets one error line
// naming the problem, and classify and edit refuse the same clips with the same words.
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/offline/sample_motion.hpp>

#include "support/shared_data.hpp"

using eemc::test::cliPath;
using eemc::test::runCommand;

namespace {

// The bundled walk (3 s) as BVH text, to edit.
std::string walkText() {
  eemc::SampleWalkOptions options;
  options.seconds = 3.0;
  return eemc::writeBvhString(eemc::makeSampleWalk(options));
}
std::string writeClip(const std::string& name, const std::string& text) {
  const std::string path = eemc::test::tmpPath(name);
  std::ofstream(path, std::ios::binary) << text;
  return path;
}
// `text` with the first match of `pattern` replaced.
std::string replaced(const std::string& text, const std::string& pattern, const std::string& with) {
  const std::regex re(pattern);
  REQUIRE(std::regex_search(text, re));
  return std::regex_replace(text, re, with, std::regex_constants::format_first_only);
}
eemc::test::CommandResult classify(const std::string& clip) { return runCommand(cliPath() + " classify " + clip); }
eemc::test::CommandResult edit(const std::string& clip, const std::string& out) {
  return runCommand(cliPath() + " edit " + clip + " --emotion sad -o " + out);
}
// The one error line, without the "eemc: error: " prefix.
std::string errorOf(const eemc::test::CommandResult& r) {
  INFO(r.output);
  REQUIRE(r.status == 1);
  REQUIRE(r.output.rfind("eemc: error: ", 0) == 0);
  REQUIRE(r.output.find('\n') == r.output.size() - 1);
  return r.output.substr(13, r.output.size() - 14);
}
}  // namespace

TEST_CASE("CLI: a decoy joint named like a role is refused by info, classify and edit", "[cli][errors][roles]") {
  // "Upper-Leg_L" under the head reads as UpperLeg_L once punctuation is ignored; it comes first.
  const std::string decoy = "JOINT Upper-Leg_L\n{\nOFFSET 0 5 0\nEnd Site\n{\nOFFSET 0 1 0\n}\n}\n";
  const std::string clip = writeClip("decoy.bvh", replaced(walkText(), R"((JOINT Head\s*\{\s*OFFSET[^\n]*\n(\s*CHANNELS[^\n]*\n)?))", "$1" + decoy));
  const auto info = runCommand(cliPath() + " info " + clip);
  REQUIRE(info.status == 0);
  CHECK_THAT(info.output, !Catch::Contains("all 15 found") && Catch::Contains("joints 'Upper-Leg_L' and 'UpperLeg_L' both read as role l_hip"));
  const std::string c = errorOf(classify(clip));
  CHECK_THAT(c, Catch::Contains("joints 'Upper-Leg_L' and 'UpperLeg_L' both read as role l_hip"));
  const std::string out = eemc::test::tmpPath("decoy-out.bvh");
  std::filesystem::remove(out);
  CHECK(errorOf(edit(clip, out)) == c);
  CHECK_FALSE(std::filesystem::exists(out));
}

TEST_CASE("CLI: a 99 km spine, inside the reader's bound, is refused as no body", "[cli][errors][roles]") {
  const std::string clip = writeClip("long-spine.bvh", replaced(walkText(), R"((JOINT Chest\s*\{\s*OFFSET) [^\n]*)", "$1 0 9900000 0"));
  const std::string c = errorOf(classify(clip));
  CHECK_THAT(c, Catch::Contains("in the rest pose chest lies") && Catch::Contains("leg lengths from the pelvis"));
  CHECK(errorOf(edit(clip, eemc::test::tmpPath("long-spine-out.bvh"))) == c);
}

TEST_CASE("CLI: classify and edit refuse a frame time longer than a feature window alike", "[cli][errors]") {
  const std::string clip = writeClip("slow-frames.bvh", replaced(walkText(), R"(Frame Time: [^\n]*)", "Frame Time: 0.5"));
  const std::string c = errorOf(classify(clip));
  CHECK_THAT(c,
             Catch::EndsWith(
                 "slow-frames.bvh: frame time 0.5 s is longer than one feature window (1/6 s): EEMC reads motion sampled 6 times a second or more"));
  const std::string out = eemc::test::tmpPath("slow-frames-out.bvh");
  std::filesystem::remove(out);
  CHECK(errorOf(edit(clip, out)) == c);
  CHECK_FALSE(std::filesystem::exists(out));
}

TEST_CASE("CLI: edit names the roles that are missing, as classify does", "[cli][errors][roles]") {
  std::string text = replaced(walkText(), R"(JOINT Hand_L\b)", "JOINT HandLeft");
  text = replaced(text, R"(JOINT Foot_R\b)", "JOINT FootRight");
  const std::string clip = writeClip("two-missing.bvh", text);
  const std::string c = errorOf(classify(clip));
  CHECK_THAT(c, Catch::EndsWith("roles not found: r_ankle, l_wrist"));
  CHECK(errorOf(edit(clip, eemc::test::tmpPath("two-missing-out.bvh"))) == c);
}

TEST_CASE("CLI: edit says a clip is too short or too long in words, not in settings", "[cli][errors]") {
  const std::string text = walkText();
  const std::size_t motion = text.find("MOTION");
  REQUIRE(motion != std::string::npos);
  const std::size_t firstFrame = text.find('\n', text.find("Frame Time:")) + 1;
  const std::string frame = text.substr(firstFrame, text.find('\n', firstFrame) + 1 - firstFrame);
  const std::string hierarchy = text.substr(0, motion);
  // One frame: no feature window at all.
  const std::string single = writeClip("one-frame.bvh", hierarchy + "MOTION\nFrames: 1\nFrame Time: 0.0333333\n" + frame);
  const std::string shortError = errorOf(edit(single, eemc::test::tmpPath("one-frame-out.bvh")));
  CHECK_THAT(shortError, Catch::EndsWith("one-frame.bvh: the clip (1 frame, 0 s) is shorter than one feature window (1/6 s)"));
  CHECK_THAT(shortError, !Catch::Contains("finishSynthesis"));
  CHECK(errorOf(classify(single)) == shortError);
  // Just over an hour at 6 frames a second (a frame time a hair under 1/6 s, which is allowed).
  std::string hour = hierarchy + "MOTION\nFrames: 21602\nFrame Time: 0.1666666\n";
  for (int f = 0; f < 21602; ++f) hour += frame;
  const std::string longClip = writeClip("hour.bvh", hour);
  const std::string longError = errorOf(edit(longClip, eemc::test::tmpPath("hour-out.bvh")));
  CHECK_THAT(longError,
             Catch::EndsWith("hour.bvh: the clip lasts 3600.2 s; edit restyles at most an hour of motion at a time (cut the clip into parts)"));
  CHECK_THAT(longError, !Catch::Contains("baselineCapacity"));
  std::filesystem::remove(longClip);
}

TEST_CASE("CLI: an option given twice is a usage error, and nothing is written", "[cli][errors]") {
  const std::string a = eemc::test::tmpPath("twice-a.bvh"), b = eemc::test::tmpPath("twice-b.bvh");
  std::filesystem::remove(a);
  std::filesystem::remove(b);
  const auto r = runCommand(cliPath() + " sample-walk --seconds 2 -o " + a + " -o " + b);
  CHECK(r.status == 2);
  CHECK_THAT(r.output, Catch::StartsWith("eemc: usage error: option -o OUT.bvh given twice"));
  CHECK_FALSE(std::filesystem::exists(a));
  CHECK_FALSE(std::filesystem::exists(b));
  const auto s = runCommand(cliPath() + " info --json --json " + eemc::test::tmpPath("never.bvh"));
  CHECK(s.status == 2);
  CHECK_THAT(s.output, Catch::Contains("option --json given twice"));
}

TEST_CASE("CLI: a bundle whose values could overflow is refused at load, not read as a confident emotion", "[cli][errors][bundle]") {
  namespace fs = std::filesystem;
  const fs::path dir = eemc::test::tmpPath("overflow-bundle");
  fs::remove_all(dir);
  fs::copy(std::string(EEMC_TEST_DATA_DIR) + "/models/bundle", dir, fs::copy_options::recursive);
  nlohmann::json forest = nlohmann::json::parse(std::ifstream(dir / "classifier/pleasure.json"));
  for (auto& tree : forest["learner"]["gradient_booster"]["model"]["trees"])
    for (std::size_t i = 0; i < tree["left_children"].size(); ++i)
      if (tree["left_children"][i] == -1) tree["split_conditions"][i] = 3e36;
  std::ofstream(dir / "classifier/pleasure.json") << forest.dump();
  const std::string clip = writeClip("overflow-walk.bvh", walkText());
  const std::string e = errorOf(runCommand(cliPath() + " classify --models " + dir.string() + " " + clip));
  CHECK_THAT(e, Catch::Contains("classifier.pleasure: ") && Catch::Contains("a prediction could overflow"));
}
