#pragma once
// The fast simulation engine: the solver of model.md compiled into flat arrays and run by
// SIMD kernels chosen at run time (AVX-512, AVX2 or portable scalar code).
//
// Two precisions (SolverOptions::precision, chosen when the circuit is compiled): float32 (the
// default: twice the lanes per vector) and float64. Within one precision every lane of every
// kernel performs the same IEEE operations in the same order (same exp polynomial, same FMAs,
// same summation order), so results are bit-identical whichever kernel set ran them, whichever
// lane a rollout sat in and whether it ran batched or alone. Both agree with the reference
// ncp::Solver within 1e-3 mV (docs/performance.md gives the measured differences).
#include <cstddef>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ncp/circuit.hpp"
#include "ncp/interface.hpp"
#include "ncp/model.hpp"
#include "ncp/solver.hpp"

namespace ncp {

enum class Isa { scalar, avx2, avx512 };
std::string_view to_string(Isa isa);
Isa parse_isa(std::string_view text);  // "scalar", "avx2", "avx512"; throws ncp::Error
// Every kernel set this CPU can run, narrowest first (scalar is always there).
std::vector<Isa> supported_isas();
// The widest kernel set this CPU can run.
Isa best_isa();
// Lanes of one SIMD block of that kernel set: for float64 8 on AVX-512, 4 on AVX2, for
// float32 16 and 8; 1 on the scalar kernels.
int block_lanes(Isa isa, Precision precision);
std::string_view to_string(Precision precision);   // "float32", "float64"
Precision parse_precision(std::string_view text);  // throws ncp::Error

// Largest |relative error| of the engine's 2^t against exp2l over the range the kernels of
// that precision evaluate ([-60, 60] for float64, [-30, 30] for float32), measured on a dense
// grid (for docs and tests).
double measure_exp_error(Precision precision, int samples = 1'000'000);

class CompiledCircuit;
namespace engine {
struct CompiledData;  // src/engine/program.hpp
const CompiledData& compiled_data(const CompiledCircuit& circuit);
struct Buffers;  // src/engine/buffers.hpp: a simulator's aligned state and scratch
struct FreeBuffers {
  void operator()(Buffers* buffers) const;
};
}  // namespace engine

// A circuit compiled for the engine. Immutable and cheap to copy (shared internals), so one
// instance serves any number of simulators on any number of threads.
class CompiledCircuit {
 public:
  explicit CompiledCircuit(const Model& model);
  // Compiles Model(circuit, clamped, options).
  CompiledCircuit(const Circuit& circuit, std::vector<int> clamped, SolverOptions options = {});

  int size() const;
  const std::vector<int>& clamped() const;
  const SolverOptions& options() const;
  // What keeps `other` out of the lanes of a per-lane batch of this circuit (LaneCircuits):
  // e.g. "chemical synapses" when they differ in number, sources or kinds; empty when nothing.
  std::string structure_difference(const CompiledCircuit& other) const;

 private:
  friend const engine::CompiledData& engine::compiled_data(const CompiledCircuit& circuit);
  std::shared_ptr<const engine::CompiledData> data_;
};

// Whether the lanes of a batch share their circuit's numbers or each may run another circuit
// of the same structure (BatchSolver::set_circuit).
enum class LaneCircuits { shared, per_lane };

// Many rollouts stepped together, one rollout per SIMD lane, each with its own potentials and
// inputs. With LaneCircuits::shared the lanes share one circuit's parameters; with per_lane
// (float32 circuits only) each lane runs its own circuit of one structure: the same neurons,
// synapses and gap junctions with their kinds, clamped and held neurons and solver options,
// other weights, sigmas and neuron parameters (the agents of an ensemble, the candidates of a
// population). Either way a lane's results are bit-identical to its circuit run alone.
// Lanes [0, active) are advanced; callers keep the running lanes packed at the front
// (move_lane) so finished ones cost nothing.
class BatchSolver {
 public:
  BatchSolver(CompiledCircuit circuit, int lanes, Isa isa = best_isa(),
              LaneCircuits lane_circuits = LaneCircuits::shared);

  int lanes() const { return lanes_; }
  Isa isa() const { return isa_; }
  const CompiledCircuit& circuit() const { return circuit_; }

