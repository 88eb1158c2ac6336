// Physics character (docs/physics.md): model construction, pose <-> link round trip, the
// stable PD servo, the policy interface (reference and MLP residual with a known-weights fixture),
// live setTargetPAD, determinism, and the CLI's outputs and errors. Short runs only; the 10 s x all
// walks x 7 variants acceptance run is `eemc evaluate-physics` (docs/physics.md).
#include <filesystem>
#include <fstream>
#include <sstream>

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>

#include <eemc/bvh.hpp>
#include <eemc/physics/physics_simulation.hpp>
#include <eemc/sample_motion.hpp>

#include "support/no_allocation_scope.hpp"
#include "support/shared_data.hpp"

using namespace eemc;
using namespace eemc::physics;
using eemc::test::runCommand;

namespace {
std::shared_ptr<const ModelBundle> bundle() {
  static auto b = [] {
    auto r = ModelBundle::load(std::string(EEMC_SOURCE_DIR) + "/models/eemc-models.json");
    REQUIRE(r.ok());
    return std::make_shared<const ModelBundle>(std::move(r).value());
  }();
  return b;
}
BvhClip walk(const char* name = "dataset-1_walk_normal_001.bvh") {
  auto c = readBvhFile(test::sharedClip(name));
  REQUIRE(c.ok());
  return std::move(c).value();
}
// An eemc-mlp JSON with all weights zero: the output is the last layer's bias whatever the input.
std::string constantMlp(std::size_t in, std::size_t out, const std::vector<double>& bias) {
  nlohmann::json j;
  j["format"] = "eemc-mlp";
  j["format_version"] = 1;
  j["input_size"] = in;
  nlohmann::json w0 = nlohmann::json::array();
  for (int r = 0; r < 4; ++r) w0.push_back(std::vector<double>(in, 0.0));
  nlohmann::json w1 = nlohmann::json::array();
  for (std::size_t r = 0; r < out; ++r) w1.push_back(std::vector<double>(4, 0.0));
  j["layers"] = {{{"weights", w0}, {"bias", std::vector<double>(4, 0.0)}, {"activation", "relu"}},
                 {{"weights", w1}, {"bias", bias}, {"activation", "linear"}}};
  return j.dump();
}
}  // namespace

TEST_CASE("Physics humanoid: the original's masses and gains scaled to the character, hinges and feet fitted", "[physics]") {
  const BvhClip clip = walk();
  auto ref = LoopedReference::create(clip);
  REQUIRE(ref.ok());
  auto h = PhysicsHumanoid::create(clip.skeleton, ref->clipPoses());
  REQUIRE(h.ok());
  const PhysicsHumanoid& H = **h;
  const double s = H.bodyScale() / eemc::kReferenceBodyScale;
  CHECK(H.totalMass() == Approx(45.0 * s * s * s));
  double sum = 0;
  for (std::size_t l = 0; l < kLinkCount; ++l) sum += H.link(l).mass;
  CHECK(sum == Approx(H.totalMass()));
  const double g = (H.totalMass() / 45.0) * s * s;
  CHECK(H.link(1).kp == Approx(1000 * g));   // chest
  CHECK(H.link(4).kd == Approx(50 * g));     // knee
  CHECK(H.link(10).maxTorque == Approx(60 * g));  // elbow
  CHECK(H.link(11).kind == JointKind::kFixed);
  for (std::size_t l : {4u, 7u, 10u, 13u}) {
    CHECK(H.link(l).kind == JointKind::kRevolute);
    CHECK(glm::length(H.link(l).hingeAxis) == Approx(1.0));
    CHECK(H.link(l).hingeLo <= 0.0);
    CHECK(H.link(l).hingeHi >= degToRad(150.0));
  }
  CHECK(H.groundHeight() == 0.0);
  CHECK(H.standingPelvisHeight() > 0.7);
  CHECK(H.standingPelvisHeight() < 1.1);
}

