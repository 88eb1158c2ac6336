// examples/physics: a headless physics-driven character. It walks on the Bullet humanoid for a few
// seconds unedited, is asked (live, mid-walk) to look Sad, then Happy; the edited pose is the PD
// target, so the simulated body changes. Prints what the classifier reads from the simulated motion.
//   eemc-example-physics [IN.bvh] [--seconds S] [--out DIR] [--models DIR]
// Without IN.bvh: the dataset's first neutral walk, else the bundled one (examples/common/example_input.hpp).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include <eemc/eemc.hpp>
#include <eemc/physics/physics_simulation.hpp>

#include "example_input.hpp"

int main(int argc, char** argv) {
  eemc::examples::ExampleArgs args;
  double seconds = 6.0;
  const auto own = [&](const std::string& name, const char* value) {
    if (name != "--seconds") return false;
    seconds = std::atof(value);
    return true;
  };
  if (!eemc::examples::parseExampleArgs(argc, argv, args, own)) {
    std::fprintf(stderr, "usage: eemc-example-physics [IN.bvh] [--seconds S] [--out DIR] [--models DIR]\n");
    return 2;
  }
  if (!(seconds > 0 && seconds <= 3600)) {
    std::fprintf(stderr, "physics: --seconds must be in (0, 3600]\n");
    return 2;
  }
  auto input = eemc::examples::loadExampleInput(args);
  if (!input) {
    std::fprintf(stderr, "physics: %s\n", input.error().message.c_str());
    return 1;
  }
  const std::string& in = input->name;
  const std::string& outDir = args.outDir;
  const eemc::BvhClip& clip = input->clip;
  const std::shared_ptr<const eemc::ModelBundle>& shared = input->models;

  eemc::physics::PhysicsRunSettings settings;
  settings.seconds = seconds;
  auto created = eemc::physics::PhysicsSimulation<eemc::Skeleton>::create(clip, shared, settings);  // reference-tracking policy
  if (!created) {
    std::fprintf(stderr, "physics: %s\n", created.error().message.c_str());
    return 1;
  }
  eemc::physics::PhysicsSimulation<eemc::Skeleton>& sim = **created;
  if (auto st = sim.prepareBaseline(); !st) {
    std::fprintf(stderr, "physics: %s\n", st.error().message.c_str());
    return 1;
  }
  sim.reserve(seconds);

  std::printf("input: %s, %.1f s on a %.1f kg Bullet humanoid (30 Hz control, 20 x 1/600 s substeps)\n", in.c_str(), seconds,
              sim.humanoid().totalMass());
  const long steps = std::lround(seconds * 30.0);
  for (long i = 0; i < steps; ++i) {
    if (i == steps / 3) (void)sim.setTargetPAD(eemc::findEmotionPreset("Sad")->pad);  // live, mid-walk
    if (i == 2 * steps / 3) (void)sim.setTargetPAD(eemc::findEmotionPreset("Happy")->pad);
    if (auto st = sim.step(); !st) {
      std::fprintf(stderr, "physics: %s\n", st.error().message.c_str());
      return 1;
    }
    if ((i + 1) % 30 == 0) {
      const eemc::Classification c = sim.controller().classify();
      std::printf("  t=%4.1f s  pelvis %.2f m  target %-6s  controller reads the edited target as %+.2f %+.2f %+.2f (%s)\n", sim.time(),
                  sim.humanoid().pelvisHeight(),
                  i >= 2 * steps / 3 ? "Happy"
                  : i >= steps / 3   ? "Sad"
                                     : "none",
                  c.live.p, c.live.a, c.live.d, std::string(c.nearest.label->display).c_str());
    }
  }
  const eemc::physics::PhysicsStats s = sim.stats();
  const eemc::BvhClip motion = sim.simulatedClip();
  auto pad = eemc::classifyClipFinal(motion, *shared);
  if (!pad) {
    std::fprintf(stderr, "physics: %s\n", pad.error().message.c_str());
    return 1;
  }
  const std::string path = outDir + "/physics_walk.bvh";
  if (auto st = eemc::writeBvhFile(path, motion); !st) {
    std::fprintf(stderr, "physics: %s\n", st.error().message.c_str());
    return 1;
  }
  std::printf("fell: %s; tracking error %.2f deg; residual root force mean %.1f N (max %.1f N), torque mean %.1f N m\n", s.fell ? "yes" : "no",
              s.trackingErrorDeg, s.residualForceMean, s.residualForceMax, s.residualTorqueMean);
  std::printf("classifier on the simulated motion (whole run): %+.2f %+.2f %+.2f; wrote %s\n", pad->p, pad->a, pad->d, path.c_str());
  return s.fell ? 1 : 0;
}
