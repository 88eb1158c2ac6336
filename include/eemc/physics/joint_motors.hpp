#pragma once
// JointMotors: the physics character's servos (docs/physics.md, Stable PD). A stable PD motor
// (stable_pd.hpp) on every spherical and revolute joint with the body model's gains and torque limit,
// each hinge limited to its fitted range; and the residual root support (PhysicsSettings::residualRoot),
// a stable PD force and torque on the pelvis with gains in units of the body. The motors are
// constraints of the world they are added to, solved together with the contacts.
#include <array>
#include <cstddef>
#include <memory>
#include <vector>

#include <eemc/core/math.hpp>
#include <eemc/physics/body_model.hpp>
#include <eemc/physics/physics_math.hpp>
#include <eemc/physics/physics_settings.hpp>
#include <eemc/physics/physics_world.hpp>
#include <eemc/physics/stable_pd.hpp>

namespace eemc::physics {

class JointMotors {
 public:
  // Adds the motors to `world`, which must outlive them.
  JointMotors(PhysicsWorld& world, const PhysicsSettings& settings) : world_(&world) {
    addJointMotors();
    if (settings.residualRoot) addRootServo(settings);
  }
  JointMotors(const JointMotors&) = delete;
  JointMotors& operator=(const JointMotors&) = delete;
  ~JointMotors() {
    if (rootServo_) world_->world()->removeMultiBodyConstraint(rootServo_.get());
    for (auto* c : motors_) {
      world_->world()->removeMultiBodyConstraint(c);
      delete c;
    }
  }

  // Link l's motor; nullptr for the pelvis and the fixed wrists.
  StablePdJointMotor* motor(std::size_t l) const { return motorOfLink_[l]; }
  // The residual root servo; nullptr when PhysicsSettings::residualRoot is off.
  StablePdRootServo* rootServo() const { return rootServo_.get(); }

  // Aims every joint motor at `t`: its pose, and when `moving` the velocity of getting there from
  // `previous` in dt seconds (else none).
  void setTargets(const LinkTargets& t, const LinkTargets& previous, bool moving, double dt) {
    for (std::size_t l = 1; l < kLinkCount; ++l) {
      StablePdJointMotor* m = motorOfLink_[l];
      if (!m) continue;
      if (world_->model().links[l].kind == JointKind::kSpherical) {
        m->setTarget(t.jointQuat[l]);
        const Vec3 w =
            moving ? detail::logQuat(glm::conjugate(detail::fromBt(previous.jointQuat[l])) * detail::fromBt(t.jointQuat[l])) / dt : Vec3(0.0);
        m->setTargetVelocity(detail::toBt(w));
      } else {
        m->setTarget(btScalar(t.hingeAngle[l]));
        m->setTargetVelocity(btVector3(btScalar(moving ? (t.hingeAngle[l] - previous.hingeAngle[l]) / dt : 0.0), 0, 0));
      }
    }
  }

 private:
  void addJointMotors() {
    motorOfLink_.fill(nullptr);
    for (std::size_t l = 1; l < kLinkCount; ++l) {
      const LinkModel& m = world_->model().links[l];
      if (m.kind != JointKind::kSpherical && m.kind != JointKind::kRevolute) continue;
      auto* motor = new StablePdJointMotor(world_->body(), static_cast<int>(l) - 1, m.kind == JointKind::kSpherical);
      motor->setGains(btScalar(m.kp), btScalar(m.kd), btScalar(m.maxTorque));
      world_->world()->addMultiBodyConstraint(motor);
      motor->finalizeMultiDof();
      motors_.push_back(motor);
      motorOfLink_[l] = motor;
      if (m.kind == JointKind::kRevolute) motor->setLimits(btScalar(m.hingeLo), btScalar(m.hingeHi));
    }
  }

  // Gains in units of the body: force = M (w^2 e + 2 z w de), torque = M L^2 (wa^2 e + 2 za wa de);
  // limits in body weights.
  void addRootServo(const PhysicsSettings& settings) {
    const BodyModel& body = world_->model();
    const double L = body.bodyScale;
    const double M = body.totalMass, I = body.totalMass * L * L;
    const double w = settings.rootLinearOmega, z = settings.rootLinearZeta, wa = settings.rootAngularOmega, za = settings.rootAngularZeta;
    rootServo_ = std::make_unique<StablePdRootServo>(world_->body());
    rootServo_->setGains(btScalar(M * w * w), btScalar(2 * z * w * M), btScalar(I * wa * wa), btScalar(2 * za * wa * I),
                         btScalar(settings.rootMaxForceBodyWeights * M * kGravity), btScalar(settings.rootMaxTorqueBodyWeights * M * kGravity * L));
    rootServo_->finalizeMultiDof();
    world_->world()->addMultiBodyConstraint(rootServo_.get());
  }

  PhysicsWorld* world_;
  std::vector<StablePdJointMotor*> motors_;
  std::array<StablePdJointMotor*, kLinkCount> motorOfLink_{};
  std::unique_ptr<StablePdRootServo> rootServo_;
};

}  // namespace eemc::physics
