// sample_checks.cc -- see mrlc/sample_checks.h.
#include "mrlc/sample_checks.h"

#include <cmath>

namespace mrlc {

const char* non_finite_error(const double* values, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(values[i])) return "a non-finite value (nan or inf)";
  return nullptr;
}

SampleChecks::SampleChecks(const PlantConfig& plant) {
  const Vec3 span = plant.joint_upper - plant.joint_lower;
  position_min_ = plant.joint_lower - span;
  position_max_ = plant.joint_upper + span;
}

const char* SampleChecks::measured_state(const Vec6& x_hat) const {
  if (const char* why = non_finite_error(x_hat.data(), kState)) return why;
  for (int i = 0; i < kJoints; ++i)
    if (x_hat[i] < position_min_[i] || x_hat[i] > position_max_[i])
      return "a joint position outside the workspace (the joint limits widened by their span)";
  return nullptr;
}

const char* SampleChecks::command(const Vec3& u, const Vec3& m) const {
  if (const char* why = non_finite_error(u.data(), kJoints)) return why;
  return non_finite_error(m.data(), kJoints);
}

const char* SampleChecks::force(const Vec3& f) const { return non_finite_error(f.data(), kJoints); }

const char* SampleChecks::profile(const FeedforwardProfile& m) const {
  for (const Vec3& row : m)
    if (const char* why = non_finite_error(row.data(), kJoints)) return why;
  return nullptr;
}

const char* SampleChecks::summary(const TrialSummary& s) const {
  for (const Vec3* v : {&s.w_inf, &s.e_inf, &s.w_true_inf})
    if (const char* why = non_finite_error(v->data(), kJoints)) return why;
  const double scalars[] = {s.f_max, s.p_bar};
  return non_finite_error(scalars, 2);
}

}  // namespace mrlc
