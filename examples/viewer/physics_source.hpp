#pragma once
// The viewer's physics mode (built when eemc::physics exists: EEMC_VIEWER_HAVE_PHYSICS): a
// CharacterSource backed by eemc::physics::PhysicsSimulation. The simulation owns its own
// EmotionController and looped reference, so the edited target of every 1/30 s control step is
// computed inside the simulation and goes into the stable PD; the viewer forwards Confirm / Back
// to baseline / intensity / transition time to that controller. The drawn pose is the simulated
// body converted back to the skeleton, interpolated between the last two control steps.
//
// Non-blocking: step() advances by the rendered frame's dt, accumulated, and runs at most
// kMaxStepsPerFrame control steps (~1.3-2 ms each) per call; when a frame falls further behind,
// the excess is dropped (the simulation then runs slower than real time instead of stalling).
//
// A second, target-less EmotionController is fed the simulated poses; its classify() is the live
// classification of the simulated motion (the simulation's own controller classifies its edited
// target stream, not what the body did).
#include <algorithm>
#include <memory>
#include <optional>
#include <string>

#include <eemc/emotion_controller.hpp>
#include <eemc/physics/physics_simulation.hpp>

#include "character_source.hpp"

namespace viewer {

using eemc::Pose;

struct PhysicsStatus {
  bool active = false;
  double time = 0;  // simulated seconds since the (re)start
  bool fell = false;
  double fellTime = -1;
  double supportForce = 0;  // N, residual root force of the last control step
  double supportForceMean = 0;
  double trackingErrorDeg = 0;
  long controlSteps = 0;
  long droppedSteps = 0;  // control steps skipped because frames came too slowly
};

class PhysicsSource final : public CharacterSource {
 public:
  static constexpr int kMaxStepsPerFrame = 2;

  explicit PhysicsSource(std::shared_ptr<const eemc::ModelBundle> models) : models_(std::move(models)) {}
  const char* name() const override { return "physics (Bullet, stable PD)"; }

  // Starts (or restarts) the simulation on `clip` with the viewer's current emotion settings.
  eemc::Status start(const eemc::BvhClip& clip, std::optional<eemc::Pad> target, double intensity, double transition) {
    stop();
    eemc::physics::PhysicsRunSettings settings;
    settings.controller.intensity = intensity;
    settings.controller.transitionSeconds = transition;
    settings.controller.classifyBaseline = true;  // the reference's reading, shown beside the simulated one
    auto sim = eemc::physics::PhysicsSimulation<eemc::Skeleton>::create(clip, models_, settings);
    if (!sim) return sim.error();
    if (auto st = (*sim)->prepareBaseline(); !st) return st;  // one loop of baseline: synthesis can start at once
    (*sim)->setRecording(false);                              // interactive runs are unbounded in time
    auto cls = eemc::EmotionController<eemc::Skeleton>::create((*sim)->skeleton(), models_);
    if (!cls) return cls.error();
    sim_ = std::move(sim).value();
    classifier_.emplace(std::move(cls).value());
    const int n = sim_->skeleton().jointCount();
    prev_ = cur_ = scratch_ = Pose(n);
    if (target) {
      if (auto st = sim_->setTargetPAD(*target); !st) return stopWith(st);
    }
    // The first step places the body in the first target pose.
    if (auto st = sim_->step(); !st) return stopWith(st);
    cur_ = prev_ = sim_->simulatedPose();
    (void)classifier_->update(cur_, sim_->humanoid().controlDt(), scratch_);
    accumulated_ = 0;
    dropped_ = 0;
    error_.clear();
    return {};
  }
  void stop() {
    sim_.reset();
    classifier_.reset();
  }
  bool active() const { return sim_ != nullptr; }

  // CharacterSource: a scrub or a new clip restarts the simulation (the caller calls start()).
  void reset(const eemc::Skeleton&, const eemc::Pose&) override {}

