#pragma once
// Where the expression layer's segments sit on one rig, and how a layer sample moves them.
//
// A segment runs from one role joint to another (pelvis to chest, chest to neck, neck to the head's
// end, shoulder to elbow, elbow to wrist). It is turned at its pivot: the first joint after its start on
// the way to its end (so turning the lower trunk at the first spine joint leaves the legs where they
// are), or the start itself when the end is its child. The head's end is the last joint up the chain
// above the neck (the one whose rest offset points most upward at each step), and for the bundled
// Skeleton (or any rig whose joint(j) has an endSite) that joint's end site when it has one.
//
// apply() works on the pose and its world kinematics together, top down: the pelvis height first, then
// each segment turned so that its direction becomes the input's direction turned by the segment's
// swing. Children follow their pivot, so a segment lands on its target whatever its parents did.
// Directions are measured in EEMC's canonical frame and the heading frame; joint axes never matter.
// create() allocates; measure() and apply() do not.
#include <array>
#include <span>
#include <vector>

#include <eemc/core/heading_frame.hpp>
#include <eemc/core/pose.hpp>
#include <eemc/core/skeleton_traits.hpp>
#include <eemc/models/expression_layer.hpp>

namespace eemc {

template <HumanoidSkeleton S>
class ExpressionRig {
 public:
  static Result<ExpressionRig> create(const S& skeleton) {
    using T = SkeletonTraits<S>;
    if (auto st = validateSkeleton(skeleton); !st) return st.error();
    ExpressionRig rig;
    const int n = T::jointCount(skeleton);
    rig.frame_ = canonicalFrameOf(skeleton);
    rig.parents_.resize(static_cast<std::size_t>(n));
    for (int j = 0; j < n; ++j) rig.parents_[static_cast<std::size_t>(j)] = T::parent(skeleton, j);
    auto role = [&](Role r) { return T::roleJoint(skeleton, r); };
    // The head's end: up the chain above the neck, judged in the rest pose (bone frames may be turned).
    const Pose rest = restPose(skeleton);
    std::vector<Vec3> restWorld(static_cast<std::size_t>(n));
    std::vector<Quat> restWorldRot(static_cast<std::size_t>(n));
    forwardKinematics(skeleton, rest, restWorld, restWorldRot);
    int head = -1;
    for (int at = role(Role::kNeck);;) {
      int best = -1;
      double bestUp = -1e300;
      for (int j = 0; j < n; ++j) {
        if (rig.parents_[static_cast<std::size_t>(j)] != at) continue;
        const double up = rig.frame_.directionToCanonical(restWorld[static_cast<std::size_t>(j)] - restWorld[static_cast<std::size_t>(at)]).y;
        if (up > bestUp) {
          bestUp = up;
          best = j;
        }
      }
      if (best < 0) break;
      head = at = best;
    }
    rig.head_ = head;
    if constexpr (requires { skeleton.joint(head).endSite; }) {  // a rig that keeps end sites (the BVH Skeleton)
      if (head >= 0 && skeleton.joint(head).endSite) rig.headEnd_ = *skeleton.joint(head).endSite;
    }
    const std::array<std::pair<Role, Role>, kExpressionSegmentCount> ends = {{{Role::kPelvis, Role::kChest},
                                                                              {Role::kChest, Role::kNeck},
                                                                              {Role::kNeck, Role::kNeck},
                                                                              {Role::kLeftShoulder, Role::kLeftElbow},
                                                                              {Role::kRightShoulder, Role::kRightElbow},
                                                                              {Role::kLeftElbow, Role::kLeftWrist},
                                                                              {Role::kRightElbow, Role::kRightWrist}}};
    for (std::size_t s = 0; s < kExpressionSegmentCount; ++s) {
      Segment& seg = rig.segments_[s];
      seg.start = role(ends[s].first);
      seg.end = s == static_cast<std::size_t>(ExpressionSegment::kHead) ? head : role(ends[s].second);
      if (seg.end < 0 || seg.end == seg.start) {
        seg.start = -1;
        continue;
      }  // a rig with nothing above the neck
      // The path end -> start; the pivot is the joint on it right after the start.
      int child = seg.end, at = rig.parents_[static_cast<std::size_t>(seg.end)];
      while (at >= 0 && at != seg.start) {
        child = at;
        at = rig.parents_[static_cast<std::size_t>(at)];
      }
      if (at != seg.start)
        return makeError(ErrorCode::kValidationError, "expression rig: segment " + std::string(kExpressionSegmentNames[s]) + ": " +
                                                          detail::jointLabel(skeleton, seg.end) + " is not below " +
                                                          detail::jointLabel(skeleton, seg.start));
      seg.pivot = child == seg.end ? seg.start : child;
    }
    rig.placeUpperTrunkPastZeroLengthNeck(restWorld, restWorldRot, role(Role::kPelvis));
    rig.pelvis_ = role(Role::kPelvis);
    // Every joint's subtree, as index ranges into one list (parents precede children in a valid rig).
    rig.subtreeBegin_.assign(static_cast<std::size_t>(n), 0);
    rig.subtreeEnd_.assign(static_cast<std::size_t>(n), 0);
    for (int j = 0; j < n; ++j) {
      rig.subtreeBegin_[static_cast<std::size_t>(j)] = static_cast<int>(rig.subtrees_.size());
      for (int k = j; k < n; ++k)
        if (isBelowOrAt(rig.parents_, k, j)) rig.subtrees_.push_back(k);
      rig.subtreeEnd_[static_cast<std::size_t>(j)] = static_cast<int>(rig.subtrees_.size());
    }
    return rig;
  }

