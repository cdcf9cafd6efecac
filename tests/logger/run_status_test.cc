// The logger's run status: the texts metadata.yaml and run.mcap's metadata have always held, one per kind.
#include "run_status.h"

#include <gtest/gtest.h>

namespace mrlc {
namespace {

using Kind = RunStatus::Kind;

TEST(RunStatus, EachKindHasItsText) {
  EXPECT_EQ(to_string(RunStatus{}), "running") << "before the run ends";
  EXPECT_EQ(to_string({Kind::kStoppedBeforePeers, 0, ""}), "stopped before every peer matched");
  EXPECT_EQ(to_string({Kind::kStoppedAtTrial, 3, ""}), "stopped at trial 3");
  EXPECT_EQ(to_string({Kind::kCompleted, 0, ""}), "completed");
  EXPECT_EQ(to_string({Kind::kCompletedWithGaps, 2, ""}), "completed with 2 trial(s) not recorded");
  EXPECT_EQ(to_string(RunStatus::failed("integrity error: x")), "failed: integrity error: x");
}

}  // namespace
}  // namespace mrlc
