#pragma once
// PhysicsSettings: the physics character's settings (docs/physics.md): control rate and substeps,
// solver iterations, ground friction, mass and gains, the residual root support, the leg support, the
// servos' velocity targets and the balance feedback on the hips; and the ranges they must be in.
#include <cmath>

#include <eemc/core/result.hpp>

namespace eemc::physics {

struct PhysicsSettings {
  double controlHz = 30.0;
  int substeps = 20;  // 20 x 1/600 s per control step
  int solverIterations = 10;
  double groundFriction = 0.9;
  // Mass of the character; <= 0: 45 kg x (L / 0.8314)^3 (same density as the original's humanoid).
  double totalMass = 0.0;
  // Multiplies every Kp, Kd and torque limit after the automatic (M / 45) (L / 0.8314)^2 scaling.
  double gainScale = 1.0;
  // Residual root support: an implicit PD on the pelvis toward the target root (StablePdRootServo),
  // force = M (w^2 (p* - p) + 2 z w (v* - v)), torque = M L^2 (wa^2 log(q* q^-1) + 2 za wa (w* - w)),
  // both evaluated at the end of the substep.
  bool residualRoot = true;
  double rootLinearOmega = 4.0, rootLinearZeta = 1.0;     // rad/s
  double rootAngularOmega = 12.0, rootAngularZeta = 1.0;  // rad/s
  double rootMaxForceBodyWeights = 2.0;                   // force limit, in body weights (M g)
  double rootMaxTorqueBodyWeights = 2.0;                  // torque limit, in M g L
  double hingeMarginDeg = 10.0;                           // hinge limits: the reference range widened by this, and at least [0, 150] deg of flexion
  // The residual's horizontal target follows the planted feet: the reference root shifted by how far
  // the simulated planted ankles are from the target's, that shift low-passed at this rate (1/s).
  // A root towed along the reference path drags feet that cannot keep up; 0 tows it.
  double rootFollowsFeetRate = 20.0;
  // Weight support through the legs: every joint carries its limb against gravity, and a foot that
  // touches the ground while the target plants it pushes up with its share of the body's weight plus a
  // vertical PD on the pelvis, G = M (g + w^2 (y* - y) + 2 z w (v* - v)), as the leg's joint torques
  // (p_joint - contact) x G (the Jacobian transpose). The residual root servo makes up the rest.
  bool legSupport = true;
  double legSupportOmega = 10.0, legSupportZeta = 1.0;  // rad/s
  // The joint servos track the target's velocity too (the change from the previous control step's
  // target), not only its pose: a servo aiming at a pose with zero velocity lags a moving target.
  bool targetVelocity = true;
  // Balance feedback on the hips (after SIMBICON): a stance hip (its foot planted by the target and on
  // the ground) servos the pelvis toward the target's world orientation against the thigh, with this
  // weight in [0, 1] (0: the hip's own target) ...
  double stanceHipPelvisWeight = 1.0;
  // ... with its gains and torque limit multiplied by this (it carries the trunk, not only its limb) ...
  double stanceHipGainScale = 3.0;
  // ... a swing thigh keeps the target's world orientation with this weight in [0, 1] (0: it follows
  // the pelvis's tilt) ...
  double swingThighWorldWeight = 1.0;
  // ... and is turned (at most 0.6 rad) to step toward c_d (d - d*) + c_v (v - v*): d the pelvis's
  // horizontal offset from the stance ankle, v its velocity, starred the target's. rad/m, rad/(m/s).
  double footPlacementPosition = 0.3, footPlacementVelocity = 0.1;
};

// Whether the settings are in range; the error names the settings out of it.
inline Status validatePhysicsSettings(const PhysicsSettings& settings) {
  if (!(settings.controlHz > 0) || settings.substeps < 1 || settings.solverIterations < 1 || !(settings.groundFriction >= 0) ||
      !(settings.gainScale > 0) || !std::isfinite(settings.totalMass) ||
      !(settings.rootFollowsFeetRate >= 0 && std::isfinite(settings.rootFollowsFeetRate)) ||
      !(settings.legSupportOmega >= 0 && std::isfinite(settings.legSupportOmega)) ||
      !(settings.legSupportZeta >= 0 && std::isfinite(settings.legSupportZeta)))
    return makeError(ErrorCode::kInvalidArgument,
                     "physics: settings out of range (controlHz > 0, substeps >= 1, friction >= 0, gainScale > 0, "
                     "rootFollowsFeetRate, legSupportOmega and legSupportZeta finite and >= 0)");
  if (!(settings.stanceHipPelvisWeight >= 0 && settings.stanceHipPelvisWeight <= 1) ||
      !(settings.swingThighWorldWeight >= 0 && settings.swingThighWorldWeight <= 1))
    return makeError(ErrorCode::kInvalidArgument, "physics: stanceHipPelvisWeight and swingThighWorldWeight must be in [0, 1]");
  if (!(settings.stanceHipGainScale > 0 && std::isfinite(settings.stanceHipGainScale)))
    return makeError(ErrorCode::kInvalidArgument, "physics: stanceHipGainScale must be finite and > 0");
  if (!(settings.footPlacementPosition >= 0 && std::isfinite(settings.footPlacementPosition)) ||
      !(settings.footPlacementVelocity >= 0 && std::isfinite(settings.footPlacementVelocity)))
    return makeError(ErrorCode::kInvalidArgument, "physics: footPlacementPosition and footPlacementVelocity must be finite and >= 0");
  return {};
}

}  // namespace eemc::physics
