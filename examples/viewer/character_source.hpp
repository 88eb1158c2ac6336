#pragma once
// Where the pose a character shows comes from. The viewer computes the baseline pose from the clip
// and the edited pose from EmotionController every frame; a CharacterSource turns that kinematic
// target into the pose that is drawn. Kinematic playback draws the target as is. A physics source
// (issue 7: a simulated body tracking the target with PD control) plugs in here without touching
// the rest of the viewer: makePhysicsSource() returns it once that build exists.
#include <memory>
#include <string>

#include <eemc/pose.hpp>
#include <eemc/skeleton.hpp>

namespace viewer {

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

// nullptr while the physics character (issue 7) is not part of this build.
inline std::unique_ptr<CharacterSource> makePhysicsSource() { return nullptr; }
inline const char* kPhysicsUnavailable = "physics mode: needs the physics build (issue 7)";

}  // namespace viewer