TEST_CASE("Physics humanoid: a pose survives pose -> bodies -> pose", "[physics]") {
  const BvhClip clip = walk();
  auto ref = LoopedReference::create(clip);
  auto h = PhysicsHumanoid::create(clip.skeleton, ref->clipPoses());
  REQUIRE(h.ok());
  PhysicsHumanoid& H = **h;
  const Pose& p0 = ref->clipPoses()[70];
  H.resetToPose(p0, ref->clipPoses()[71], clip.frameTime);
  RoleFrames a, b;
  H.roleFrames(p0, a);
  H.simulatedFrames(b);
  for (std::size_t l = 0; l < kLinkCount; ++l) {
    INFO("link " << l);
    // Spines and clavicles are folded into rigid links and hinges keep only their flexion: a few cm / degrees.
    CHECK(glm::length(a.pos[l] - b.pos[l]) < 0.02);
    if (H.link(l).kind != JointKind::kFixed) CHECK(physics::detail::rotationAngle(a.rot[l], b.rot[l]) < degToRad(5.0));
  }
  CHECK(glm::length(a.pos[0] - b.pos[0]) < 1e-5);
}

TEST_CASE("Physics: stable PD holds a pose at the original's gains (no explosion, small error)", "[physics]") {
  const BvhClip clip = walk();
  auto ref = LoopedReference::create(clip);
  PhysicsSettings ps;
  auto h = PhysicsHumanoid::create(clip.skeleton, ref->clipPoses(), ps);
  REQUIRE(h.ok());
  PhysicsHumanoid& H = **h;
  const Pose& p = ref->clipPoses()[0];
  H.resetToPose(p, p, clip.frameTime);
  LinkTargets t;
  H.targetsFromPose(p, t);
  H.setTargets(t);
  RoleFrames f;
  for (int i = 0; i < 600; ++i) (void)H.substep();  // 1 s
  H.simulatedFrames(f);
  double err = 0;
  for (std::size_t l : kActionLinks) err += physics::detail::rotationAngle(glm::conjugate(f.rot[kLinkParents[l]]) * f.rot[l], t.relative[l]);
  CHECK(radToDeg(err / kActionLinks.size()) < 5.0);
  CHECK(std::isfinite(f.pos[0].y));
  CHECK(H.pelvisHeight() > 0.8 * H.standingPelvisHeight());
}

TEST_CASE("Physics: the loop is inside the clip and the root is carried forward at each wrap", "[physics]") {
  const BvhClip clip = walk();
  auto ref = LoopedReference::create(clip);
  REQUIRE(ref.ok());
  CHECK(ref->loopStartFrame() >= 0);
  CHECK(ref->loopEndFrame() < clip.frameCount);
  CHECK(ref->loopDuration() >= 0.8);
  Pose a(clip.skeleton.jointCount()), b(clip.skeleton.jointCount());
  const double D = ref->loopDuration();
  ref->sample(D - 1e-9, a);
  ref->sample(D, b);
  // Just across the wrap the pelvis is where it was just before (horizontally), not back at the start.
  std::vector<Vec3> wa(a.jointCount()), wb(a.jointCount());
  std::vector<Quat> ra(a.jointCount()), rb(a.jointCount());
  forwardKinematics(clip.skeleton, a, wa, ra);
  forwardKinematics(clip.skeleton, b, wb, rb);
  const int pelvis = clip.skeleton.roleJoint(Role::kPelvis);
  CHECK(std::hypot(wa[pelvis].x - wb[pelvis].x, wa[pelvis].z - wb[pelvis].z) < 0.15);
  ref->sample(0.0, b);
  forwardKinematics(clip.skeleton, b, wb, rb);
  ref->sample(3 * D, a);
  forwardKinematics(clip.skeleton, a, wa, ra);
  CHECK(std::hypot(wa[pelvis].x - wb[pelvis].x, wa[pelvis].z - wb[pelvis].z) > 1.0);  // it walked on
}

TEST_CASE("Physics: a short walk stays up, tracks its target, and the edit reaches the PD", "[physics][shared-data]") {
  const BvhClip clip = walk();
  PhysicsRunSettings rs;
  rs.seconds = 3.0;
  auto base = simulateClip(clip, bundle(), std::nullopt, rs);
  REQUIRE(base.ok());
  CHECK_FALSE(base->stats.fell);
  CHECK(base->stats.trackingErrorDeg < 15.0);
  CHECK(base->motion.frameCount == 91);
  CHECK(base->motion.frameTime == Approx(1.0 / 30.0));
  auto sad = simulateClip(clip, bundle(), findEmotionPreset("Sad")->pad, rs);
  REQUIRE(sad.ok());
  CHECK_FALSE(sad->stats.fell);
  // The simulated motion differs from the unedited simulation (the edit is in the control loop).
  CHECK(sad->motion.values != base->motion.values);
  const Pad target = findEmotionPreset("Sad")->pad;
  CHECK(padDistance(sad->simulatedPad, target) < padDistance(base->simulatedPad, target));
}