  bool hasSegment(ExpressionSegment s) const { return segments_[static_cast<std::size_t>(s)].start >= 0; }

  // The end point of a segment, canonical (the head's end site included).
  Vec3 endPoint(std::size_t s, std::span<const Vec3> worldPos, std::span<const Quat> worldRot) const {
    const Segment& seg = segments_[s];
    const auto e = static_cast<std::size_t>(seg.end);
    if (s == static_cast<std::size_t>(ExpressionSegment::kHead) && headEnd_) return frame_.toCanonical(worldPos[e] + worldRot[e] * *headEnd_);
    return frame_.toCanonical(worldPos[e]);
  }
  Vec3 startPoint(std::size_t s, std::span<const Vec3> worldPos) const {
    return frame_.toCanonical(worldPos[static_cast<std::size_t>(segments_[s].start)]);
  }

  // Unit directions of the segments in the heading frame (zero for a segment the rig lacks).
  void measure(std::span<const Vec3> worldPos, std::span<const Quat> worldRot, const HeadingFrame& heading,
               std::array<Vec3, kExpressionSegmentCount>& out) const {
    for (std::size_t s = 0; s < kExpressionSegmentCount; ++s) {
      if (segments_[s].start < 0) {
        out[s] = Vec3(0.0);
        continue;
      }
      const Vec3 d = endPoint(s, worldPos, worldRot) - startPoint(s, worldPos);
      const Vec3 local(glm::dot(d, heading.right), glm::dot(d, heading.up), glm::dot(d, heading.forward));
      const double len = glm::length(local);
      out[s] = len > 1e-12 ? local / len : Vec3(0.0);
    }
  }

  // Moves the pose (local translations and rotations, native) and its world kinematics (native) by
  // the sample: `bodyScale` is L in metres. The sample's swings are already weighted. A hand the
  // layer brings into the body is the IK's to keep out (body_ik_solver.hpp).
  void apply(std::span<Vec3> translations, std::span<Quat> rotations, std::span<Vec3> worldPos, std::span<Quat> worldRot, const HeadingFrame& heading,
             const ExpressionSample& x, double bodyScale) const {
    std::array<Vec3, kExpressionSegmentCount> input{};
    measure(worldPos, worldRot, heading, input);
    if (x.pelvisHeight != 0.0) {
      const Vec3 shift = frame_.fromCanonical(Vec3(0.0, x.pelvisHeight * bodyScale, 0.0));
      const auto pe = static_cast<std::size_t>(pelvis_);
      const int parent = parents_[pe];
      translations[pe] += parent >= 0 ? glm::conjugate(worldRot[static_cast<std::size_t>(parent)]) * shift : shift;
      for (int k = subtreeBegin_[pe]; k < subtreeEnd_[pe]; ++k) worldPos[static_cast<std::size_t>(subtrees_[static_cast<std::size_t>(k)])] += shift;
    }
    for (std::size_t s = 0; s < kExpressionSegmentCount; ++s) {
      const Segment& seg = segments_[s];
      if (seg.start < 0 || !(glm::length(x.swing[s]) > 1e-9) || input[s] == Vec3(0.0)) continue;
      const Vec3 swing =
          s == static_cast<std::size_t>(ExpressionSegment::kHead) && headOnChest_
              ? neckShareOfHead_ * x.swing[static_cast<std::size_t>(ExpressionSegment::kUpperTrunk)] + (1.0 - neckShareOfHead_) * x.swing[s]
              : x.swing[s];
      // Target direction: the input's, turned by the swing (both in the heading frame), then world.
      const Vec3 t = quatFromRotationVector(swing) * input[s];
      const Vec3 target = t.x * heading.right + t.y * heading.up + t.z * heading.forward;
      const Vec3 a = startPoint(s, worldPos), b = endPoint(s, worldPos, worldRot);
      const Vec3 p = frame_.toCanonical(worldPos[static_cast<std::size_t>(seg.pivot)]);
      const Vec3 goal = a + glm::length(b - a) * target;
      turnSubtree(seg.pivot, rotationVectorBetween(b - p, goal - p), rotations, worldPos, worldRot);
    }
  }

 private:
  struct Segment {
    int start = -1, end = -1, pivot = -1;
  };

