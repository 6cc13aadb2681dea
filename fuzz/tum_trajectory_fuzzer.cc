// A TUM trajectory (groundtruth.txt, trajectory.txt), evaluated against itself when it reads.
#include <sstream>

#include "cubemap_slam/eval/trajectory_evaluation.h"
#include "cubemap_slam/io/tum_trajectory.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  cubemap_fuzz::expect_parse_or_reject([&] {
    std::istringstream in(cubemap_fuzz::as_text(data, size));
    const cubemap_slam::Trajectory t = cubemap_slam::parse_tum_trajectory(in, "fuzz");
    (void)cubemap_slam::evaluate_trajectory(t, t);
  });
  return 0;
}
