// The continuous plant: SCARA dynamics and surface contact, integrated between control steps.
//
// The command u(j) is held over the control period Delta (zero-order hold, as a DAC does) and the state is
// integrated with classical fourth-order Runge-Kutta over `substeps` equal steps of Delta / substeps. The
// dynamics fluctuation d_k(j) of (1)/(A5) enters like the command (through nu), held likewise.
#pragma once

#include "mrlc/config.h"
#include "mrlc/contact.h"
#include "mrlc/physics_engine.h"
#include "mrlc/scara.h"
#include "mrlc/types.h"

namespace mrlc {

/// The analytic engine (plant.engine: analytic), and the model the learner's analysis linearises.
class Plant final : public PhysicsEngine {
 public:
  Plant(const PlantConfig& plant, const SurfaceConfig& surface, double dt);

  /// Starts a trial: state x^0 + sigma_k (7), surface at the given height [m].
  void reset(const Vec6& x0, double surface_height) override;
  /// Advances one control period under the held command u(j) plus fluctuation d_k(j).
  void step(const Vec3& command, const Vec3& fluctuation) override;

  const Vec6& state() const override { return x_; }
  double surface_height() const { return surface_height_; }
  /// True contact force on the robot at the current state [N].
  Vec3 contact_force() const override { return contact_.force(position(x_), velocity(x_), surface_height_); }
  const char* name() const override { return "analytic"; }
  std::unique_ptr<PhysicsEngine> clone() const override { return std::make_unique<Plant>(*this); }

  /// The one-period map x(j+1) = F(x(j), u(j) + d(j)) for a surface height: pure, for linearisation.
  Vec6 advance(const Vec6& x, const Vec3& command, double surface_height) const;
  /// x_dot of the continuous plant for a given drive effort.
  Vec6 derivative(const Vec6& x, const Vec3& effort, double surface_height) const;
  /// Kinetic + gravity + end-stop + surface energy [J] (conserved without input, friction and damping).
  double energy(const Vec6& x, double surface_height) const;

  const ScaraModel& model() const { return model_; }
  const ContactSurface& surface() const { return contact_; }
  double dt() const { return dt_; }

 private:
  ScaraModel model_;
  ContactSurface contact_;
  double dt_;
  int substeps_;
  Vec6 x_ = Vec6::Zero();
  double surface_height_ = 0.0;
};

}  // namespace mrlc
