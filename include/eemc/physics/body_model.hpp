#pragma once
// The physics character's body model (docs/physics.md, The humanoid): fifteen links, one per role. The
// pelvis is the floating base; chest, neck, hips, ankles and shoulders are spherical joints, knees and
// elbows hinges with limits, wrists fixed (as in the original DeepMimic humanoid, which has no wrist
// gains), with the original's masses, gains and torque limits.
//
// fitBodyModel() fits the geometry to a reference motion given as link frames (link_frames.hpp):
// pivots and bone vectors are averaged over the reference (joints between two roles, such as a spine
// or a clavicle, are folded into the parent link), masses and gains are scaled to the character, each
// bone gets a capsule, each foot a box fitted to the frame in which that ankle is lowest, the ground
// sits under the lowest ankle, and the hinge axis of a knee or elbow is the principal axis of its
// rotations in the reference. Everything is in EEMC's canonical frame (Y up, metres).
#include <algorithm>
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include <eemc/core/heading_frame.hpp>
#include <eemc/core/humanoid_roles.hpp>
#include <eemc/core/math.hpp>
#include <eemc/core/result.hpp>
#include <eemc/physics/physics_math.hpp>
#include <eemc/physics/physics_settings.hpp>

namespace eemc::physics {

enum class JointKind { kRoot, kSpherical, kRevolute, kFixed };

// Links in this order everywhere (observation, action, reports).
inline constexpr std::size_t kLinkCount = 15;
inline constexpr std::array<Role, kLinkCount> kLinkRoles = {Role::kPelvis,        Role::kChest,        Role::kNeck,      Role::kLeftHip,
                                                            Role::kLeftKnee,      Role::kLeftAnkle,    Role::kRightHip,  Role::kRightKnee,
                                                            Role::kRightAnkle,    Role::kLeftShoulder, Role::kLeftElbow, Role::kLeftWrist,
                                                            Role::kRightShoulder, Role::kRightElbow,   Role::kRightWrist};
inline constexpr std::array<int, kLinkCount> kLinkParents = {-1, 0, 1, 0, 3, 4, 0, 6, 7, 1, 9, 10, 1, 12, 13};
inline constexpr std::array<JointKind, kLinkCount> kLinkKinds = {
    JointKind::kRoot,      JointKind::kSpherical, JointKind::kSpherical, JointKind::kSpherical, JointKind::kRevolute,
    JointKind::kSpherical, JointKind::kSpherical, JointKind::kRevolute,  JointKind::kSpherical, JointKind::kSpherical,
    JointKind::kRevolute,  JointKind::kFixed,     JointKind::kSpherical, JointKind::kRevolute,  JointKind::kFixed};
inline constexpr bool isFootLink(std::size_t l) { return l == 5 || l == 8; }
inline constexpr std::array<std::size_t, 2> kFootLinks = {5, 8};                                  // left, right
inline constexpr std::array<std::array<std::size_t, 3>, 2> kLegLinks = {{{3, 4, 5}, {6, 7, 8}}};  // hip, knee, ankle

// The original's humanoid (DeepMimic; docs/method.md, Physics): kg, and Kp (N m/rad), Kd (N m s/rad), torque limit (N m) per link.
struct LinkGains {
  double mass, kp, kd, maxTorque;
};
inline constexpr std::array<LinkGains, kLinkCount> kSpecGains = {{
    {6.0, 0, 0, 0},          // pelvis (floating base)
    {14.0, 1000, 100, 200},  // chest
    {2.0, 100, 10, 50},      // neck
    {4.5, 500, 50, 200},     // l hip
    {3.0, 500, 50, 150},     // l knee
    {1.0, 400, 40, 90},      // l ankle
    {4.5, 500, 50, 200},     // r hip
    {3.0, 500, 50, 150},     // r knee
    {1.0, 400, 40, 90},      // r ankle
    {1.5, 400, 40, 100},     // l shoulder
    {1.0, 300, 30, 60},      // l elbow
    {0.5, 0, 0, 0},          // l wrist (fixed)
    {1.5, 400, 40, 100},     // r shoulder
    {1.0, 300, 30, 60},      // r elbow
    {0.5, 0, 0, 0},          // r wrist (fixed)
}};
inline constexpr double kSpecTotalMass = 45.0;  // kg, sum of the table

// Per-link geometry and servo parameters.
struct LinkModel {
  Role role = Role::kPelvis;
  int joint = -1;   // skeleton joint of the role
  int parent = -1;  // parent link
  JointKind kind = JointKind::kRoot;
  double mass = 0, kp = 0, kd = 0, maxTorque = 0;
  Vec3 inertia{0.0};             // diagonal, Bullet link frame
  Quat jointToBody{1, 0, 0, 0};  // C: Bullet link frame = joint frame * C
  Vec3 comInBody{0.0};           // joint origin -> COM, Bullet link frame
  Vec3 pivotInParentJoint{0.0};  // this joint's origin in the parent role joint's frame (metres)
  Vec3 hingeAxis{1, 0, 0};       // revolute: in the Bullet link frame
  double hingeLo = 0, hingeHi = 0;
  Quat fixedRel{1, 0, 0, 0};  // fixed: joint-frame rotation relative to the parent link's joint frame
  enum class Shape { kCapsule, kBox } shape = Shape::kCapsule;
  double radius = 0, halfLength = 0;  // capsule along the Bullet link's Y axis
  Vec3 halfExtents{0.0};              // box, centred on the COM
};

// The world transforms of the role joints (canonical frame) of one pose.
struct RoleFrames {
  std::array<Vec3, kLinkCount> pos{};
  std::array<Quat, kLinkCount> rot{};
};

// Targets for one control step, in Bullet terms.
struct LinkTargets {
  std::array<btQuaternion, kLinkCount> jointQuat;  // spherical: joint quaternion; revolute: ignored
  std::array<double, kLinkCount> hingeAngle{};
  std::array<Quat, kLinkCount> relative;  // joint-frame rotation relative to the parent (all links >= 1)
  Vec3 rootCom{0.0};                      // base COM, world (canonical)
  Quat rootBody{1, 0, 0, 0};              // base (Bullet frame) orientation
  std::array<bool, 2> footPlanted{};      // left, right: the target's ankle within 0.04 L of its lowest
  std::array<Vec3, 2> ankle{};            // left, right: the target's ankles, world
};

// The fitted body: its links, scale and mass, and where the reference puts the ground and the feet.
struct BodyModel {
  std::array<LinkModel, kLinkCount> links{};
  double bodyScale = 1.0;               // L, metres (heading_frame.hpp, bodyScaleFromRest)
  double totalMass = kSpecTotalMass;    // kg
  double groundY = 0.0;                 // the ground plane's height
  double standingHeight = 1.0;          // mean pelvis height above the ground in the reference
  std::array<double, 2> lowestAnkle{};  // world height of each ankle at its lowest in the reference
};

// The joint targets that put the body into the link frames `fr`.
inline void linkTargetsFromFrames(const BodyModel& body, const RoleFrames& fr, LinkTargets& t) {
  for (std::size_t l = 1; l < kLinkCount; ++l) {
    const LinkModel& m = body.links[l];
    t.relative[l] = glm::normalize(glm::conjugate(fr.rot[m.parent]) * fr.rot[l]);
    const Quat q = glm::normalize(glm::conjugate(m.jointToBody) * t.relative[l] * m.jointToBody);
    t.jointQuat[l] = detail::toBt(q);
    t.hingeAngle[l] = m.kind == JointKind::kRevolute ? std::clamp(detail::twistAngle(q, m.hingeAxis), m.hingeLo, m.hingeHi) : 0.0;
  }
  t.rootBody = glm::normalize(fr.rot[0] * body.links[0].jointToBody);
  t.rootCom = fr.pos[0] + t.rootBody * body.links[0].comInBody;
  for (int side = 0; side < 2; ++side) {
    t.ankle[side] = fr.pos[kFootLinks[side]];
    t.footPlanted[side] = t.ankle[side].y < body.lowestAnkle[side] + 0.04 * body.bodyScale;
  }
}

// --- fitting to a reference ---------------------------------------------------------------------

// The mean over the reference frames `fr` of a world point, worldOf(f), in link l's frame.
template <class WorldOf>
Vec3 meanInLinkFrame(const std::vector<RoleFrames>& fr, std::size_t l, WorldOf worldOf) {
  Vec3 s(0.0);
  for (std::size_t f = 0; f < fr.size(); ++f) s += glm::conjugate(fr[f].rot[l]) * (worldOf(f) - fr[f].pos[l]);
  return s / double(fr.size());
}

// A capsule from `from` to `to` (joint frame) of the given radius: its Bullet frame (Y along the
// bone), centre and inertia (a solid cylinder of the capsule's length, approximately).
inline void fitCapsule(LinkModel& m, const Vec3& from, const Vec3& to, double radius) {
  Vec3 d = to - from;
  double len = glm::length(d);
  if (len < 1e-4) {
    d = Vec3(0, 1, 0);
    len = 1e-4;
  }
  m.jointToBody = detail::rotationBetween(Vec3(0, 1, 0), d / len);
  m.shape = LinkModel::Shape::kCapsule;
  m.radius = radius;
  m.halfLength = 0.5 * len;
  m.comInBody = glm::conjugate(m.jointToBody) * (0.5 * (from + to));
  const double r2 = radius * radius, h = len + radius;
  m.inertia = Vec3(m.mass * (3 * r2 + h * h) / 12.0, m.mass * r2 / 2.0, m.mass * (3 * r2 + h * h) / 12.0);
}

// Masses, gains and torque limits: the original's, scaled to the body (PhysicsSettings::totalMass,
// gainScale; docs/physics.md, Scaling).
inline void scaleMassesAndGains(BodyModel& body, const PhysicsSettings& settings) {
  const double s = body.bodyScale / kReferenceBodyScale;
  body.totalMass = settings.totalMass > 0 ? settings.totalMass : kSpecTotalMass * s * s * s;
  const double massScale = body.totalMass / kSpecTotalMass;
  const double gainScale = massScale * s * s * settings.gainScale;
  for (std::size_t l = 0; l < kLinkCount; ++l) {
    LinkModel& m = body.links[l];
    const LinkGains& g = kSpecGains[l];
    m.mass = g.mass * massScale;
    m.kp = g.kp * gainScale;
    m.kd = g.kd * gainScale;
    m.maxTorque = g.maxTorque * gainScale;
  }
}

// Ground: the lowest ankle of the reference sits 0.08 L above the ground unless the ground at height 0
// is plausible (lowest ankle between 0 and 0.25 L above it). Also the pelvis's mean height above it.
inline void fitGround(BodyModel& body, const std::vector<RoleFrames>& fr) {
  const double L = body.bodyScale;
  double lowestAnkle = 1e9;
  for (std::size_t f = 0; f < fr.size(); ++f) lowestAnkle = std::min({lowestAnkle, fr[f].pos[5].y, fr[f].pos[8].y});
  body.groundY = (lowestAnkle > 0.0 && lowestAnkle < 0.25 * L) ? 0.0 : lowestAnkle - 0.08 * L;
  double pelvisSum = 0;
  for (std::size_t f = 0; f < fr.size(); ++f) pelvisSum += fr[f].pos[0].y - body.groundY;
  body.standingHeight = pelvisSum / double(fr.size());
}

// Foot link l (an ankle): a box whose sole is the ground in the reference frame where that ankle is
// lowest, its front 0.05 L past the toe joint (when the rig has toes; else 0.15 L along the heading),
// its heel 0.07 L behind the ankle. ChildJoints as for fitShapes.
template <class ChildJoints>
void fitFoot(BodyModel& body, std::size_t l, const std::vector<RoleFrames>& fr, const ChildJoints& child) {
  LinkModel& m = body.links[l];
  const double L = body.bodyScale;
  std::size_t best = 0;
  for (std::size_t f = 1; f < fr.size(); ++f)
    if (fr[f].pos[l].y < fr[best].pos[l].y) best = f;
  body.lowestAnkle[l == kFootLinks[0] ? 0 : 1] = fr[best].pos[l].y;
  const Quat R = fr[best].rot[l];
  const Vec3 down = glm::normalize(glm::conjugate(R) * Vec3(0, -1, 0));
  Vec3 toe(0.0);
  if (child.has(l)) toe = glm::conjugate(R) * (child.at(l, best) - fr[best].pos[l]);
  Vec3 fwd = toe - glm::dot(toe, down) * down;
  double toeLen = glm::length(fwd);
  if (toeLen < 1e-6) {
    const Vec3 right = fr[best].pos[6] - fr[best].pos[3];
    Vec3 f = glm::cross(Vec3(0, 1, 0), Vec3(right.x, 0, right.z));
    fwd = glm::conjugate(R) * glm::normalize(f);
    fwd -= glm::dot(fwd, down) * down;
    toeLen = 0.15 * L;
  }
  fwd = glm::normalize(fwd);
  const Vec3 up = -down, side = glm::cross(fwd, up);
  // C: columns (fwd, up, side) of the Bullet frame in joint coordinates.
  const glm::dmat3 C(fwd, up, side);
  m.jointToBody = glm::normalize(glm::quat_cast(C));
  const double h = std::max(0.02 * L, fr[best].pos[l].y - body.groundY);
  const double heel = 0.07 * L, front = toeLen + 0.05 * L;
  const double len = heel + front, width = 0.11 * L;
  m.shape = LinkModel::Shape::kBox;
  m.halfExtents = Vec3(0.5 * len, 0.5 * h, 0.5 * width);
  m.comInBody = Vec3(0.5 * (front - heel), -0.5 * h, 0.0);
  const Vec3 e = 2.0 * m.halfExtents;
  m.inertia = Vec3(m.mass * (e.y * e.y + e.z * e.z) / 12.0, m.mass * (e.x * e.x + e.z * e.z) / 12.0, m.mass * (e.x * e.x + e.y * e.y) / 12.0);
}

// Hinge link l (a knee or an elbow): the principal axis of its rotation vectors over the reference (in
// the Bullet link frame, pointing the way the joint bends), and its limits: the reference's range
// widened by marginDeg, at least [0, 150] degrees of flexion.
inline void fitHinge(LinkModel& m, std::size_t l, const std::vector<RoleFrames>& fr, double marginDeg) {
  const std::size_t F = fr.size();
  Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
  std::vector<Vec3> v(F);
  for (std::size_t f = 0; f < F; ++f) {
    const Quat rel = glm::conjugate(fr[f].rot[m.parent]) * fr[f].rot[l];
    v[f] = detail::logQuat(glm::conjugate(m.jointToBody) * rel * m.jointToBody);
    const Eigen::Vector3d e(v[f].x, v[f].y, v[f].z);
    scatter += e * e.transpose();
  }
  Vec3 axis;
  if (scatter.trace() < 1e-10) {
    axis = Vec3(1, 0, 0);
  } else {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(scatter);
    const Eigen::Vector3d a = es.eigenvectors().col(2);
    axis = glm::normalize(Vec3(a.x(), a.y(), a.z()));
  }
  double mean = 0;
  for (const Vec3& x : v) mean += glm::dot(x, axis);
  if (mean < 0) axis = -axis;
  m.hingeAxis = axis;
  double lo = 1e9, hi = -1e9;
  for (std::size_t f = 0; f < F; ++f) {
    const Quat rel = glm::conjugate(fr[f].rot[m.parent]) * fr[f].rot[l];
    const double a = detail::twistAngle(glm::conjugate(m.jointToBody) * rel * m.jointToBody, axis);
    lo = std::min(lo, a);
    hi = std::max(hi, a);
  }
  const double margin = degToRad(marginDeg);
  m.hingeLo = std::min(0.0, lo) - margin;
  m.hingeHi = std::max(degToRad(150.0), hi + margin);
}

// The shapes of every link (after the masses: the inertias need them). `child` knows the joint just
// beyond a link's role joint that is no role itself (the head beyond the neck, the toes beyond an
// ankle): child.has(l), whether the rig has one, and child.at(l, f), its world position in reference
// frame f (canonical frame).
template <class ChildJoints>
void fitShapes(BodyModel& body, const std::vector<RoleFrames>& fr, const ChildJoints& child) {
  std::array<LinkModel, kLinkCount>& links = body.links;
  auto childPivot = [&](std::size_t child) { return links[child].pivotInParentJoint; };
  const double r = body.bodyScale;
  {
    const Vec3 lh = childPivot(3), rh = childPivot(6);
    const Vec3 mid = 0.5 * (lh + rh);
    fitCapsule(links[0], lh + 0.5 * (Vec3(0.0) - mid), rh + 0.5 * (Vec3(0.0) - mid), 0.11 * r);
  }
  fitCapsule(links[1], Vec3(0.0), childPivot(2), 0.13 * r);
  {
    // Neck + head: toward the head joint if any, else along chest -> neck.
    Vec3 dir(0.0);
    if (child.has(2)) dir = meanInLinkFrame(fr, 2, [&](std::size_t f) { return child.at(2, f); });
    if (glm::length(dir) < 1e-9) dir = glm::conjugate(fr[0].rot[2]) * (fr[0].pos[2] - fr[0].pos[1]);
    fitCapsule(links[2], Vec3(0.0), glm::normalize(dir) * (0.30 * r), 0.10 * r);
  }
  for (std::size_t l : {3u, 6u}) fitCapsule(links[l], Vec3(0.0), childPivot(l + 1), 0.075 * r);
  for (std::size_t l : {4u, 7u}) fitCapsule(links[l], Vec3(0.0), childPivot(l + 1), 0.06 * r);
  for (std::size_t l : {9u, 12u}) fitCapsule(links[l], Vec3(0.0), childPivot(l + 1), 0.05 * r);
  for (std::size_t l : {10u, 13u}) fitCapsule(links[l], Vec3(0.0), childPivot(l + 1), 0.045 * r);
  for (std::size_t l : {11u, 14u}) {
    // Hand: along the forearm, 0.12 L long.
    const Vec3 dir = glm::normalize(meanInLinkFrame(fr, l, [&](std::size_t f) { return 2.0 * fr[f].pos[l] - fr[f].pos[l - 1]; }));
    fitCapsule(links[l], Vec3(0.0), dir * (0.12 * r), 0.045 * r);
    links[l].fixedRel = glm::normalize(glm::conjugate(fr[0].rot[l - 1]) * fr[0].rot[l]);
  }
  for (std::size_t l : {5u, 8u}) fitFoot(body, l, fr, child);
}

// The body model fitted to a reference motion. `joints`: the rig joint of each link (link_frames.hpp);
// `fr`: the reference's link frames (not empty); `bodyScale`: L of the rig's rest pose; `child` as for
// fitShapes. Fails on an implausible body scale.
template <class ChildJoints>
Result<BodyModel> fitBodyModel(const std::array<int, kLinkCount>& joints, const std::vector<RoleFrames>& fr, double bodyScale,
                               const PhysicsSettings& settings, const ChildJoints& child) {
  BodyModel body;
  for (std::size_t l = 0; l < kLinkCount; ++l) {
    LinkModel& m = body.links[l];
    m.role = kLinkRoles[l];
    m.joint = joints[l];
    m.parent = kLinkParents[l];
    m.kind = kLinkKinds[l];
  }
  for (std::size_t l = 1; l < kLinkCount; ++l)
    body.links[l].pivotInParentJoint = meanInLinkFrame(fr, static_cast<std::size_t>(kLinkParents[l]), [&](std::size_t f) { return fr[f].pos[l]; });
  body.bodyScale = bodyScale;
  if (!(bodyScale > 0.05 && bodyScale < 10.0))
    return makeError(ErrorCode::kValidationError, "physics: implausible body scale L = " + std::to_string(bodyScale) + " m");
  scaleMassesAndGains(body, settings);
  fitGround(body, fr);
  fitShapes(body, fr, child);
  for (std::size_t l : {4u, 7u, 10u, 13u}) fitHinge(body.links[l], l, fr, settings.hingeMarginDeg);
  return body;
}

}  // namespace eemc::physics