TEST_CASE("Physics: deterministic, bit for bit", "[physics][shared-data]") {
  const BvhClip clip = walk();
  PhysicsRunSettings rs;
  rs.seconds = 1.5;
  const Pad target = findEmotionPreset("Angry")->pad;
  auto a = simulateClip(clip, bundle(), target, rs);
  auto b = simulateClip(clip, bundle(), target, rs);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  CHECK(writeBvhString(a->motion) == writeBvhString(b->motion));
  CHECK(a->motion.values == b->motion.values);
}

TEST_CASE("Physics: setTargetPAD works live during the simulation", "[physics][shared-data]") {
  const BvhClip clip = walk();
  auto sim = PhysicsSimulation::create(clip, bundle());
  REQUIRE(sim.ok());
  PhysicsSimulation& s = **sim;
  REQUIRE(s.prepareBaseline().ok());
  for (int i = 0; i < 30; ++i) REQUIRE(s.step().ok());
  CHECK_FALSE(s.controller().lastFrame().edited);
  REQUIRE(s.setTargetPAD(findEmotionPreset("Sad")->pad).ok());
  for (int i = 0; i < 45; ++i) REQUIRE(s.step().ok());  // synthesis (8 stages) + the 0.5 s blend
  CHECK(s.controller().lastFrame().edited);
  CHECK(s.controller().synthesisStatus() == SynthesisStatus::kReady);
  // The PD target is the edited pose, not the reference.
  CHECK(s.targetPoses().back().rotations != s.targetPoses().front().rotations);
  CHECK_FALSE(s.stats().fell);
  CHECK_FALSE(s.setTargetPAD(Pad{2.0f, 0.0f, 0.0f}).ok());
}

TEST_CASE("Physics: a control step with an edit allocates nothing once warmed up (recording off)", "[physics][alloc]") {
  const BvhClip clip = walk();
  auto sim = PhysicsSimulation::create(clip, bundle());
  REQUIRE(sim.ok());
  PhysicsSimulation& s = **sim;
  REQUIRE(s.prepareBaseline().ok());
  s.setRecording(false);
  REQUIRE(s.setTargetPAD(findEmotionPreset("Angry")->pad).ok());
  for (int i = 0; i < 90; ++i) REQUIRE(s.step().ok());  // synthesis, the blend, contacts of both feet
  REQUIRE(s.controller().synthesisStatus() == SynthesisStatus::kReady);
  std::uint64_t allocations = 0;
  bool ok = true;
  {
    eemc_test::NoAllocationScope scope;
    for (int i = 0; i < 60; ++i) ok = ok && s.step().ok();
    allocations = scope.allocations();
  }
  CHECK(ok);
  CHECK_FALSE(s.stats().fell);
  if (eemc_test::allocationCountingAvailable()) CHECK(allocations == 0);
}

TEST_CASE("Physics: the MLP residual policy adds its outputs to the reference joints", "[physics][mlp]") {
  const BvhClip clip = walk();
  auto ref = LoopedReference::create(clip);
  auto h = PhysicsHumanoid::create(clip.skeleton, ref->clipPoses());
  REQUIRE(h.ok());
  const PhysicsHumanoid& H = **h;
  std::vector<double> bias(kActionSize, 0.0);
  bias[9] = 0.3;   // left knee (action index 9: chest 0-2, neck 3-5, l hip 6-8, l knee 9)
  bias[0] = 0.1;   // chest, x of its exp map
  auto mlp = Mlp::parse(constantMlp(kObservationSize, kActionSize, bias), "fixture");
  REQUIRE(mlp.ok());
  auto policy = MlpResidualPolicy::create(std::move(mlp).value(), H);
  REQUIRE(policy.ok());
  Pose reference = ref->clipPoses()[80], target(reference.jointCount());
  PolicyContext pc{H, 0.0, 0.25, reference};
  REQUIRE((*policy)->act(pc, target).ok());
  CHECK((*policy)->lastObservation()[0] == 0.25);
  LinkTargets tr, tt;
  H.targetsFromPose(reference, tr);
  H.targetsFromPose(target, tt);
  CHECK(tt.hingeAngle[4] - tr.hingeAngle[4] == Approx(0.3).margin(1e-6));
  const Quat dq = glm::conjugate(physics::detail::fromBt(tr.jointQuat[1])) * physics::detail::fromBt(tt.jointQuat[1]);
  const Vec3 r = physics::detail::logQuat(dq);
  CHECK(r.x == Approx(0.1).margin(1e-5));
  CHECK(r.y == Approx(0.0).margin(1e-5));
  CHECK(tt.hingeAngle[7] == Approx(tr.hingeAngle[7]).margin(1e-9));  // right knee untouched
  // Zero output: the MLP policy reproduces reference tracking exactly.
  auto zero = Mlp::parse(constantMlp(kObservationSize, kActionSize, std::vector<double>(kActionSize, 0.0)), "zero");
  auto p0 = MlpResidualPolicy::create(std::move(zero).value(), H);
  Pose t0(reference.jointCount());
  REQUIRE((*p0)->act(pc, t0).ok());
  LinkTargets tz;
  H.targetsFromPose(t0, tz);
  for (std::size_t l : kActionLinks) CHECK(physics::detail::rotationAngle(tz.relative[l], tr.relative[l]) < 1e-6);
}

