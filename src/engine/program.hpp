#pragma once
// Internal: a circuit compiled into flat arrays, and the per-ISA kernels that run it.
//
// The kernel translation units are compiled with ISA flags (-mavx2, -mavx512f, ...). To keep
// such instructions out of code that runs before the CPU check, they see only the plain
// pointer views below (no std:: templates are instantiated there).
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ncp/solver.hpp"

namespace ncp::engine {

// The batched kernels' view: integrated neurons in order, each with its incoming chemical
// synapses (CSR) and gap junctions. A neuron's chemical synapses [chem_begin[j], chem_vary[j])
// come from neurons that keep their potential through an environment step (clamped sensory
// neurons, held ones): their denominators are computed once per environment step, not once
// per unfold. Within each of the two groups excitatory synapses come first. Synapse k into neuron j
// has the conductance g = w[k] / (1 + 2^((a[k] v_src + b[k]) / 16)), a = -16 sigma log2(e),
// b = 16 sigma mu log2(e) (the factor 16 serves the table exp, kernel_impl.hpp), and
// we[k] = w[k] E[k] (E the reversal potential; 0 for excitatory synapses).
struct Program {
  int neurons = 0;
  int integrated_count = 0;
  int unfolds = 0;
  const int* integrated = nullptr;  // neuron index of each integrated slot
  const double* cm_dt = nullptr;    // C_m / dt
  const double* leak = nullptr;     // G_leak V_leak
  const double* den0 = nullptr;     // C_m / dt + G_leak + sum of gap-junction weights
  const int* chem_begin = nullptr;  // integrated_count + 1 offsets
  const int* chem_vary = nullptr;   // integrated_count offsets: first synapse of a varying source
  const int* chem_src = nullptr;
  const double* chem_a = nullptr;
  const double* chem_b = nullptr;
  const double* chem_w = nullptr;
  const double* chem_we = nullptr;
  const int* gap_begin = nullptr;  // integrated_count + 1 offsets
  const int* gap_other = nullptr;
  const double* gap_w = nullptr;
};

// The float32 kernels' view (kernel_f32.hpp): the Program's structure with its numbers in
// float (a, b, w, we as there), and per integrated neuron lin = G_leak + sum of its gap-junction
// weights, the part of den0 that multiplies v in the change of potential.
struct ProgramF32 {
  int neurons = 0;
  int integrated_count = 0;
  int unfolds = 0;
  const int* integrated = nullptr;
  const float* leak = nullptr;
  const float* den0 = nullptr;
  const float* lin = nullptr;
  const int* chem_begin = nullptr;
  const int* chem_vary = nullptr;
  const int* chem_src = nullptr;
  const float* chem_a = nullptr;
  const float* chem_b = nullptr;
  const float* chem_w = nullptr;
  const float* chem_we = nullptr;
  const unsigned char* chem_excitatory = nullptr;  // 1: an excitatory synapse (by kind)
  const int* gap_begin = nullptr;
  const int* gap_other = nullptr;
  const float* gap_w = nullptr;
};

// The numbers of a float32 circuit, one array each (ProgramF32's names).
enum FieldF32 {
  kFieldLeak,
  kFieldDen0,
  kFieldLin,
  kFieldA,
  kFieldB,
  kFieldW,
  kFieldWe,
  kFieldGapW
};
inline constexpr int kFieldsF32 = 8;

// A batch whose lanes run different circuits of one structure keeps every number per lane:
// per block of L lanes, each field's entries one after the other, each entry L floats (lane
// fastest); `offset` in floats from the block's start, `stride` floats per block.
struct LaneLayoutF32 {
  long offset[kFieldsF32];
  long stride;
};
inline LaneLayoutF32 lane_layout_f32(const ProgramF32& p, int lanes) {
  const long m = p.integrated_count, chemical = p.chem_begin[m], gaps = p.gap_begin[m];
  const long count[kFieldsF32] = {m, m, m, chemical, chemical, chemical, chemical, gaps};
  LaneLayoutF32 layout{};
  long at = 0;
  for (int f = 0; f < kFieldsF32; ++f) {
    layout.offset[f] = at;
    at += count[f] * lanes;
  }
  layout.stride = at;
  return layout;
}

// The AVX-512 single-rollout kernels' view: one vector lane per integrated neuron (at most 8
// for float64, 16 for float32), the potentials of at most 16 (float64) or 32 (float32) neurons
// held in two registers. Slot s of lane j is the s-th incoming synapse of integrated neuron j
// (padding: weight 0 and a denominator of exactly 1, which leaves the sums unchanged), so each
// lane performs exactly the operations of the batched kernel for that neuron.
inline constexpr int kRegisterLanes = 8;
inline constexpr int kRegisterNeurons = 16;
inline constexpr int kRegisterLanesF32 = 16;
inline constexpr int kRegisterNeuronsF32 = 32;
template <class T, class Index>
struct BasicRegisterProgram {
  int unfolds = 0;
  int fixed_slots = 0;  // slots [0, fixed_slots): synapses from constant sources
  int chem_slots = 0;   // all slots, fixed ones included
  int gap_slots = 0;
  const Index* self_index = nullptr;  // [lanes]: potential index of each lane's neuron
  const T* self_weight = nullptr;     // [lanes]: C_m/D (float64) or lin (float32)
  const T* leak = nullptr;            // [lanes]
  const T* den0 = nullptr;            // [lanes]
  const Index* chem_index = nullptr;  // [chem_slots][lanes]: source potential index
  const T* chem_a = nullptr;          // [chem_slots][lanes]
  const T* chem_b = nullptr;
  const T* chem_w = nullptr;
  const T* chem_we = nullptr;
  const Index* gap_index = nullptr;   // [gap_slots][lanes]
  const T* gap_w = nullptr;           // [gap_slots][lanes]
  const Index* back_index = nullptr;  // [neurons]: lane whose result neuron p takes
  std::uint32_t back_mask = 0;        // bit p: neuron p is integrated
  std::uint32_t lane_mask = 0;        // bit j: lane j holds an integrated neuron
};
using RegisterProgram = BasicRegisterProgram<double, std::int64_t>;
using RegisterProgramF32 = BasicRegisterProgram<float, std::int32_t>;

template <class T, class Index>
struct RegisterTables {
  bool fits = false;
  std::vector<Index> self, chem_index, gap_index, back;
  std::vector<T> self_weight, leak, den0, a, b, w, we, gap_w;
  BasicRegisterProgram<T, Index> program;
};

// Everything compiled from a circuit. Built once, never moved (the views point into it).
struct CompiledData {
  SolverOptions options;
  std::vector<int> clamped;
  int neurons = 0;
  std::vector<int> held;
  std::vector<double> held_value;

