#pragma once
// The settings of the fixed-step solver of model.md (`[model]` in a task file).

namespace ncp {

enum class GapJunctionMode {
  bidirectional,  // the paper: the junction's current flows into both neurons
  one_sided,      // the original code: only into the synapse's target
};

// The most solver steps per environment step (`model.unfolds`): more would make one episode
// run for hours (the paper's tasks use 6 to 10).
inline constexpr int kMaxUnfolds = 10000;

struct SolverOptions {
  double dt = 0.01;  // seconds per solver step
  int unfolds = 10;  // solver steps per environment step, 1..kMaxUnfolds
  GapJunctionMode gap_junctions = GapJunctionMode::bidirectional;
};

}  // namespace ncp