  // Every neuron to -70 mV (held neurons to their value), as ncp::Solver::reset.
  void reset(int lane);
  // The potentials of the clamped neurons, in the order of CompiledCircuit::clamped().
  void set_inputs(int lane, std::span<const double> clamp_values) {
    if (clamp_values.size() != clamped_->size()) [[unlikely]]
      throw_input_count(clamp_values.size());
    for (std::size_t c = 0; c < clamp_values.size(); ++c)
      state_[index(lane, (*clamped_)[c])] = clamp_values[c];
  }
  // One environment step (all unfolds) of lanes [0, active).
  void advance(int active);
  // Copies lane `from`'s state (and with per-lane circuits its circuit) into lane `to`.
  void move_lane(int from, int to);
  // Lane `lane` runs `circuit` from now on (per-lane batches only; its potentials are kept, so
  // reset() it for a new rollout). Throws ncp::Error when the structure differs from the
  // batch's circuit's, naming what differs.
  void set_circuit(int lane, const CompiledCircuit& circuit);
  LaneCircuits lane_circuits() const { return lane_circuits_; }

  double potential(int lane, int neuron) const { return state_[index(lane, neuron)]; }
  void potentials(int lane, std::span<double> out) const;

 private:
  std::size_t index(int lane, int neuron) const {
    return (static_cast<std::size_t>(lane >> shift_) * static_cast<std::size_t>(neurons_) +
            static_cast<std::size_t>(neuron)) *
               static_cast<std::size_t>(1 << shift_) +
           static_cast<std::size_t>(lane & ((1 << shift_) - 1));
  }

  void advance_blocks(int blocks);
  [[noreturn]] void throw_input_count(std::size_t values) const;

  CompiledCircuit circuit_;
  const std::vector<int>* clamped_;  // circuit_'s (its shared internals: stable)
  Isa isa_;
  LaneCircuits lane_circuits_;
  int lanes_, neurons_, shift_;  // block width = 1 << shift_
  std::unique_ptr<engine::Buffers, engine::FreeBuffers> buffers_;
  double* state_;  // buffers_->state's data
};

// One rollout, for a real-time controller: nothing is allocated after construction and every
// step does the same fixed work (no data-dependent branches, no iteration to convergence).
class RealtimeSolver {
 public:
  explicit RealtimeSolver(CompiledCircuit circuit, Isa isa = best_isa());

  void reset();
  // One environment step: clamp the inputs, run the unfolds. Allocation-free.
  void advance(std::span<const double> clamp_values);
  std::span<const double> potentials() const { return {potentials_, size_}; }
  Isa isa() const { return isa_; }
  const CompiledCircuit& circuit() const { return circuit_; }
  // Whether the AVX-512 register-resident kernel runs (float64, circuits of <= 16 neurons with
  // <= 8 integrated ones); otherwise a one-lane kernel of the same arithmetic.
  bool uses_register_kernel() const { return register_kernel_; }

 private:
  CompiledCircuit circuit_;
  Isa isa_;
  bool register_kernel_;
  std::size_t size_;
  std::unique_ptr<engine::Buffers, engine::FreeBuffers> buffers_;
  double* potentials_;  // buffers_->state's data
};

// Sensory mapping -> RealtimeSolver -> motor mapping: the fast twin of ncp::Policy.
class RealtimePolicy {
 public:
  // `warmup_step` as for ncp::Policy: the first step() after reset() runs a discarded step first.
  RealtimePolicy(CompiledCircuit circuit, Interface interface, Isa isa = best_isa(),
                 bool warmup_step = false);

  void reset() {
    solver_.reset();
    warmup_pending_ = warmup_step_;
  }
  // One environment step (model.md): encode, run the unfolds, decode. Allocation-free.
  void step(std::span<const double> observation, std::span<double> action);
  std::span<const double> potentials() const { return solver_.potentials(); }
  const Interface& interface() const { return interface_; }
  bool warmup_step() const { return warmup_step_; }

 private:
  Interface interface_;
  RealtimeSolver solver_;
  std::vector<double> clamp_values_;
  bool warmup_step_;
  bool warmup_pending_;
};

}  // namespace ncp
