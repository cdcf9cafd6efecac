#include "mrlc/kernels/servo_kernel.h"

#include <stdexcept>
#include <string>

#include "mrlc/reference_trajectory.h"

namespace mrlc {

ServoKernel::ServoKernel(const Config& config) : law_(config.servo) {
  const ReferenceTrajectory trajectory(config.task);
  desired_.resize(static_cast<std::size_t>(config.task.steps) + 1);
  for (std::size_t j = 0; j < desired_.size(); ++j) desired_[j] = trajectory.at_step(static_cast<int>(j)).state();
  profile_.assign(static_cast<std::size_t>(config.task.steps), Vec3::Zero());
}

void ServoKernel::take_profile(int trial, FeedforwardProfile& profile) {
  if (static_cast<int>(profile.size()) != steps())
    throw std::invalid_argument("ServoKernel: a profile of " + std::to_string(profile.size()) +
                                " steps for a task of " + std::to_string(steps()));
  profile_.swap(profile);
  profile_trial_ = trial;
}

void ServoKernel::set_profile(int trial, const FeedforwardProfile& profile) {
  FeedforwardProfile copy = profile;
  take_profile(trial, copy);
}

ServoOutput ServoKernel::command(int step, const Vec6& measured) const {
  if (step < 0 || step >= steps()) throw std::out_of_range("ServoKernel::command: step " + std::to_string(step));
  const auto j = static_cast<std::size_t>(step);
  return {law_.command(desired_[j], measured, profile_[j]), profile_[j]};
}

}  // namespace mrlc
