// The one conversion point between IDL samples (idl/mrlc.idl) and the core library's Eigen types.
//
// Every sample carries robot_id, trial and step; `stamp` fills them, `belongs` checks them.
#pragma once

#include <mrlc_idl/mrlc.h>

#include <algorithm>
#include <cstdint>

#include "mrlc/learning.h"
#include "mrlc/trial_record.h"
#include "mrlc/types.h"

namespace mrlc::dds {

template <class Sample>
void stamp(Sample& sample, std::uint32_t robot_id, std::uint32_t trial, std::uint32_t step) {
  sample.robot_id(robot_id);
  sample.trial(trial);
  sample.step(step);
}

template <class Array>
Vec3 to_vec3(const Array& a) {
  return Vec3(a[0], a[1], a[2]);
}
template <class Array>
void from_vec3(const Vec3& v, Array& a) {
  for (int i = 0; i < kJoints; ++i) a[static_cast<std::size_t>(i)] = v[i];
}

inline Vec6 to_state(const msg::JointState& s) { return stack(to_vec3(s.position()), to_vec3(s.velocity())); }
inline void from_state(const Vec6& x, msg::JointState& s) {
  from_vec3(position(x), s.position());
  from_vec3(velocity(x), s.velocity());
}

inline Vec6 to_state(const msg::PlantState& s) {
  Vec6 x;
  for (int i = 0; i < kState; ++i) x[i] = s.x()[static_cast<std::size_t>(i)];
  return x;
}
inline void from_state(const Vec6& x, const Vec3& f, double time_s, msg::PlantState& s) {
  for (int i = 0; i < kState; ++i) s.x()[static_cast<std::size_t>(i)] = x[i];
  from_vec3(f, s.f());
  s.sim_time(time_s);
}

/// Steps in a profile sample (its m holds 3 doubles a step; a length that is no multiple of 3 gives -1).
inline int profile_steps(const msg::FeedforwardProfile& s) {
  return s.m().size() % kJoints == 0 ? static_cast<int>(s.m().size() / kJoints) : -1;
}
inline void to_profile(const msg::FeedforwardProfile& s, FeedforwardProfile& m) {
  m.resize(s.m().size() / kJoints);
  for (std::size_t j = 0; j < m.size(); ++j)
    m[j] = Vec3(s.m()[kJoints * j], s.m()[kJoints * j + 1], s.m()[kJoints * j + 2]);
}
inline void from_profile(const FeedforwardProfile& m, msg::FeedforwardProfile& s) {
  s.m().resize(kJoints * m.size());
  for (std::size_t j = 0; j < m.size(); ++j)
    for (int i = 0; i < kJoints; ++i) s.m()[kJoints * j + static_cast<std::size_t>(i)] = m[j][i];
}

inline void from_summary(const TrialSummary& t, msg::TrialSummary& s) {
  from_vec3(t.w_inf, s.w_inf());
  from_vec3(t.e_inf, s.e_inf());
  from_vec3(t.w_true_inf, s.w_true_inf());
  s.f_max(t.f_max);
  s.contact_first_step(t.contact_first_step);
  s.contact_last_step(t.contact_last_step);
  s.p_bar(t.p_bar);
}
inline TrialSummary to_summary(const msg::TrialSummary& s) {
  TrialSummary t;
  t.trial = static_cast<int>(s.trial());
  t.w_inf = to_vec3(s.w_inf());
  t.e_inf = to_vec3(s.e_inf());
  t.w_true_inf = to_vec3(s.w_true_inf());
  t.f_max = s.f_max();
  t.contact_first_step = s.contact_first_step();
  t.contact_last_step = s.contact_last_step();
  t.p_bar = s.p_bar();
  return t;
}

}  // namespace mrlc::dds
