// mrlc_learner: the learning law between trials, and the trial supervisor.
// The role's ports, state and behaviour: learner_node.h (and README.md); here, its lifecycle.
#include <spdlog/spdlog.h>

#include "learner_node.h"

int main(int argc, char** argv) {
  const auto options = mrlc::component::parse_command_line(
      argc, argv, "learner", "MRLC learner: the learning law (11)/(51)-(52) between trials, and the trial supervisor.");
  const mrlc::LoadedConfig loaded = mrlc::component::load_configuration(options);
  return mrlc::dds::run_role(options, [&](mrlc::dds::Node& node) {
    mrlc::LearnerNode learner(loaded.config, node);
    return learner.run();
  });
}
