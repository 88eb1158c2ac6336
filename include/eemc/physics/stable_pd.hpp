#pragma once
// StablePdJointMotor: an implicit ("stable") PD servo on one spherical or revolute joint of a
// btMultiBody, solved by Bullet's constraint solver together with the contacts.
//
// The torque of an implicit PD controller evaluated at the end of the step is
//     tau = Kp (q* - q_n - dt qdot_{n+1}) + Kd (qdot* - qdot_{n+1}) = D (v_t - qdot_{n+1}),
//     D = Kp dt + Kd,  v_t = (Kp (q* - q_n) + Kd qdot*) / D.
// qdot* is the target's own velocity: without it a servo lags a moving target by Kd/Kp times its speed
// (0.1 s with the original's gains: 40 degrees of a knee that straightens at 7 rad/s before heel strike).
// That is a soft velocity constraint toward v_t whose impulse lambda = tau dt obeys
// qdot_{n+1} = v_t - cfm lambda with cfm = 1 / (D dt). Bullet's sequential-impulse solver converges
// to exactly this when a row carries rhs = (v_t - qdot_free) / (A + cfm), m_cfm = cfm / (A + cfm) and
// jacDiagABInv = 1 / (A + cfm) (A = the row's effective inverse inertia). The impulse is clamped to
// +-tauMax dt, so torque limits hold exactly. Because the velocity term is implicit, the servo stays
// stable at gains where an explicit PD at 600 Hz would blow up (a 1 kg foot with Kd = 40 N m s/rad
// has Kd dt / I ~ 13 >> 2). Spherical joints use three rows along the child-frame axes with the rotation
// error log(q^-1 q*) of the joint quaternion; revolute joints one row along the hinge axis.
// Rows are written in joint space (unit Jacobians), one articulated-body solve per row.
#include <cmath>

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

namespace eemc::physics {

// Rotation vector (axis * angle, angle in [0, pi]) of a unit quaternion.
inline btVector3 quatLog(const btQuaternion& qIn) {
  btQuaternion q = qIn;
  if (q.getW() < 0) q = btQuaternion(-q.getX(), -q.getY(), -q.getZ(), -q.getW());
  const btVector3 v(q.getX(), q.getY(), q.getZ());
  const btScalar s = v.length();
  if (s < btScalar(1e-7)) return v * btScalar(2);
  const btScalar angle = btScalar(2) * std::atan2(s, q.getW());
  return v * (angle / s);
}

// A row on one multibody only: the other side is Bullet's fixed solver body.
inline btMultiBodySolverConstraint& newRow(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data) {
  btMultiBodySolverConstraint& row = rows.expandNonInitializing();
  row.m_solverBodyIdA = data.m_fixedBodyId;
  row.m_solverBodyIdB = data.m_fixedBodyId;
  row.m_multiBodyA = nullptr;
  row.m_multiBodyB = nullptr;
  return row;
}

class StablePdJointMotor : public btMultiBodyConstraint {
 public:
  // `spherical`: three rows; otherwise the link must be a revolute joint (one PD row plus, near a
  // limit set with setLimits, one unilateral limit row).
  StablePdJointMotor(btMultiBody* body, int link, bool spherical)
      : btMultiBodyConstraint(body, nullptr, link, -1, spherical ? 3 : 2, false, MULTIBODY_CONSTRAINT_SPHERICAL_MOTOR), spherical_(spherical) {
    m_maxAppliedImpulse = 0;
  }

  void setGains(btScalar kp, btScalar kd, btScalar maxTorque) {
    kp_ = kp;
    kd_ = kd;
    maxTorque_ = maxTorque;
  }
  void setLimits(btScalar lo, btScalar hi) {
    lo_ = lo;
    hi_ = hi;
    hasLimits_ = true;
  }
  // Spherical: the joint quaternion target (Bullet's joint-space convention). Revolute: angle in radians.
  void setTarget(const btQuaternion& q) { targetQuat_ = q; }
  void setTarget(btScalar angle) { targetAngle_ = angle; }
  // The target's velocity: spherical, the angular velocity in the child frame (the dof axes); revolute,
  // rad/s in x. Zero by default.
  void setTargetVelocity(const btVector3& v) { targetVel_ = v; }
  btScalar kp() const { return kp_; }
  btScalar kd() const { return kd_; }
  btScalar maxTorque() const { return maxTorque_; }
  const btQuaternion& targetRotation() const { return targetQuat_; }  // spherical
  btScalar targetAngle() const { return targetAngle_; }               // revolute
  const btVector3& targetVelocity() const { return targetVel_; }

