#include "ncp/engine.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <new>
#include <numbers>
#include <string>

#include "engine/buffers.hpp"
#include "engine/program.hpp"
#include "ncp/error.hpp"

namespace ncp {
namespace {

bool cpu_supports(Isa isa) {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();  // may run before main (static initialisers)
  const bool avx2 = __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
  switch (isa) {
    case Isa::scalar:
      return true;
    case Isa::avx2:
      return avx2;
    case Isa::avx512:
      return avx2 && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512dq");
  }
  return false;
#else
  return isa == Isa::scalar;
#endif
}

void require_supported(Isa isa) {
  if (!cpu_supports(isa))
    throw Error(fmt::format("this CPU cannot run the {} kernels", to_string(isa)));
}

// Lanes of a block, as a power of two: a 512-bit vector holds 8 doubles or 16 floats.
int lane_shift(Isa isa, Precision precision) {
  const int narrow = precision == Precision::float32 ? 1 : 0;
  switch (isa) {
    case Isa::avx512:
      return 3 + narrow;
    case Isa::avx2:
      return 2 + narrow;
    case Isa::scalar:
      break;
  }
  return 0;
}

}  // namespace

std::string_view to_string(Isa isa) {
  switch (isa) {
    case Isa::scalar:
      return "scalar";
    case Isa::avx2:
      return "avx2";
    case Isa::avx512:
      return "avx512";
  }
  return "?";
}

Isa parse_isa(std::string_view text) {
  for (Isa isa : {Isa::scalar, Isa::avx2, Isa::avx512})
    if (text == to_string(isa)) return isa;
  throw Error(fmt::format("unknown instruction set '{}' (known: scalar, avx2, avx512)", text));
}

std::vector<Isa> supported_isas() {
  std::vector<Isa> isas;
  for (Isa isa : {Isa::scalar, Isa::avx2, Isa::avx512})
    if (cpu_supports(isa)) isas.push_back(isa);
  return isas;
}

Isa best_isa() {
  return supported_isas().back();
}

int block_lanes(Isa isa, Precision precision) {
  return 1 << lane_shift(isa, precision);
}

std::string_view to_string(Precision precision) {
  return precision == Precision::float32 ? "float32" : "float64";
}

Precision parse_precision(std::string_view text) {
  for (Precision p : {Precision::float32, Precision::float64})
    if (text == to_string(p)) return p;
  throw Error(fmt::format("unknown precision '{}' (known: float32, float64)", text));
}

double measure_exp_error(Precision precision, int samples) {
  // 2^t over the range the kernels evaluate (they clamp the argument, see kernel_impl.hpp and
  // kernel_f32.hpp; beyond it a synapse's conductance is unchanged to within rounding).
  const bool f32 = precision == Precision::float32;
  const double lo = f32 ? -30.0 : -60.0, hi = -lo;
  double worst = 0;
  for (int i = 0; i <= samples; ++i) {
    double t = lo + (hi - lo) * static_cast<double>(i) / static_cast<double>(samples);
    if (f32) t = static_cast<float>(t);  // the argument as the kernels see it
    const long double exact = std::exp2(static_cast<long double>(t));
    const long double got =
        f32 ? engine::engine_exp2_f32(static_cast<float>(t)) : engine::engine_exp2(t);
    worst = std::max(worst, static_cast<double>(std::fabs(got / exact - 1.0L)));
  }
  return worst;
}

// ---------------------------------------------------------------------------------------
// Compilation

namespace engine {
namespace {

void compile_batched(CompiledData& d, const Model& model) {
  constexpr double log2e = std::numbers::log2e;
  const auto& circuit = model.circuit();
  d.chem_begin.push_back(0);
  d.gap_begin.push_back(0);
  for (int i : model.integrated_neurons()) {
    const auto& neuron = circuit.neurons()[i];
    d.integrated.push_back(i);
    d.cm_dt.push_back(neuron.cm / d.options.dt);
    d.leak.push_back(neuron.gleak * neuron.vleak);
    double den0 = neuron.cm / d.options.dt + neuron.gleak;
    std::vector<const Synapse*> chemical;
    for (const auto& in : model.inputs(i)) {
      const auto& s = circuit.synapses()[static_cast<std::size_t>(in.synapse)];
      if (s.is_chemical()) {
        chemical.push_back(&s);
        continue;
      }
      d.gap_other.push_back(in.other);
      d.gap_w.push_back(s.weight);
      den0 += s.weight;
    }
    d.den0.push_back(den0);
    // Synapses from constant sources first (their denominators are computed once per
    // environment step); within each group excitatory ones first (no numerator term).
    std::stable_partition(chemical.begin(), chemical.end(),
                          [](const Synapse* s) { return s->kind == SynapseKind::excitatory; });
    const auto varying =
        std::stable_partition(chemical.begin(), chemical.end(),
                              [&](const Synapse* s) { return !model.integrated(s->source); });
    d.chem_vary.push_back(static_cast<int>(d.chem_src.size() + (varying - chemical.begin())));
    for (const Synapse* s : chemical) {
      d.chem_src.push_back(s->source);
      // Scaled by 16 (exactly) for the table exp: a v + b = 16 x, where q = 1 + 2^x.
      d.chem_a.push_back(-16 * s->sigma * log2e);
      d.chem_b.push_back(16 * s->sigma * kSynapseMu * log2e);
      d.chem_w.push_back(s->weight);
      d.chem_we.push_back(s->weight * s->reversal());
      d.chem_excitatory.push_back(s->kind == SynapseKind::excitatory ? 1 : 0);
    }
    d.chem_begin.push_back(static_cast<int>(d.chem_src.size()));
    d.gap_begin.push_back(static_cast<int>(d.gap_other.size()));
  }
  auto& p = d.program;
  p.neurons = d.neurons;
  p.integrated_count = static_cast<int>(d.integrated.size());
  p.unfolds = d.options.unfolds;
  p.integrated = d.integrated.data();
  p.cm_dt = d.cm_dt.data();
  p.leak = d.leak.data();
  p.den0 = d.den0.data();
  p.chem_begin = d.chem_begin.data();
  p.chem_vary = d.chem_vary.data();
  p.chem_src = d.chem_src.data();
  p.chem_a = d.chem_a.data();
  p.chem_b = d.chem_b.data();
  p.chem_w = d.chem_w.data();
  p.chem_we = d.chem_we.data();
  p.gap_begin = d.gap_begin.data();
  p.gap_other = d.gap_other.data();
  p.gap_w = d.gap_w.data();
}

// The float32 kernels' numbers, from the batched ones (rounded once each).
void compile_f32(CompiledData& d) {
  const auto to_float = [](const std::vector<double>& from, std::vector<float>& to) {
    to.assign(from.begin(), from.end());
  };
  to_float(d.leak, d.f_leak);
  to_float(d.den0, d.f_den0);
  to_float(d.chem_a, d.f_a);
  to_float(d.chem_b, d.f_b);
  to_float(d.chem_w, d.f_w);
  to_float(d.chem_we, d.f_we);
  to_float(d.gap_w, d.f_gap_w);
  d.f_lin.clear();
  for (std::size_t j = 0; j < d.den0.size(); ++j)
    d.f_lin.push_back(static_cast<float>(d.den0[j] - d.cm_dt[j]));
  auto& p = d.program_f32;
  p.neurons = d.program.neurons;
  p.integrated_count = d.program.integrated_count;
  p.unfolds = d.program.unfolds;
  p.integrated = d.program.integrated;
  p.leak = d.f_leak.data();
  p.den0 = d.f_den0.data();
  p.lin = d.f_lin.data();
  p.chem_begin = d.program.chem_begin;
  p.chem_vary = d.program.chem_vary;
  p.chem_src = d.program.chem_src;
  p.chem_a = d.f_a.data();
  p.chem_b = d.f_b.data();
  p.chem_w = d.f_w.data();
  p.chem_we = d.f_we.data();
  p.chem_excitatory = d.chem_excitatory.data();
  p.gap_begin = d.program.gap_begin;
  p.gap_other = d.program.gap_other;
  p.gap_w = d.f_gap_w.data();
}

}  // namespace
}  // namespace engine

CompiledCircuit::CompiledCircuit(const Circuit& circuit, std::vector<int> clamped,
                                 SolverOptions options)
    : CompiledCircuit(Model(circuit, std::move(clamped), options)) {}

CompiledCircuit::CompiledCircuit(const Model& model) {
  auto d = std::make_shared<engine::CompiledData>();
  d->options = model.options();
  d->clamped = model.clamped();
  d->neurons = model.size();
  d->held = model.held();
  for (int i : d->held) d->held_value.push_back(*model.circuit().neurons()[i].held_potential);
  engine::compile_batched(*d, model);
  engine::compile_f32(*d);
  engine::compile_registers(*d);
  data_ = std::move(d);
}

const engine::CompiledData& engine::compiled_data(const CompiledCircuit& circuit) {
  return *circuit.data_;
}

void engine::FreeBuffers::operator()(Buffers* buffers) const {
  delete buffers;
}

int CompiledCircuit::size() const {
  return data_->neurons;
}
const std::vector<int>& CompiledCircuit::clamped() const {
  return data_->clamped;
}
const SolverOptions& CompiledCircuit::options() const {
  return data_->options;
}

// ---------------------------------------------------------------------------------------
// Storage

namespace {

bool is_f32(const CompiledCircuit& circuit) {
  return circuit.options().precision == Precision::float32;
}

// `state_doubles` potentials and the scratch of the circuit's precision for blocks of `width`.
std::unique_ptr<engine::Buffers, engine::FreeBuffers> make_buffers(const CompiledCircuit& circuit,
                                                                   std::size_t state_doubles,
                                                                   int width) {
  const auto& d = engine::compiled_data(circuit);
  std::unique_ptr<engine::Buffers, engine::FreeBuffers> b(new engine::Buffers);
  b->state = engine::AlignedArray<double>(state_doubles);
  if (is_f32(circuit))
    b->scratch_f32 = engine::AlignedArray<float>(engine::scratch_floats(d.program_f32, width));
  else
    b->scratch = engine::AlignedArray<double>(engine::scratch_doubles(d.program, width));
  return b;
}

void reset_potentials(const engine::CompiledData& d, double* potentials, std::size_t stride) {
  for (int i = 0; i < d.neurons; ++i)
    potentials[static_cast<std::size_t>(i) * stride] = kRestPotential;
  for (std::size_t h = 0; h < d.held.size(); ++h)
    potentials[static_cast<std::size_t>(d.held[h]) * stride] = d.held_value[h];
}

[[noreturn]] void throw_input_count(std::size_t clamped, std::size_t values) {
  throw Error(
      fmt::format("the circuit has {} clamped neurons, got {} input values", clamped, values));
}

void check_inputs(const engine::CompiledData& d, std::span<const double> values) {
  if (values.size() != d.clamped.size()) throw_input_count(d.clamped.size(), values.size());
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Batched rollouts

BatchSolver::BatchSolver(CompiledCircuit circuit, int lanes, Isa isa, LaneCircuits lane_circuits)
    : circuit_(std::move(circuit)),
      clamped_(&circuit_.clamped()),
      isa_(isa),
      lane_circuits_(lane_circuits),
      lanes_(lanes),
      neurons_(circuit_.size()),
      shift_(lane_shift(isa, circuit_.options().precision)) {
  require_supported(isa);
  if (lanes < 1) throw Error(fmt::format("a batch needs at least one lane, got {}", lanes));
  if (lane_circuits == LaneCircuits::per_lane && !is_f32(circuit_))
    throw Error("a batch with a circuit per lane needs float32 circuits (model.precision)");
  const int width = 1 << shift_;
  const auto blocks = (static_cast<std::size_t>(lanes) + static_cast<std::size_t>(width) - 1) >>
                      static_cast<unsigned>(shift_);
  buffers_ = make_buffers(circuit_, blocks * static_cast<std::size_t>(width * neurons_), width);
  state_ = buffers_->state.data();
  if (lane_circuits == LaneCircuits::per_lane) {
    const auto layout = engine::lane_layout_f32(engine::compiled_data(circuit_).program_f32, width);
    buffers_->lane_numbers =
        engine::AlignedArray<float>(blocks * static_cast<std::size_t>(layout.stride));
  }
  for (std::size_t lane = 0; lane < blocks * static_cast<std::size_t>(width); ++lane) {
    reset(static_cast<int>(lane));
    if (lane_circuits == LaneCircuits::per_lane) set_circuit(static_cast<int>(lane), circuit_);
  }
}

namespace {

// What two compiled circuits must share to run in the lanes of one batch; empty when they do.
std::string structure_difference(const engine::CompiledData& a, const engine::CompiledData& b) {
  if (a.options.precision != b.options.precision) return "precision";
  if (a.options.unfolds != b.options.unfolds) return "solver unfolds";
  if (a.options.gap_junctions != b.options.gap_junctions) return "gap-junction mode";
  if (a.neurons != b.neurons) return "number of neurons";
  if (a.clamped != b.clamped) return "clamped neurons";
  if (a.held != b.held || a.held_value != b.held_value) return "held neurons";
  if (a.integrated != b.integrated) return "integrated neurons";
  if (a.chem_begin != b.chem_begin || a.chem_vary != b.chem_vary || a.chem_src != b.chem_src ||
      a.chem_excitatory != b.chem_excitatory)
    return "chemical synapses";
  if (a.gap_begin != b.gap_begin || a.gap_other != b.gap_other) return "gap junctions";
  return {};
}

}  // namespace

std::string CompiledCircuit::structure_difference(const CompiledCircuit& other) const {
  return ncp::structure_difference(*data_, *other.data_);
}

void BatchSolver::set_circuit(int lane, const CompiledCircuit& circuit) {
  if (lane_circuits_ != LaneCircuits::per_lane)
    throw Error("set_circuit: this batch's lanes share one circuit (LaneCircuits::shared)");
  const auto& d = engine::compiled_data(circuit);
  const auto difference = circuit_.structure_difference(circuit);
  if (!difference.empty())
    throw Error(fmt::format(
        "set_circuit: the circuit's {} differ from those of the batch's circuit, so it cannot "
        "run in one of its lanes",
        difference));
  const auto& p = d.program_f32;
  const int width = 1 << shift_;
  const auto layout = engine::lane_layout_f32(p, width);
  float* at = buffers_->lane_numbers.data() + static_cast<long>(lane >> shift_) * layout.stride +
              (lane & (width - 1));
  const float* field[engine::kFieldsF32] = {p.leak,   p.den0,   p.lin,     p.chem_a,
                                            p.chem_b, p.chem_w, p.chem_we, p.gap_w};
  const long m = p.integrated_count;
  const long count[engine::kFieldsF32] = {
      m, m, m, p.chem_begin[m], p.chem_begin[m], p.chem_begin[m], p.chem_begin[m], p.gap_begin[m]};
  for (int f = 0; f < engine::kFieldsF32; ++f)
    for (long i = 0; i < count[f]; ++i) at[layout.offset[f] + i * width] = field[f][i];
  // The kernel decides the excitatory path by kind; an inhibitory synapse of weight 0, which
  // its own circuit runs on the excitatory path (we = 0), adds -0: the same value (LaneNumbersF32).
  for (long k = 0; k < count[engine::kFieldWe]; ++k)
    if (p.chem_we[k] == 0.0f) at[layout.offset[engine::kFieldWe] + k * width] = -0.0f;
}

void BatchSolver::reset(int lane) {
  reset_potentials(engine::compiled_data(circuit_), state_ + index(lane, 0),
                   static_cast<std::size_t>(1) << shift_);
}

void BatchSolver::throw_input_count(std::size_t values) const {
  ncp::throw_input_count(clamped_->size(), values);
}

void BatchSolver::advance(int active) {
  if (active <= 0) return;
  advance_blocks((std::min(active, lanes_) + (1 << shift_) - 1) >> shift_);
}

void BatchSolver::advance_blocks(int blocks) {
  const auto& d = engine::compiled_data(circuit_);
  if (lane_circuits_ == LaneCircuits::per_lane) {
    float* scratch = buffers_->scratch_f32.data();
    const float* numbers = buffers_->lane_numbers.data();
    switch (isa_) {
      case Isa::avx512:
        return engine::advance_f32_lanes_avx512(d.program_f32, numbers, state_, scratch, blocks);
      case Isa::avx2:
        return engine::advance_f32_lanes_avx2(d.program_f32, numbers, state_, scratch, blocks);
      case Isa::scalar:
        return engine::advance_f32_lanes_scalar(d.program_f32, numbers, state_, scratch, blocks);
    }
    return;
  }
  if (is_f32(circuit_)) {
    float* scratch = buffers_->scratch_f32.data();
    switch (isa_) {
      case Isa::avx512:
        return engine::advance_f32_avx512(d.program_f32, state_, scratch, blocks);
      case Isa::avx2:
        return engine::advance_f32_avx2(d.program_f32, state_, scratch, blocks);
      case Isa::scalar:
        return engine::advance_f32_scalar(d.program_f32, state_, scratch, blocks);
    }
    return;
  }
  double* scratch = buffers_->scratch.data();
  switch (isa_) {
    case Isa::avx512:
      return engine::advance_avx512(d.program, state_, scratch, blocks);
    case Isa::avx2:
      return engine::advance_avx2(d.program, state_, scratch, blocks);
    case Isa::scalar:
      return engine::advance_scalar(d.program, state_, scratch, blocks);
  }
}

void BatchSolver::move_lane(int from, int to) {
  for (int i = 0; i < neurons_; ++i) state_[index(to, i)] = state_[index(from, i)];
  if (lane_circuits_ != LaneCircuits::per_lane) return;
  const int width = 1 << shift_;
  const auto layout = engine::lane_layout_f32(engine::compiled_data(circuit_).program_f32, width);
  float* numbers = buffers_->lane_numbers.data();
  const auto column = [&](int lane) {
    return numbers + static_cast<long>(lane >> shift_) * layout.stride + (lane & (width - 1));
  };
  const float* source = column(from);
  float* target = column(to);
  for (long i = 0; i < layout.stride; i += width) target[i] = source[i];
}

void BatchSolver::potentials(int lane, std::span<double> out) const {
  for (int i = 0; i < neurons_; ++i) out[static_cast<std::size_t>(i)] = potential(lane, i);
}

// ---------------------------------------------------------------------------------------
// Single rollout

namespace {

bool fits_registers(const CompiledCircuit& circuit) {
  const auto& d = engine::compiled_data(circuit);
  return is_f32(circuit) ? d.registers_f32.fits : d.registers.fits;
}

}  // namespace

RealtimeSolver::RealtimeSolver(CompiledCircuit circuit, Isa isa)
    : circuit_(std::move(circuit)),
      isa_(isa),
      register_kernel_(isa == Isa::avx512 && fits_registers(circuit_)),
      size_(static_cast<std::size_t>(circuit_.size())) {
  require_supported(isa);
  const int register_neurons =
      is_f32(circuit_) ? engine::kRegisterNeuronsF32 : engine::kRegisterNeurons;
  buffers_ = make_buffers(circuit_,
                          register_kernel_ ? static_cast<std::size_t>(register_neurons) : size_, 1);
  potentials_ = buffers_->state.data();
  reset();
}

void RealtimeSolver::reset() {
  reset_potentials(engine::compiled_data(circuit_), potentials_, 1);
}

void RealtimeSolver::advance(std::span<const double> clamp_values) {
  const auto& d = engine::compiled_data(circuit_);
  check_inputs(d, clamp_values);
  for (std::size_t c = 0; c < clamp_values.size(); ++c) potentials_[d.clamped[c]] = clamp_values[c];
  float* scratch_f32 = buffers_->scratch_f32.data();
  double* scratch = buffers_->scratch.data();
  if (register_kernel_ && is_f32(circuit_))
    engine::advance_registers_f32_avx512(d.registers_f32.program, potentials_);
  else if (register_kernel_)
    engine::advance_registers_avx512(d.registers.program, potentials_);
  else if (is_f32(circuit_) && isa_ == Isa::scalar)
    engine::advance_f32_scalar(d.program_f32, potentials_, scratch_f32, 1);
  else if (is_f32(circuit_))
    engine::advance_f32_lane_fma(d.program_f32, potentials_, scratch_f32, 1);
  else if (isa_ == Isa::scalar)
    engine::advance_scalar(d.program, potentials_, scratch, 1);
  else
    engine::advance_lane_fma(d.program, potentials_, scratch, 1);
}

RealtimePolicy::RealtimePolicy(CompiledCircuit circuit, Interface interface, Isa isa,
                               bool warmup_step)
    : interface_(std::move(interface)),
      solver_(std::move(circuit), isa),
      clamp_values_(interface_.clamped_neurons().size()),
      warmup_step_(warmup_step),
      warmup_pending_(warmup_step) {
  if (interface_.clamped_neurons() != solver_.circuit().clamped())
    throw Error("the mapping's sensory neurons differ from the compiled circuit's clamped ones");
}

void RealtimePolicy::step(std::span<const double> observation, std::span<double> action) {
  interface_.encode(observation, clamp_values_);
  if (warmup_pending_) {  // its action is never used, so it is not decoded
    warmup_pending_ = false;
    solver_.advance(clamp_values_);
  }
  solver_.advance(clamp_values_);
  interface_.decode(solver_.potentials(), action);
}

}  // namespace ncp
