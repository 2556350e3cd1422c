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

// The arithmetic of the fast engine (`model.precision`). The reference ncp::Solver always
// computes in double, the C export (ncp/export.hpp) in float32 of its own. float32: the synapses
// and sums in 32-bit floats (twice the SIMD lanes), each step's change added to potentials kept in
// double (docs/performance.md gives the measured difference from the reference); float64: double
// throughout.
enum class Precision { float32, float64 };

struct SolverOptions {
  double dt = 0.01;  // seconds per solver step
  int unfolds = 10;  // solver steps per environment step, 1..kMaxUnfolds
  GapJunctionMode gap_junctions = GapJunctionMode::bidirectional;
  Precision precision = Precision::float32;
};

}  // namespace ncp