  void finalizeMultiDof() override {
    allocateJacobiansMultiDof();
    m_numDofsFinalized = m_jacSizeBoth;
    // Joint-space rows: the Jacobian of dof k of this joint is the unit vector at that dof (for a
    // spherical joint the dofs are the child-frame components of the relative angular velocity).
    const int offset = 6 + m_bodyA->getLink(m_linkA).m_dofOffset;
    for (int r = 0; r < m_numRows; ++r) {
      btScalar* j = jacobianA(r);
      for (int i = 0; i < m_jacSizeA; ++i) j[i] = 0;
      j[offset + (spherical_ ? r : 0)] = 1;
    }
  }
  int getIslandIdA() const override { return islandOf(m_linkA); }
  int getIslandIdB() const override { return islandOf(m_linkA); }
  void debugDraw(btIDebugDraw*) override {}

  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data, const btContactSolverInfo& info) override {
    if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
    const btScalar dt = info.m_timeStep;
    const btScalar D = kp_ * dt + kd_;
    if (!(D > 0)) return;
    const btScalar cfm = btScalar(1) / (D * dt);
    const btScalar maxImpulse = maxTorque_ * dt;
    const btVector3 zero(0, 0, 0);
    btVector3 err(0, 0, 0);
    const btScalar angle = spherical_ ? btScalar(0) : m_bodyA->getJointPos(m_linkA);
    if (spherical_) {
      const btScalar* p = m_bodyA->getJointPosMultiDof(m_linkA);
      const btQuaternion current(p[0], p[1], p[2], p[3]);
      err = quatLog(current.inverse() * targetQuat_);  // child frame = the dof axes
    } else {
      err[0] = targetAngle_ - angle;
    }
    const int pdRows = spherical_ ? 3 : 1;
    for (int r = 0; r < pdRows; ++r) {
      btMultiBodySolverConstraint& row = newRow(rows, data);
      const btScalar relVel = fillMultiBodyConstraint(row, data, jacobianA(r), nullptr, zero, zero, zero, zero, 0, info, -maxImpulse, maxImpulse,
                                                      false, 1, false, 0, 0, 1);
      setSoftRow(row, relVel, (kp_ * err[r] + kd_ * targetVel_[r]) / D, cfm, -maxImpulse, maxImpulse, r);
    }
    if (!spherical_ && hasLimits_) {
      // A hard unilateral row only while the hinge is within 2 degrees of a limit.
      const btScalar margin = btScalar(0.035);
      const bool low = angle<lo_ + margin, high = angle> hi_ - margin;
      if (low || high) {
        btMultiBodySolverConstraint& row = newRow(rows, data);
        const btScalar relVel =
            fillMultiBodyConstraint(row, data, jacobianA(1), nullptr, zero, zero, zero, zero, 0, info, 0, 0, false, 1, false, 0, 0, 1);
        const btScalar gap = low ? (angle - lo_) : (hi_ - angle);                 // >= 0 inside the range
        const btScalar vBound = gap < 0 ? -gap * btScalar(0.2) / dt : -gap / dt;  // push back / allow closing the gap
        setSoftRow(row, relVel, low ? vBound : -vBound, 0, low ? btScalar(0) : -SIMD_INFINITY, low ? SIMD_INFINITY : btScalar(0), 1);
      }
    }
  }

 private:
  void setSoftRow(btMultiBodySolverConstraint& row, btScalar relVel, btScalar vTarget, btScalar cfm, btScalar lo, btScalar hi, int dof) {
    const btScalar A = row.m_jacDiagABInv != 0 ? btScalar(1) / row.m_jacDiagABInv : btScalar(0);
    const btScalar inv = btScalar(1) / (A + cfm);
    row.m_jacDiagABInv = inv;
    row.m_cfm = cfm * inv;
    row.m_rhs = (vTarget - relVel) * inv;
    row.m_rhsPenetration = 0;
    row.m_appliedImpulse = 0;
    row.m_lowerLimit = lo;
    row.m_upperLimit = hi;
    row.m_orgConstraint = this;
    row.m_orgDofIndex = dof;
  }
  int islandOf(int link) const {
    if (link < 0) return m_bodyA->getBaseCollider() ? m_bodyA->getBaseCollider()->getIslandTag() : -1;
    return m_bodyA->getLink(link).m_collider ? m_bodyA->getLink(link).m_collider->getIslandTag() : -1;
  }

  bool spherical_;
  bool hasLimits_ = false;
  btScalar kp_ = 0, kd_ = 0, maxTorque_ = 0, lo_ = 0, hi_ = 0;
  btQuaternion targetQuat_ = btQuaternion::getIdentity();
  btScalar targetAngle_ = 0;
  btVector3 targetVel_{0, 0, 0};
};

