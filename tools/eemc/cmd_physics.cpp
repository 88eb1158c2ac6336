// eemc physics: simulates the clip on the Bullet humanoid with the emotion edit in the control loop.
// eemc evaluate-physics: every neutral walk, unedited and toward the six test emotions (docs/physics.md).
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <sstream>

#include <nlohmann/json.hpp>

#include <eemc/bvh/bvh.hpp>
#include <eemc/models/emotion_labels.hpp>

#include "cli_output.hpp"
#include "cli_util.hpp"
#include "commands.hpp"

#ifdef EEMC_HAVE_PHYSICS
#include <eemc/io/mlp_json.hpp>
#include <eemc/physics/physics_simulation.hpp>
#endif

namespace eemc::cli {

namespace {
constexpr Option kResidualCapOption{"--residual-cap",    "X", "cap the residual root force at X body weights M g (its torque at X M g L)",
                                    OptionKind::kNumber, 0.0, 10.0};
constexpr Option kNoBalanceOption{"--no-balance", "", "no balance feedback on the hips (stance hip holding the pelvis, swing-foot placement)",
                                  OptionKind::kSwitch};
constexpr Option kNoTargetVelocityOption{"--no-target-velocity", "", "the joint servos aim at the target pose only, not its velocity",
                                         OptionKind::kSwitch};
constexpr Option kPhysicsOptions[] = {kEmotionOption,
                                      kPadOption,
                                      kOutBvhOption,
                                      kSecondsOption,
                                      kModelsOption,
                                      {"--policy", "MLP.json", "a learned residual policy on top of the PD tracking"},
                                      {"--solver-iterations", "N", "Bullet's constraint solver iterations", OptionKind::kInteger, 1, 1000},
                                      {"--gain-scale", "X", "scales every PD gain", OptionKind::kNumber, 0.01, 100.0},
                                      {"--no-residual", "", "no residual root support", OptionKind::kSwitch},
                                      kResidualCapOption,
                                      kNoBalanceOption,
                                      kNoTargetVelocityOption,
                                      {"--compare", "", "also simulate the unedited clip", OptionKind::kSwitch},
                                      kJsonOption};
constexpr Option kEvaluateOptions[] = {kDataOption,
                                       kModelsOption,
                                       kSecondsOption,
                                       {"--limit", "N", "only the first N neutral walks (0: all)", OptionKind::kInteger, 0, 1000000},
                                       kResidualCapOption,
                                       kNoBalanceOption,
                                       kNoTargetVelocityOption,
                                       {"-o", "OUT.md", "also write the report there"}};
}  // namespace

#ifndef EEMC_HAVE_PHYSICS
static int runPhysics(int, char**) {
  return fail(
      makeError(ErrorCode::kUnsupported, "physics: this eemc was built without Bullet (Debian: libbullet-dev); reconfigure with it installed"));
}
static int runEvaluatePhysics(int argc, char** argv) { return runPhysics(argc, argv); }
#else

namespace {

nlohmann::json padJson(const Pad& p) { return {p.p, p.a, p.d}; }

// --residual-cap, --no-balance, --no-target-velocity.
void applyControlOptions(const Args& args, physics::PhysicsSettings& physics) {
  if (args.has("--no-balance")) {
    physics.stanceHipPelvisWeight = 0.0;
    physics.swingThighWorldWeight = 0.0;
    physics.footPlacementPosition = physics.footPlacementVelocity = 0.0;
  }
  if (args.has("--no-target-velocity")) physics.targetVelocity = false;
  if (!args.get("--residual-cap")) return;
  args.number("--residual-cap", physics.rootMaxForceBodyWeights);
  physics.rootMaxTorqueBodyWeights = physics.rootMaxForceBodyWeights;
}

nlohmann::json statsJson(const physics::PhysicsRunResult& r, double bodyWeight) {
  const physics::PhysicsStats& s = r.stats;
  nlohmann::json j;
  j["fell"] = s.fell;
  j["fell_time_s"] = s.fell ? nlohmann::json(s.fellTime) : nlohmann::json(nullptr);
  if (s.fell) j["fell_reason"] = s.fellReason;
  j["tracking_error_deg"] = {{"mean", s.trackingErrorDeg}, {"max_step_mean", s.trackingErrorMaxDeg}};
  j["residual_root"] = {{"force_mean_n", s.residualForceMean},
                        {"force_max_n", s.residualForceMax},
                        {"torque_mean_nm", s.residualTorqueMean},
                        {"torque_max_nm", s.residualTorqueMax},
                        {"vertical_mean_n", s.residualVerticalMean},
                        {"horizontal_mean_n", s.residualHorizontalMean},
                        {"body_weight_n", bodyWeight},
                        {"force_mean_body_weights", s.residualForceMean / bodyWeight},
                        {"force_max_body_weights", s.residualForceMax / bodyWeight}};
  j["feet"] = {{"planted_slide_mps", r.footSlide},
               {"planted_slide_kinematic_mps", r.footSlideTarget},
               {"clearance_m", r.footClearance},
               {"clearance_kinematic_m", r.footClearanceTarget}};
  j["min_pelvis_height_m"] = s.minPelvisHeight;
  j["simulated_pad"] = padJson(r.simulatedPad);
  j["target_stream_pad"] = padJson(r.targetPad);
  j["timing"] = {{"wall_s", r.wallSeconds}, {"realtime_factor", r.realTimeFactor}};
  return j;
}

// --seconds, --no-residual, the control options, --gain-scale and --solver-iterations.
physics::PhysicsRunSettings runSettingsOf(const Args& args) {
  physics::PhysicsRunSettings settings;
  args.number("--seconds", settings.seconds);
  if (args.has("--no-residual")) settings.physics.residualRoot = false;
  applyControlOptions(args, settings.physics);
  args.number("--gain-scale", settings.physics.gainScale);
  args.integer("--solver-iterations", settings.physics.solverIterations);
  return settings;
}

// The --policy MLP, checked against a humanoid built for the clip (it needs the humanoid's dimensions);
// null without --policy.
Result<std::unique_ptr<physics::MotionPolicy<Skeleton> > > policyOf(const Args& args, const BvhClip& clip, const physics::PhysicsSettings& settings) {
  const auto path = args.get("--policy");
  if (!path) return std::unique_ptr<physics::MotionPolicy<Skeleton> >(nullptr);
  auto ref = physics::LoopedReference<Skeleton>::create(clip);
  if (!ref) return ref.error();
  // The MLP policy only reads the humanoid it is given at act() time; this one checks the file.
  auto mlp = eemc::loadMlp(*path);
  if (!mlp) return mlp.error();
  if (mlp->inputSize() != physics::kObservationSize || mlp->outputSize() != physics::kActionSize)
    return makeError(ErrorCode::kValidationError, *path + ": policy MLP must map " + std::to_string(physics::kObservationSize) + " observations to " +
                                                      std::to_string(physics::kActionSize) + " joint offsets, got " +
                                                      std::to_string(mlp->inputSize()) + " -> " + std::to_string(mlp->outputSize()));
  auto h = physics::PhysicsHumanoid<Skeleton>::create(clip.skeleton, ref->clipPoses(), settings);
  if (!h) return h.error();
  auto p = physics::MlpResidualPolicy<Skeleton>::create(std::move(mlp).value(), **h, *path);
  if (!p) return p.error();
  return std::unique_ptr<physics::MotionPolicy<Skeleton> >(std::move(p).value());
}

// What `eemc physics` reports on: the run, the unedited one (--compare) and how they were made.
struct PhysicsReport {
  std::string input, output;
  std::optional<Pad> target;
  std::string targetName;
  const physics::PhysicsRunSettings& settings;
  bool usesMlp = false;
  const physics::PhysicsRunResult& run;
  const std::optional<physics::PhysicsRunResult>& unedited;
  double weight = 0.0, mass = 0.0;  // the body's, N and kg
};

void printPhysicsJson(const PhysicsReport& rep) {
  const physics::PhysicsRunResult& run = rep.run;
  const double weight = rep.weight, mass = rep.mass;
  nlohmann::json j = statsJson(run, weight);
  j["input"] = rep.input;
  j["output"] = rep.output;
  j["seconds"] = rep.settings.seconds;
  j["policy"] = rep.usesMlp ? "mlp" : "reference";
  j["residual_root_enabled"] = rep.settings.physics.residualRoot;
  j["mass_kg"] = mass;
  j["loop_frames"] = {run.loopStart, run.loopEnd};
  if (rep.target) {
    const Pad& target = *rep.target;
    j["target"] = padJson(target);
    if (!rep.targetName.empty()) j["emotion"] = rep.targetName;
    j["distance_to_target"] = padDistance(run.simulatedPad, target);
    if (rep.unedited) {
      j["unedited"] = statsJson(*rep.unedited, weight);
      j["unedited"]["distance_to_target"] = padDistance(rep.unedited->simulatedPad, target);
      j["closer_than_unedited"] = padDistance(run.simulatedPad, target) < padDistance(rep.unedited->simulatedPad, target);
    }
  }
  std::printf("%s\n", j.dump(1).c_str());
}

void printPhysicsText(const PhysicsReport& rep) {
  const physics::PhysicsRunResult& run = rep.run;
  const std::optional<Pad>& target = rep.target;
  const double weight = rep.weight, mass = rep.mass;
  const physics::PhysicsStats& s = run.stats;
  std::printf("input:          %s (loop frames %d-%d), %.1f s simulated, %.1f kg, policy %s\n", rep.input.c_str(), run.loopStart, run.loopEnd,
              rep.settings.seconds, mass, rep.usesMlp ? "mlp" : "reference");
  if (target)
    std::printf("target:         %+.2f %+.2f %+.2f%s%s\n", target->p, target->a, target->d, rep.targetName.empty() ? "" : "  ",
                rep.targetName.c_str());
  std::printf("fell:           %s", s.fell ? "yes" : "no");
  if (s.fell) std::printf(" (at %.2f s: %s)", s.fellTime, s.fellReason.c_str());
  std::printf("\ntracking error: %.2f deg mean (worst step %.2f deg)\n", s.trackingErrorDeg, s.trackingErrorMaxDeg);
  std::printf(
      "residual root:  force mean %.1f N (vertical %.1f N, horizontal %.1f N), max %.1f N; torque mean %.1f N m, max %.1f N m (body weight %.0f "
      "N)%s\n",
      s.residualForceMean, s.residualVerticalMean, s.residualHorizontalMean, s.residualForceMax, s.residualTorqueMean, s.residualTorqueMax, weight,
      rep.settings.physics.residualRoot ? "" : " [disabled]");
  std::printf("feet:           planted slide %.3f m/s (kinematic %.3f), clearance %.1f cm (kinematic %.1f)\n", run.footSlide, run.footSlideTarget,
              100.0 * run.footClearance, 100.0 * run.footClearanceTarget);
  std::printf("simulated PAD:  %+.3f %+.3f %+.3f  %s", run.simulatedPad.p, run.simulatedPad.a, run.simulatedPad.d,
              std::string(nearestEmotionLabel(run.simulatedPad).label->display).c_str());
  if (target) std::printf(", distance to target %.3f", padDistance(run.simulatedPad, *target));
  std::printf("\n");
  if (rep.unedited)
    std::printf("unedited:       %+.3f %+.3f %+.3f, distance to target %.3f (%s)\n", rep.unedited->simulatedPad.p, rep.unedited->simulatedPad.a,
                rep.unedited->simulatedPad.d, padDistance(rep.unedited->simulatedPad, *target),
                padDistance(run.simulatedPad, *target) < padDistance(rep.unedited->simulatedPad, *target) ? "edit is closer" : "edit is NOT closer");
  std::printf("speed:          %.1fx real time (%.3f s wall)\nwrote %s\n", run.realTimeFactor, run.wallSeconds, rep.output.c_str());
}

// One row of `eemc evaluate-physics`: the runs of one edit (or of none) over every walk.
struct PhysicsRow {
  int runs = 0, falls = 0, closer = 0;
  double before = 0, after = 0, track = 0, force = 0, forceMax = 0, torque = 0, torqueMax = 0, rtf = 0, kinAfter = 0;
  double slide = 0, slideTarget = 0, clearance = 0, clearanceTarget = 0;
  double fellAt = 0;  // sum of the fall times
  std::vector<std::string> fallen;