  // `target` (the viewer's kinematic edit) is not used: the simulation computes its own edited
  // target each control step from the looped reference, through its own controller.
  void step(const eemc::Pose&, double dt, eemc::Pose& shown) override {
    if (!sim_) return;
    const double dtc = sim_->humanoid().controlDt();
    accumulated_ += std::max(0.0, dt);
    int steps = 0;
    while (accumulated_ >= dtc && steps < kMaxStepsPerFrame && error_.empty()) {
      prev_ = cur_;
      if (auto st = sim_->step(); !st) {
        error_ = st.error().message;
        break;
      }
      cur_ = sim_->simulatedPose();
      if (auto st = classifier_->update(cur_, dtc, scratch_); !st) error_ = st.error().message;
      accumulated_ -= dtc;
      ++steps;
    }
    if (accumulated_ >= dtc) {  // too far behind: drop the excess rather than stall the frame loop
      const long extra = static_cast<long>(accumulated_ / dtc);
      dropped_ += extra;
      accumulated_ -= extra * dtc;
    }
    alpha_ = std::clamp(accumulated_ / dtc, 0.0, 1.0);
    interpolate(prev_, cur_, alpha_, shown);
  }

  // The unedited looped reference at the drawn simulated time (for the kinematic reference character).
  void referencePose(eemc::Pose& out) const {
    if (!sim_) return;
    sim_->reference().sample(std::max(0.0, drawnTime()), out);
  }

  eemc::Status setTarget(const std::optional<eemc::Pad>& target) {
    if (!sim_) return {};
    if (!target) {
      sim_->clearTarget();
      return {};
    }
    return sim_->setTargetPAD(*target);
  }
  void setIntensity(double v) {
    if (sim_) (void)sim_->controller().setIntensity(v);
  }
  void setTransitionTime(double v) {
    if (sim_) (void)sim_->controller().setTransitionTime(v);
  }

  // Live classification of the simulated motion, and of the reference stream the simulation tracks.
  eemc::Classification classify() const { return classifier_ ? classifier_->classify() : eemc::Classification{}; }
  eemc::Classification classifyReference() const { return sim_ ? sim_->controller().baselineClassification() : eemc::Classification{}; }
  eemc::SynthesisStatus synthesisStatus() const { return sim_ ? sim_->controller().synthesisStatus() : eemc::SynthesisStatus::kIdle; }
  const std::string& error() const { return error_; }

  PhysicsStatus status() const {
    PhysicsStatus s;
    if (!sim_) return s;
    const eemc::physics::PhysicsStats st = sim_->stats();
    s.active = true;
    s.time = sim_->time();
    s.fell = st.fell;
    s.fellTime = st.fellTime;
    s.supportForce = sim_->lastResidualForce();
    s.supportForceMean = st.residualForceMean;
    s.trackingErrorDeg = st.trackingErrorDeg;
    s.controlSteps = st.controlSteps;
    s.droppedSteps = dropped_;
    return s;
  }

 private:
  eemc::Status stopWith(const eemc::Status& st) {
    stop();
    return st;
  }
  double drawnTime() const { return sim_->time() - (1.0 - alpha_) * sim_->humanoid().controlDt(); }
  static void interpolate(const Pose& a, const Pose& b, double t, Pose& out) {
    if (out.jointCount() != b.jointCount()) out = Pose(b.jointCount());
    for (int j = 0; j < b.jointCount(); ++j) {
      out.translations[j] = glm::mix(a.translations[j], b.translations[j], t);
      out.rotations[j] = glm::normalize(glm::slerp(a.rotations[j], b.rotations[j], t));
    }
  }

  std::shared_ptr<const eemc::ModelBundle> models_;
  std::unique_ptr<eemc::physics::PhysicsSimulation<eemc::Skeleton>> sim_;
  std::optional<eemc::EmotionController<eemc::Skeleton>> classifier_;
  Pose prev_, cur_, scratch_;
  double accumulated_ = 0, alpha_ = 1;
  long dropped_ = 0;
  std::string error_;
};

inline std::unique_ptr<PhysicsSource> makePhysicsSource(std::shared_ptr<const eemc::ModelBundle> models) {
  return std::make_unique<PhysicsSource>(std::move(models));
}

}  // namespace viewer