// StablePdRootServo: the residual root support, an implicit PD on the floating base (the pelvis)
// toward a target COM position/velocity and orientation/angular velocity, with the same soft-row
// formulation (six rows: world x, y, z linear at the COM, then angular). An explicit force would be
// unstable: the pelvis alone is light, its servos to the rest of the body are torque-limited.
class StablePdRootServo : public btMultiBodyConstraint {
 public:
  explicit StablePdRootServo(btMultiBody* body) : btMultiBodyConstraint(body, nullptr, -1, -1, 6, false, MULTIBODY_CONSTRAINT_FIXED) {
    m_maxAppliedImpulse = 0;
  }
  // maxForce and maxTorque bound the magnitudes: each world axis gets 1/sqrt(3) of them.
  void setGains(btScalar kpLin, btScalar kdLin, btScalar kpAng, btScalar kdAng, btScalar maxForce, btScalar maxTorque) {
    kp_[0] = kpLin;
    kd_[0] = kdLin;
    kp_[1] = kpAng;
    kd_[1] = kdAng;
    const btScalar perAxis = btScalar(1) / btSqrt(btScalar(3));
    max_[0] = maxForce * perAxis;
    max_[1] = maxTorque * perAxis;
  }
  void setTarget(const btVector3& com, const btVector3& vel, const btQuaternion& rot, const btVector3& omega) {
    com_ = com;
    vel_ = vel;
    rot_ = rot;
    omega_ = omega;
  }
  void setEnabled(bool on) { enabled_ = on; }
  // Force (N) and torque (N m) the servo applied over the last substep, from the end-of-step
  // velocities: F = D (v_t - v_{n+1}), clamped to the limits.
  void lastForceTorque(btVector3& force, btVector3& torque) const {
    const btVector3 v = m_bodyA->getBaseVel(), w = m_bodyA->getBaseOmega();
    for (int r = 0; r < 3; ++r) {
      force[r] = btMax(-max_[0], btMin(max_[0], D_[0] * (vt_[r] - v[r])));
      torque[r] = btMax(-max_[1], btMin(max_[1], D_[1] * (vt_[3 + r] - w[r])));
    }
    if (!enabled_) force = torque = btVector3(0, 0, 0);
  }

  void finalizeMultiDof() override {
    allocateJacobiansMultiDof();
    m_numDofsFinalized = m_jacSizeBoth;
    // Base dofs: 0-2 angular velocity (world), 3-5 COM velocity (world). Rows 0-2 linear, 3-5 angular.
    for (int r = 0; r < 6; ++r) {
      btScalar* j = jacobianA(r);
      for (int i = 0; i < m_jacSizeA; ++i) j[i] = 0;
      j[r < 3 ? 3 + r : r - 3] = 1;
    }
  }
  int getIslandIdA() const override { return m_bodyA->getBaseCollider() ? m_bodyA->getBaseCollider()->getIslandTag() : -1; }
  int getIslandIdB() const override { return getIslandIdA(); }
  void debugDraw(btIDebugDraw*) override {}

  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data, const btContactSolverInfo& info) override {
    if (!enabled_) return;
    if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
    const btScalar dt = info.m_timeStep;
    const btVector3 p = m_bodyA->getBasePos();
    const btQuaternion q = m_bodyA->getWorldToBaseRot().inverse();
    const btVector3 posErr = com_ - p;
    const btVector3 rotErr = quatLog(rot_ * q.inverse());
    const btVector3 zero(0, 0, 0);
    for (int k = 0; k < 2; ++k) {
      D_[k] = kp_[k] * dt + kd_[k];
      if (!(D_[k] > 0)) continue;
      const btScalar cfm = btScalar(1) / (D_[k] * dt), maxImpulse = max_[k] * dt;
      for (int a = 0; a < 3; ++a) {
        const int r = 3 * k + a;
        const btScalar err = k == 0 ? posErr[a] : rotErr[a];
        const btScalar vdes = k == 0 ? vel_[a] : omega_[a];
        vt_[r] = (kp_[k] * err + kd_[k] * vdes) / D_[k];
        btMultiBodySolverConstraint& row = newRow(rows, data);
        const btScalar relVel = fillMultiBodyConstraint(row, data, jacobianA(r), nullptr, zero, zero, zero, zero, 0, info, -maxImpulse, maxImpulse,
                                                        false, 1, false, 0, 0, 1);
        const btScalar A = row.m_jacDiagABInv != 0 ? btScalar(1) / row.m_jacDiagABInv : btScalar(0);
        const btScalar inv = btScalar(1) / (A + cfm);
        row.m_jacDiagABInv = inv;
        row.m_cfm = cfm * inv;
        row.m_rhs = (vt_[r] - relVel) * inv;
        row.m_rhsPenetration = 0;
        row.m_appliedImpulse = 0;
        row.m_lowerLimit = -maxImpulse;
        row.m_upperLimit = maxImpulse;
        row.m_orgConstraint = this;
        row.m_orgDofIndex = r;
      }
    }
  }

 private:
  bool enabled_ = true;
  btScalar kp_[2] = {0, 0}, kd_[2] = {0, 0}, max_[2] = {0, 0};
  mutable btScalar D_[2] = {0, 0};
  btScalar vt_[6] = {0, 0, 0, 0, 0, 0};
  btVector3 com_{0, 0, 0}, vel_{0, 0, 0}, omega_{0, 0, 0};
  btQuaternion rot_ = btQuaternion::getIdentity();
};

}  // namespace eemc::physics