  std::vector<int> integrated;
  std::vector<double> cm_dt, leak, den0;
  std::vector<int> chem_begin, chem_vary, chem_src;
  std::vector<double> chem_a, chem_b, chem_w, chem_we;
  std::vector<int> gap_begin, gap_other;
  std::vector<double> gap_w;
  Program program;

  std::vector<float> f_leak, f_den0, f_lin, f_a, f_b, f_w, f_we, f_gap_w;
  std::vector<unsigned char> chem_excitatory;
  ProgramF32 program_f32;

  RegisterTables<double, std::int64_t> registers;
  RegisterTables<float, std::int32_t> registers_f32;
};

// Batched kernels. `state` holds `blocks` blocks of neurons x L doubles (lane fastest);
// `scratch` holds scratch_doubles(program, L) doubles. L = 1 (scalar), 4 (avx2), 8 (avx512).
inline constexpr int kMaxGroup = 3;  // blocks a kernel steps together
// Per block: a starting numerator and three constant-source sums per integrated neuron, and
// one denominator per chemical synapse.
inline std::size_t scratch_doubles(const Program& p, int lanes) {
  return static_cast<std::size_t>(kMaxGroup) *
         static_cast<std::size_t>(4 * p.integrated_count + p.chem_begin[p.integrated_count]) *
         static_cast<std::size_t>(lanes);
}
void advance_scalar(const Program& program, double* state, double* scratch, int blocks);
void advance_avx2(const Program& program, double* state, double* scratch, int blocks);
void advance_avx512(const Program& program, double* state, double* scratch, int blocks);
// One lane (L = 1) with hardware FMA; needs AVX2 + FMA.
void advance_lane_fma(const Program& program, double* state, double* scratch, int blocks);
// The single-rollout register kernels; `potentials` holds 16 (float64) or 32 (float32)
// doubles, 64-byte aligned.
void advance_registers_avx512(const RegisterProgram& program, double* potentials);
void advance_registers_f32_avx512(const RegisterProgramF32& program, double* potentials);

// Fills d.registers and d.registers_f32 from the batched tables (compile_registers.cpp).
void compile_registers(CompiledData& d);

// The float32 kernels (kernel_f32.hpp), over the same blocked double state; `scratch` holds
// scratch_floats(program, L) floats. L = 1 (scalar), 8 (avx2), 16 (avx512).
inline std::size_t scratch_floats(const ProgramF32& p, int lanes) {
  return static_cast<std::size_t>(kMaxGroup) *
         static_cast<std::size_t>(p.neurons + 4 * p.integrated_count +
                                  p.chem_begin[p.integrated_count]) *
         static_cast<std::size_t>(lanes);
}
void advance_f32_scalar(const ProgramF32& program, double* state, float* scratch, int blocks);
void advance_f32_avx2(const ProgramF32& program, double* state, float* scratch, int blocks);
void advance_f32_avx512(const ProgramF32& program, double* state, float* scratch, int blocks);
void advance_f32_lane_fma(const ProgramF32& program, double* state, float* scratch, int blocks);
// The same with every number per lane (`lane_numbers`: `blocks` blocks as lane_layout_f32 lays
// them out, program's own numbers unused).
void advance_f32_lanes_scalar(const ProgramF32& program, const float* lane_numbers, double* state,
                              float* scratch, int blocks);
void advance_f32_lanes_avx2(const ProgramF32& program, const float* lane_numbers, double* state,
                            float* scratch, int blocks);
void advance_f32_lanes_avx512(const ProgramF32& program, const float* lane_numbers, double* state,
                              float* scratch, int blocks);

// The engine's 2^t in scalar form: the same operations every kernel lane performs.
double engine_exp2(double t);
float engine_exp2_f32(float t);

}  // namespace ncp::engine