  void add(const physics::PhysicsRunResult& r, const std::string& clipName) {
    ++runs;
    if (r.stats.fell) {
      ++falls;
      fellAt += r.stats.fellTime;
      fallen.push_back(clipName);
    }
    track += r.stats.trackingErrorDeg;
    force += r.stats.residualForceMean;
    forceMax = std::max(forceMax, r.stats.residualForceMax);
    torque += r.stats.residualTorqueMean;
    torqueMax = std::max(torqueMax, r.stats.residualTorqueMax);
    rtf += r.realTimeFactor;
    slide += r.footSlide;
    slideTarget += r.footSlideTarget;
    clearance += r.footClearance;
    clearanceTarget += r.footClearanceTarget;
  }
};

// One walk simulated unedited (row 0) and toward each test emotion (rows 1 to 6); `weight` is set
// from the first walk's body.
Status simulateWalk(const std::string& path, const BvhReadOptions& readOptions, const std::shared_ptr<const ModelBundle>& models,
                    const physics::PhysicsRunSettings& settings, std::vector<PhysicsRow>& rows, double& weight) {
  auto clip = readBvhFile(path, readOptions);
  if (!clip) return clip.error();
  const std::string name = std::filesystem::path(path).stem().string();
  auto base = physics::simulateClip(*clip, models, std::nullopt, settings);
  if (!base) return Error{base.error().code, path + ": " + base.error().message};
  rows[0].add(*base, name);
  if (weight == 0) weight = base->bodyWeight;
  for (int e = 0; e < 6; ++e) {
    const Pad target = findEmotionPreset(kTestEmotions[e])->pad;
    auto r = physics::simulateClip(*clip, models, target, settings);
    if (!r) return Error{r.error().code, path + " -> " + kTestEmotions[e] + ": " + r.error().message};
    PhysicsRow& row = rows[e + 1];
    row.add(*r, name);
    const double db = padDistance(base->simulatedPad, target), da = padDistance(r->simulatedPad, target);
    row.before += db;
    row.after += da;
    row.kinAfter += padDistance(r->targetPad, target);
    row.closer += da < db;
  }
  std::fprintf(stderr, "evaluate-physics: %s done\n", name.c_str());
  return {};
}

void appendEvaluationIntroduction(std::ostringstream& md, const Args& args, const physics::PhysicsRunSettings& settings, std::size_t walks) {
  md << "Written by `eemc evaluate-physics --seconds " << settings.seconds;
  if (args.get("--residual-cap")) md << " --residual-cap " << *args.get("--residual-cap");
  if (args.has("--no-balance")) md << " --no-balance";
  if (args.has("--no-target-velocity")) md << " --no-target-velocity";
  md << "` over " << walks << " neutral walks (`*_walk_normal_*.bvh`), reference-tracking policy, residual root support on";
  if (args.get("--residual-cap")) md << ", capped at " << *args.get("--residual-cap") << " body weights";
  md << ". Distances are between the\n"
        "classifier's clip-final PAD of the **simulated** motion and the target preset; \"before\" is the simulated unedited walk.\n"
        "\"kinematic\" is the distance of the edited PD-target stream itself (what the physics was asked to do). The residual is in\n"
        "body weights (M g). The feet, simulated / kinematic target: planted slide is the ankles' mean horizontal speed in ground\n"
        "contact, clearance how high they lift (include/eemc/offline/motion_quality.hpp).\n\n"
        "| run | falls | mean distance before | after (simulated) | kinematic target | closer | tracking error | residual force mean / max | "
        "residual torque mean / max | planted slide | clearance | real-time factor |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
}

// The table's rows; returns how many emotions came closer than the unedited simulation.
int appendEvaluationRows(std::ostringstream& md, const std::vector<PhysicsRow>& rows, double weight) {
  char buf[640];
  int emotionsCloser = 0;
  for (int i = 0; i < 7; ++i) {
    const PhysicsRow& r = rows[i];
    const double n = std::max(1, r.runs);
    char fellCell[64];
    if (r.falls)
      std::snprintf(fellCell, sizeof fellCell, "%d/%d (at %.1f s)", r.falls, r.runs, r.fellAt / r.falls);
    else
      std::snprintf(fellCell, sizeof fellCell, "0/%d", r.runs);
    char feet[160];
    std::snprintf(feet, sizeof feet, "%.2f / %.2f m/s | %.1f / %.1f cm", r.slide / n, r.slideTarget / n, 100.0 * r.clearance / n,
                  100.0 * r.clearanceTarget / n);
    if (i == 0) {
      std::snprintf(buf, sizeof buf, "| unedited | %s | | | | | %.2f deg | %.2f / %.2f | %.1f / %.1f N m | %s | %.1fx |\n", fellCell, r.track / n,
                    r.force / n / weight, r.forceMax / weight, r.torque / n, r.torqueMax, feet, r.rtf / n);
    } else {
      const bool closer = r.after < r.before;
      emotionsCloser += closer;
      std::snprintf(buf, sizeof buf, "| %s | %s | %.3f | %.3f | %.3f | %d/%d | %.2f deg | %.2f / %.2f | %.1f / %.1f N m | %s | %.1fx |\n",
                    kTestEmotions[i - 1], fellCell, r.before / n, r.after / n, r.kinAfter / n, r.closer, r.runs, r.track / n, r.force / n / weight,
                    r.forceMax / weight, r.torque / n, r.torqueMax, feet, r.rtf / n);
    }
    md << buf;
  }
  return emotionsCloser;
}

void appendEvaluationSummary(std::ostringstream& md, const std::vector<PhysicsRow>& rows, double weight, int emotionsCloser) {
  char buf[640];
  std::snprintf(buf, sizeof buf,
                "\nEmotions whose mean simulated distance fell below the unedited simulation's: **%d of 6**. Body mass %.1f kg (weight %.0f N).\n",
                emotionsCloser, weight / kGravity, weight);
  md << buf;
  int falls = 0, runs = 0;
  double force = 0;
  for (const PhysicsRow& r : rows) {
    falls += r.falls;
    runs += r.runs;
    force += r.force;
  }
  std::snprintf(buf, sizeof buf, "Residual force over all %d runs: mean %.3f body weights.\n", runs, force / std::max(1, runs) / weight);
  md << buf;
  if (falls == 0)
    md << "No run fell.\n";
  else if (falls > 10)
    md << falls << " runs fell; their feet are measured up to the fall.\n";
  else {
    md << "Runs that fell:";
    for (int i = 0; i < 7; ++i)
      for (const std::string& c : rows[i].fallen) md << " " << c << " (" << (i == 0 ? "unedited" : kTestEmotions[i - 1]) << ");";
    md << "\n";
  }
}
}  // namespace

static int runPhysics(int argc, char** argv) {
  Args args = parseArgs(argc, argv, kPhysicsCommand);
  if (!args.error.empty()) return usageError(args.error);
  if (args.positional.size() != 1) return usageError("physics takes exactly one input BVH file");
  const auto out = args.get("-o");
  const TargetRequest request = parseTargetRequest(args);
  if (request.exitCode) return *request.exitCode;
  const physics::PhysicsRunSettings settings = runSettingsOf(args);
  BvhReadOptions readOptions;
  if (auto e = parseBvhReadOptions(args, readOptions); !e.empty()) return usageError(e);

  auto loaded = loadSharedModels(args);
  if (!loaded) return fail(loaded.error());
  const std::shared_ptr<const ModelBundle> models = std::move(loaded).value();
  const std::string& in = args.positional[0];
  auto clip = readBvhFile(in, readOptions);
  if (!clip) return fail(clip.error());

  auto policy = policyOf(args, *clip, settings.physics);
  if (!policy) return fail(Error{policy.error().code, policy.error().message});
  const bool usesMlp = *policy != nullptr;
  auto run = physics::simulateClip(*clip, models, request.pad, settings, std::move(policy).value());
  if (!run) return fail(Error{run.error().code, in + ": " + run.error().message});
  std::optional<physics::PhysicsRunResult> unedited;
  if (args.has("--compare") && request.pad) {
    auto p2 = policyOf(args, *clip, settings.physics);
    if (!p2) return fail(p2.error());
    auto u = physics::simulateClip(*clip, models, std::nullopt, settings, std::move(p2).value());
    if (!u) return fail(Error{u.error().code, in + ": " + u.error().message});
    unedited = std::move(u).value();
  }
  if (auto st = writeOutputBvh(*out, run->motion); !st) return fail(st.error());

  const double weight = run->bodyWeight, mass = weight / kGravity;
  const PhysicsReport report{in, *out, request.pad, request.name, settings, usesMlp, *run, unedited, weight, mass};
  if (args.has("--json"))
    printPhysicsJson(report);
  else
    printPhysicsText(report);
  return 0;
}

int runEvaluatePhysics(int argc, char** argv) {
  Args args = parseArgs(argc, argv, kEvaluatePhysicsCommand);
  if (!args.error.empty()) return usageError(args.error);
  physics::PhysicsRunSettings settings;
  args.number("--seconds", settings.seconds);
  applyControlOptions(args, settings.physics);
  int limitArg = 0;
  args.integer("--limit", limitArg);
  const auto limit = static_cast<std::size_t>(limitArg);
  BvhReadOptions readOptions;
  if (auto e = parseBvhReadOptions(args, readOptions); !e.empty()) return usageError(e);
  auto loaded = loadSharedModels(args);
  if (!loaded) return fail(loaded.error());
  const std::shared_ptr<const ModelBundle> models = std::move(loaded).value();

  auto found = findNeutralWalks(args);
  if (!found) return fail(found.error());
  std::vector<std::string> walks = std::move(found).value();
  if (limit > 0 && walks.size() > limit) walks.resize(limit);

  std::vector<PhysicsRow> rows(7);  // 0 = unedited, 1..6 = emotions
  double weight = 0;                // N, of the first walk's body
  for (const std::string& path : walks)
    if (Status st = simulateWalk(path, readOptions, models, settings, rows, weight); !st) return fail(st.error());

  std::ostringstream md;
  appendEvaluationIntroduction(md, args, settings, walks.size());
  const int emotionsCloser = appendEvaluationRows(md, rows, weight);
  appendEvaluationSummary(md, rows, weight, emotionsCloser);
  if (auto out = args.get("-o")) {
    if (auto st = writeOutputFile(*out, md.str()); !st) return fail(st.error());
    std::printf("wrote %s\n", out->c_str());
  }
  std::printf("%s", md.str().c_str());
  return 0;
}
#endif

extern const Command kPhysicsCommand{"physics", "IN.bvh", "Bullet simulation with the edit in the PD loop", kPhysicsOptions, true, runPhysics};
extern const Command kEvaluatePhysicsCommand{"evaluate-physics", "",   "every neutral walk simulated, unedited and toward six emotions",
                                             kEvaluateOptions,   true, runEvaluatePhysics};

}  // namespace eemc::cli
