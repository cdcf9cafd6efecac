// sample_checks.h -- what a value that arrives from another process must be before a role uses it.
//
// One check per kind of input, over the core's own types (no DDS): the roles call them at their input
// boundary, after the conversion from the IDL sample and before anything else sees the value. A value that
// fails is rejected (counted, never used) with the reason returned here.
//
// The bounds are what the configuration implies, no more: every value finite; a measured joint position
// within the joint limits widened by their span on each side (the end stops are stiff springs: the arm
// never gets that far, and the encoders cannot read beyond it). Commands and the learned feedforward are
// only required to be finite: a command beyond the drive's effort limit is physical (the drive saturates,
// plant.effort_limit), and a diverging learning law makes them large legitimately, which the in-process
// run shows too.
#pragma once

#include <cstddef>

#include "mrlc/config.h"
#include "mrlc/learning.h"
#include "mrlc/trial_record.h"
#include "mrlc/types.h"

namespace mrlc {

/// The reason the first of `n` values is not finite ("a non-finite value (nan or inf)"), or nullptr.
const char* non_finite_error(const double* values, std::size_t n);

class SampleChecks {
 public:
  explicit SampleChecks(const PlantConfig& plant);

  /// A measured state x_hat = [theta_hat; theta_dot_hat] (joint_state, a trace's measured rows).
  const char* measured_state(const Vec6& x_hat) const;
  /// A servo command u and the feedforward m it carries (servo_command).
  const char* command(const Vec3& u, const Vec3& m) const;
  /// A force (force_trace's f_hat, a trace's true f).
  const char* force(const Vec3& f) const;
  /// A learned feedforward profile m_k(0..N-1) (feedforward).
  const char* profile(const FeedforwardProfile& m) const;
  /// A trial's summary (trial_summary): every figure finite.
  const char* summary(const TrialSummary& s) const;

  const Vec3& position_min() const { return position_min_; }
  const Vec3& position_max() const { return position_max_; }

 private:
  Vec3 position_min_, position_max_;
};

}  // namespace mrlc
