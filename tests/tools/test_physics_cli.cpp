// `eemc physics`: its outputs, its report, an MLP policy file, and its errors (a short run).
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <eemc/physics/physics_simulation.hpp>

#include "support/constant_mlp.hpp"
#include "support/shared_data.hpp"

using namespace eemc;
using namespace eemc::physics;
using eemc::test::constantMlp;
using eemc::test::runCommand;

TEST_CASE("CLI physics: output, report, MLP policy and errors", "[physics][cli]") {
  const std::string in = test::sharedClip("dataset-1_walk_normal_002.bvh");
  const std::string cli = std::string(EEMC_CLI_PATH) + " physics " + in;
  const std::string out = test::tmpPath("physics_out.bvh");
  std::filesystem::remove(out);
  auto r = runCommand(cli + " --emotion happy --seconds 2 --json -o " + out, false);
  INFO(r.output);
  REQUIRE(r.status == 0);
  const auto j = nlohmann::json::parse(r.output);
  CHECK(j["emotion"] == "Happy");
  CHECK(j["fell"] == false);
  CHECK(j["simulated_pad"].size() == 3);
  CHECK(j["tracking_error_deg"]["mean"].get<double>() > 0.0);
  CHECK(j["residual_root"]["force_mean_n"].get<double>() >= 0.0);
  CHECK(j["timing"]["realtime_factor"].get<double>() > 0.0);
  // The feet of the simulated motion and of the kinematic edit it tracked: the capture lifts its feet.
  CHECK(j["feet"]["clearance_kinematic_m"].get<double>() > 0.03);
  CHECK(j["feet"]["clearance_m"].get<double>() > 0.0);
  CHECK(j["feet"]["planted_slide_mps"].get<double>() > 0.0);
  CHECK(j["feet"]["planted_slide_kinematic_mps"].get<double>() > 0.0);
  CHECK(j["residual_root"]["force_mean_body_weights"].get<double>() ==
        Approx(j["residual_root"]["force_mean_n"].get<double>() / j["residual_root"]["body_weight_n"].get<double>()));
  auto a = readBvhFile(in), b = readBvhFile(out);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  REQUIRE(a->skeleton.jointCount() == b->skeleton.jointCount());
  for (int k = 0; k < a->skeleton.jointCount(); ++k) CHECK(a->skeleton.jointName(k) == b->skeleton.jointName(k));
  CHECK(b->frameCount == 61);

  // The residual's cap bounds the force's and the torque's magnitudes, in body weights (M g, M g L).
  r = runCommand(cli + " --seconds 2 --residual-cap 0.25 --json -o " + out, false);
  INFO(r.output);
  REQUIRE(r.status == 0);
  {
    const auto capped = nlohmann::json::parse(r.output)["residual_root"];
    const double weight = capped["body_weight_n"].get<double>();
    CHECK(capped["force_max_n"].get<double>() <= 0.25 * weight * 1.0001);
    CHECK(capped["force_max_n"].get<double>() > 0.2 * weight);  // it binds: uncapped, the support is larger
    CHECK(j["residual_root"]["force_max_n"].get<double>() > 0.3 * weight);
  }

  const std::string policy = test::tmpPath("physics_zero_policy.json");
  { std::ofstream(policy) << constantMlp(kObservationSize, kActionSize, std::vector<double>(kActionSize, 0.0)); }
  r = runCommand(cli + " --seconds 1 --policy " + policy + " --json -o " + out, false);
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK(nlohmann::json::parse(r.output)["policy"] == "mlp");

  const std::string bad = test::tmpPath("physics_bad.bvh");
  std::filesystem::remove(bad);
  struct Case {
    std::string args;
    int status;
    std::string message;
  };
  const std::string wrongPolicy = test::tmpPath("physics_wrong_policy.json");
  { std::ofstream(wrongPolicy) << constantMlp(5, 3, {0, 0, 0}); }
  for (const Case& c : std::vector<Case>{{" --seconds 0 -o " + bad, 2, "--seconds"},
                                         {" --seconds -3 -o " + bad, 2, "--seconds"},
                                         {" --emotion nosuch -o " + bad, 1, "nosuch"},
                                         {" --pad 2,0,0 -o " + bad, 1, "[-1, 1]"},
                                         {" --pad 0,x,0 -o " + bad, 2, "three comma-separated numbers"},
                                         {" --pad 0,0,0 --emotion sad -o " + bad, 2, "not both"},
                                         {" --policy " + wrongPolicy + " -o " + bad, 1, "197"},
                                         {" --policy /nonexistent/p.json -o " + bad, 1, "p.json"},
                                         {" --residual-cap -1 -o " + bad, 2, "--residual-cap"},
                                         {" --seconds 1", 2, "-o"}}) {
    const auto e = runCommand(cli + c.args);
    INFO(c.args << "\n" << e.output);
    CHECK(e.status == c.status);
    CHECK_THAT(e.output, Catch::Contains(c.message));
    CHECK_FALSE(std::filesystem::exists(bad));
  }
  const auto missing = runCommand(std::string(EEMC_CLI_PATH) + " physics /nonexistent/walk.bvh -o " + bad);
  CHECK(missing.status == 1);
  CHECK_THAT(missing.output, Catch::Contains("walk.bvh"));
  // A NaN in the motion is refused with the frame named.
  std::ifstream src(in);
  std::string text((std::istreambuf_iterator<char>(src)), std::istreambuf_iterator<char>());
  const auto pos = text.find("MOTION");
  const auto line = text.find('\n', text.find("Frame Time", pos)) + 1;
  text.replace(line, text.find(' ', line) - line, "nan");
  const std::string nanFile = test::tmpPath("physics_nan.bvh");
  { std::ofstream(nanFile) << text; }
  const auto n = runCommand(std::string(EEMC_CLI_PATH) + " physics " + nanFile + " -o " + bad);
  INFO(n.output);
  CHECK(n.status == 1);
  CHECK_FALSE(std::filesystem::exists(bad));
}