TEST_CASE("Physics: MLP policies of the wrong shape are refused with the expected sizes", "[physics][mlp][errors]") {
  const BvhClip clip = walk();
  auto ref = LoopedReference::create(clip);
  auto h = PhysicsHumanoid::create(clip.skeleton, ref->clipPoses());
  REQUIRE(h.ok());
  auto bad = Mlp::parse(constantMlp(10, kActionSize, std::vector<double>(kActionSize, 0.0)), "bad.json");
  REQUIRE(bad.ok());
  auto p = MlpResidualPolicy::create(std::move(bad).value(), **h, "bad.json");
  REQUIRE_FALSE(p.ok());
  CHECK_THAT(p.error().message, Catch::Contains("197") && Catch::Contains("28") && Catch::Contains("10 -> 28"));
}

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
  auto a = readBvhFile(in), b = readBvhFile(out);
  REQUIRE(a.ok());
  REQUIRE(b.ok());
  REQUIRE(a->skeleton.jointCount() == b->skeleton.jointCount());
  for (int k = 0; k < a->skeleton.jointCount(); ++k) CHECK(a->skeleton.jointName(k) == b->skeleton.jointName(k));
  CHECK(b->frameCount == 61);

  const std::string policy = test::tmpPath("physics_zero_policy.json");
  { std::ofstream(policy) << constantMlp(kObservationSize, kActionSize, std::vector<double>(kActionSize, 0.0)); }
  r = runCommand(cli + " --seconds 1 --policy " + policy + " --json -o " + out, false);
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK(nlohmann::json::parse(r.output)["policy"] == "mlp");

  const std::string bad = test::tmpPath("physics_bad.bvh");
  std::filesystem::remove(bad);
  struct Case { std::string args; int status; std::string message; };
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

TEST_CASE("Physics: a skeleton the humanoid cannot be built from is an error, not a crash", "[physics][errors]") {
  // The bundled walk with every OFFSET shrunk 1000-fold: roles map, but the legs are millimetres long.
  std::string text = writeBvhString(makeSampleWalk());
  std::string shrunk;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    const auto at = line.find("OFFSET");
    if (at != std::string::npos) {
      std::istringstream nums(line.substr(at + 6));
      double x = 0, y = 0, z = 0;
      nums >> x >> y >> z;
      line = line.substr(0, at) + "OFFSET " + std::to_string(x / 1000) + " " + std::to_string(y / 1000) + " " + std::to_string(z / 1000);
    }
    shrunk += line + "\n";
  }
  BvhReadOptions centimetres;
  centimetres.metresPerFileUnit = 0.01;  // no unit detection: the skeleton stays tiny
  auto clip = readBvhString(shrunk, "tiny.bvh", centimetres);
  REQUIRE(clip.ok());
  auto sim = PhysicsSimulation::create(*clip, bundle());
  REQUIRE_FALSE(sim.ok());
  CHECK_THAT(sim.error().message, Catch::Contains("implausible body scale"));
}

TEST_CASE("Physics: a run shorter than one recorded frame, or longer than an hour, is refused", "[physics][errors]") {
  const BvhClip clip = makeSampleWalk();
  for (const double seconds : {1e-9, 0.0, -1.0, 3601.0, std::nan("")}) {
    INFO(seconds);
    PhysicsRunSettings settings;
    settings.seconds = seconds;
    auto sim = PhysicsSimulation::create(clip, bundle(), settings);
    REQUIRE_FALSE(sim.ok());
    CHECK_THAT(sim.error().message, Catch::Contains("physics: seconds must be in"));
  }
}
