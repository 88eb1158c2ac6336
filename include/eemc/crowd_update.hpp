#pragma once
// updateCrowd(): one frame for a batch of characters, the call an engine's job system makes per batch
// (docs/engine-integration.md, "Worker threads"). The caller owns everything: the controllers, the
// pose buffers each CrowdMember points into, and the CrowdMember array itself, set up once and reused
// every frame; updateCrowd() allocates nothing on success.
//
// Batches may run on different threads at once when no controller is in two of them: a controller's
// state is its own, and what characters share is immutable (the ModelBundle, a sibling's IK tables
// and expression rig) or thread-safe (SynthesisBudget::take()). Call the shared budget's newFrame()
// before the frame's batches start, and read the controllers after they have all finished.
#include <span>

#include <eemc/core/math.hpp>
#include <eemc/core/result.hpp>
#include <eemc/core/skeleton_traits.hpp>
#include <eemc/emotion_controller.hpp>

namespace eemc {

// One character in a batch: its controller and the caller's buffers (nothing here owns memory).
template <HumanoidSkeleton S>
struct CrowdMember {
  EmotionController<S>* controller = nullptr;
  std::span<const Vec3> translations;  // this frame's baseline pose (local, skeleton units)
  std::span<const Quat> rotations;
  std::span<Vec3> outTranslations;  // the edited pose; may alias the inputs
  std::span<Quat> outRotations;
  Status status;  // this character's update() result on the last updateCrowd()
};

// What one batch did on its frame.
struct CrowdBatchReport {
  int updated = 0;            // members whose update() succeeded
  int failed = 0;             // members whose update() failed: their status says why, and they show their last good pose
  int edited = 0;             // members whose IK ran (some edit had weight)
  int synthesisDeferred = 0;  // members whose synthesis stage was due but found the crowd's budget spent
};

// Updates every member of `batch` by `dt`, in order (each exactly as EmotionController::update()), and
// tells how it went. A member without a controller fails with an error saying so.
template <HumanoidSkeleton S>
CrowdBatchReport updateCrowd(std::span<CrowdMember<S>> batch, double dt) {
  CrowdBatchReport report;
  for (CrowdMember<S>& m : batch) {
    if (!m.controller) {
      m.status = makeError(ErrorCode::kInvalidArgument, "updateCrowd: a member has no controller");
      ++report.failed;
      continue;
    }
    m.status = m.controller->update(m.translations, m.rotations, dt, m.outTranslations, m.outRotations);
    if (!m.status) {
      ++report.failed;
      continue;
    }
    ++report.updated;
    const FrameReport& frame = m.controller->lastFrame();
    report.edited += frame.edited ? 1 : 0;
    report.synthesisDeferred += frame.synthesisDeferred ? 1 : 0;
  }
  return report;
}

}  // namespace eemc