  // A rig whose neck joint sits on its chest (a zero-length chest-to-neck bone, as in CMU-style rigs)
  // has no upper-trunk direction there: the segment then runs from the chest to the first joint up the
  // head's chain that is clear of it, and turns at the chest, so the bend goes into the chest (the
  // shoulders and head follow) instead of being lost or landing in the neck.
  void placeUpperTrunkPastZeroLengthNeck(const std::vector<Vec3>& restWorld, const std::vector<Quat>& restWorldRot, int pelvis) {
    Segment& seg = segments_[static_cast<std::size_t>(ExpressionSegment::kUpperTrunk)];
    if (seg.start < 0 || pelvis < 0) return;
    const auto at = [&](int j) { return restWorld[static_cast<std::size_t>(j)]; };
    const double trunk = glm::length(at(seg.end) - at(pelvis));
    if (!(glm::length(at(seg.end) - at(seg.start)) < kZeroLengthFraction * trunk)) return;
    for (int j = head_; j >= 0 && j != seg.end; j = parents_[static_cast<std::size_t>(j)]) {
      // The lowest joint of the head's chain clear of the chest wins: walk down from the head.
      if (glm::length(at(j) - at(seg.start)) >= kZeroLengthFraction * trunk) seg.end = j;
    }
    if (glm::length(at(seg.end) - at(seg.start)) < kZeroLengthFraction * trunk) return;  // nothing above: keep as is
    seg.pivot = seg.start;
    const Segment& head = segments_[static_cast<std::size_t>(ExpressionSegment::kHead)];
    headOnChest_ = head.start >= 0 && glm::length(at(head.start) - at(seg.start)) < kZeroLengthFraction * trunk;
    if (headOnChest_) {  // the missing neck base, placed as the actors' is between the chest and the head joint
      const Vec3 end = headEnd_ ? at(head_) + restWorldRot[static_cast<std::size_t>(head_)] * *headEnd_ : at(head_);
      const double span = glm::length(end - at(seg.start));
      neckShareOfHead_ = span > 0.0 ? std::min(1.0, kNeckBaseShare * glm::length(at(head_) - at(seg.start)) / span) : 0.0;
    }
  }
  static constexpr double kZeroLengthFraction = 0.05;  // of the pelvis-to-neck distance in the rest pose
  // On such a rig the head segment also starts at the chest, so it spans the neck and the head and its
  // turn pivots there: it takes the upper trunk's swing for the neck's share of its length and the
  // head's for the rest, which puts the head about where a rig with a neck base would. The neck base
  // is placed as the actors' is: their chest-to-neck bone is 0.72 of their chest-to-head-joint distance.
  static constexpr double kNeckBaseShare = 0.72;

  static bool isBelowOrAt(const std::vector<int>& parents, int j, int ancestor) {
    for (int at = j; at >= 0; at = parents[static_cast<std::size_t>(at)])
      if (at == ancestor) return true;
    return false;
  }

  // Turns `pivot` and everything below it about the pivot's position by a rotation vector given in the
  // canonical frame.
  void turnSubtree(int pivot, const Vec3& turnCanonical, std::span<Quat> rotations, std::span<Vec3> worldPos, std::span<Quat> worldRot) const {
    if (!(glm::dot(turnCanonical, turnCanonical) > 1e-24)) return;
    const Quat q = quatFromRotationVector(frame_.directionFromCanonical(turnCanonical));  // the same turn in the skeleton's axes
    const glm::dmat3 m = glm::mat3_cast(q);  // a subtree has up to a dozen joints: a matrix turns each for less
    const auto pv = static_cast<std::size_t>(pivot);
    const Vec3 centre = worldPos[pv];
    // World rotations stay unit to rounding (a frame turns each at most seven times, and forward
    // kinematics rebuilds them every frame); the local rotation written back is normalised.
    for (int k = subtreeBegin_[pv]; k < subtreeEnd_[pv]; ++k) {
      const auto j = static_cast<std::size_t>(subtrees_[static_cast<std::size_t>(k)]);
      worldPos[j] = centre + m * (worldPos[j] - centre);
      worldRot[j] = q * worldRot[j];
    }
    const int parent = parents_[pv];
    rotations[pv] = parent >= 0 ? glm::normalize(glm::conjugate(worldRot[static_cast<std::size_t>(parent)]) * worldRot[pv]) : worldRot[pv];
  }

  CanonicalFrame frame_;
  std::vector<int> parents_;
  std::array<Segment, kExpressionSegmentCount> segments_{};
  int head_ = -1, pelvis_ = -1;
  bool headOnChest_ = false;      // the head segment starts at the chest too (placeUpperTrunkPastZeroLengthNeck)
  double neckShareOfHead_ = 0.0;  // then: the missing neck's share of the head segment's length
  std::optional<Vec3> headEnd_;
  std::vector<int> subtrees_, subtreeBegin_, subtreeEnd_;
};

}  // namespace eemc
