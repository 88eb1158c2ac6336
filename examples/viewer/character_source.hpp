#pragma once
// Where the pose a character shows comes from. The viewer computes the baseline pose from the clip
// and the edited pose from EmotionController every frame; a CharacterSource turns that kinematic
// target into the pose that is drawn. Kinematic playback draws the target as is. A physics source
// (physics_source.hpp: a simulated body tracking the edited pose with stable PD control) plugs in
// here: makePhysicsSource() returns it when the viewer is built with eemc::physics, else nullptr.
#include <memory>
#include <string>

#include <eemc/bvh/bvh.hpp>
#include <eemc/bvh/skeleton.hpp>
#include <eemc/core/pose.hpp>

namespace viewer {

inline const char* kPhysicsUnavailable = "physics mode: needs the physics build (Bullet: install libbullet-dev and rebuild)";

class CharacterSource {
 public:
  virtual ~CharacterSource() = default;
  virtual const char* name() const = 0;
  // A new clip, a loop or a scrub: the stream restarts at `start` (no velocity carried over).
  virtual void reset(const eemc::Skeleton& skeleton, const eemc::Pose& start) = 0;
  // One frame: `target` is the kinematic pose wanted now, `dt` seconds after the previous step.
  virtual void step(const eemc::Pose& target, double dt, eemc::Pose& shown) = 0;
};

class KinematicSource final : public CharacterSource {
 public:
  const char* name() const override { return "kinematic playback"; }
  void reset(const eemc::Skeleton&, const eemc::Pose&) override {}
  void step(const eemc::Pose& target, double, eemc::Pose& shown) override { shown = target; }
};

}  // namespace viewer

#ifdef EEMC_VIEWER_HAVE_PHYSICS
// Physics mode: a simulated body (eemc::physics::PhysicsSimulation) tracks the edited pose.
#include "physics_source.hpp"
#else
#include <optional>

#include <eemc/emotion_controller.hpp>

namespace viewer {
// Without the physics build (no Bullet): the same interface, never constructed, so the viewer has
// no #ifdefs; the toggle is shown disabled with kPhysicsUnavailable as its tooltip.
struct PhysicsStatus {
  bool active = false;
  double time = 0;
  bool fell = false;
  double fellTime = -1, supportForce = 0, supportForceMean = 0, trackingErrorDeg = 0;
  long controlSteps = 0, droppedSteps = 0;
};
class PhysicsSource final : public CharacterSource {
 public:
  const char* name() const override { return "physics (not built)"; }
  eemc::Status start(const eemc::BvhClip&, std::optional<eemc::Pad>, double, double) {
    return eemc::makeError(eemc::ErrorCode::kUnsupported, kPhysicsUnavailable);
  }
  void stop() {}
  bool active() const { return false; }
  void reset(const eemc::Skeleton&, const eemc::Pose&) override {}
  void step(const eemc::Pose&, double, eemc::Pose&) override {}
  void referencePose(eemc::Pose&) const {}
  eemc::Status setTarget(const std::optional<eemc::Pad>&) { return {}; }
  void setIntensity(double) {}
  void setTransitionTime(double) {}
  eemc::Classification classify() const { return {}; }
  eemc::Classification classifyReference() const { return {}; }
  eemc::SynthesisStatus synthesisStatus() const { return eemc::SynthesisStatus::kIdle; }
  const std::string& error() const { return error_; }
  PhysicsStatus status() const { return {}; }

 private:
  std::string error_;
};
inline std::unique_ptr<PhysicsSource> makePhysicsSource(std::shared_ptr<const eemc::ModelBundle>) { return nullptr; }
}  // namespace viewer
#endif
