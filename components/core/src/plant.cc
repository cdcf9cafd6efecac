#include "mrlc/plant.h"

namespace mrlc {

Plant::Plant(const PlantConfig& plant, const SurfaceConfig& surface, double dt)
    : model_(plant), contact_(surface), dt_(dt), substeps_(plant.substeps) {}

void Plant::reset(const Vec6& x0, double surface_height) {
  x_ = x0;
  surface_height_ = surface_height;
}

void Plant::step(const Vec3& command, const Vec3& fluctuation) {
  x_ = advance(x_, command + fluctuation, surface_height_);
}

Vec6 Plant::derivative(const Vec6& x, const Vec3& effort, double surface_height) const {
  const Vec3 theta = position(x), theta_dot = velocity(x);
  const Vec3 f = contact_.force(theta, theta_dot, surface_height);
  return stack(theta_dot, model_.acceleration(theta, theta_dot, effort, f));
}

Vec6 Plant::advance(const Vec6& x, const Vec3& command, double surface_height) const {
  const Vec3 effort = model_.effort(command);  // held over Delta
  const double h = dt_ / substeps_;
  Vec6 state = x;
  for (int i = 0; i < substeps_; ++i) {
    const Vec6 k1 = derivative(state, effort, surface_height);
    const Vec6 k2 = derivative(state + 0.5 * h * k1, effort, surface_height);
    const Vec6 k3 = derivative(state + 0.5 * h * k2, effort, surface_height);
    const Vec6 k4 = derivative(state + h * k3, effort, surface_height);
    state += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return state;
}

double Plant::energy(const Vec6& x, double surface_height) const {
  const Vec3 theta = position(x);
  return model_.kinetic_energy(theta, velocity(x)) + model_.potential_energy(theta) +
         contact_.potential_energy(theta, surface_height);
}

}  // namespace mrlc
