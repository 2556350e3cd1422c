#include "export/c_header.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>

#include "export/c_text.hpp"

namespace ncp::detail {
namespace {

std::size_t name_size(const Circuit& circuit) {
  std::size_t longest = 0;
  for (const auto& n : circuit.neurons()) longest = std::max(longest, n.name.size());
  return longest + 1;
}

const std::string& name_of(const Circuit& circuit, int neuron) {
  return circuit.neurons()[static_cast<std::size_t>(neuron)].name;
}

void header_description(CodeWriter& w, const HeaderFacts& f) {
  const auto& s = f.model.options();
  int chemical = 0;
  for (const auto& syn : f.model.circuit().synapses()) chemical += syn.is_chemical() ? 1 : 0;
  const int gaps = static_cast<int>(f.model.circuit().synapses().size()) - chemical;
  w.line(" * Circuit: {} ({} neurons, {} chemical synapses, {} gap junctions)",
         comment_text(f.options.circuit_source.empty() ? f.model.circuit().name
                                                       : f.options.circuit_source),
         f.model.circuit().size(), chemical, gaps);
  w.line(" * Task: {} (environment {})", comment_text(f.options.task_name),
         comment_text(f.options.environment));
  w.line(" * Solver: hybrid implicit/explicit Euler, {} unfolds of dt = {} s per step, gap",
         s.unfolds, s.dt);
  w.line(" *   junctions {}; float32 throughout.",
         s.gap_junctions == GapJunctionMode::bidirectional ? "bidirectional" : "one-sided");
  w.line(" * Observations (obs[i] -> sensory neurons, potential -70 + 50 x / bound mV{}):",
         f.interface.options().saturate ? ", saturating at -20 mV" : ", not saturating");
  for (const auto& c : f.interface.sensory())
    w.line(" *   {} -> {}", channel_source(c),
           comment_text(describe_channel(f.model.circuit(), c)));
  w.line(" * Actions (act(v) = clamp((v - ({})) / ({} - ({})), 0, 1)):",
         f.interface.options().motor_v_lo, f.interface.options().motor_v_hi,
         f.interface.options().motor_v_lo);
  for (const auto& c : f.interface.motor())
    w.line(" *   {} += {}", channel_target(f.interface, c),
           comment_text(describe_channel(f.model.circuit(), c)));
  const auto& p = f.interface.projection();
  if (!p.empty())
    w.line(" * Projections (learned, in the code as tables): input {}, output {}.",
           p.input.empty() ? "none" : fmt::format("{} x {}", p.input.rows, p.input.cols),
           p.output.empty() ? "none" : fmt::format("{} x {}", p.output.rows, p.output.cols));
  w.line(" * Warm-up: {}", f.options.warmup_step
                               ? "the first step after reset first runs one discarded step on the "
                                 "same observation"
                               : "none (the task has warmup_step = false)");
  w.line(" *");
  w.line(" * Cost per step: {}.", to_string(f.per_step));
  if (f.options.warmup_step)
    w.line(" *   The first step after reset adds the warm-up: {}.", to_string(f.warmup));
  w.line(" * Memory: {} bytes of state (sizeof({}_state), 32-bit float and int), no heap,",
         f.state_bytes, f.name);
  w.line(" *   parameters are immediate constants in the code; only <math.h> (expf{}).",
         f.per_step.asin > 0 ? ", asinf" : "");
}

}  // namespace

std::string upper(std::string_view text) {
  std::string out(text);
  for (auto& c : out) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return out;
}

std::string describe_channel(const Circuit& circuit, const SensoryChannel& c) {
  const std::string transform = c.transform == InputTransform::arcsin ? "asin(x), " : "";
  if (c.negative < 0)
    return fmt::format("{}{} (one-sided, x_max {})", transform, name_of(circuit, c.positive),
                       c.upper);
  return fmt::format("{}{} (x >= 0, x_max {}) / {} (x < 0, x_min {})", transform,
                     name_of(circuit, c.positive), c.upper, name_of(circuit, c.negative), c.lower);
}

std::string describe_channel(const Circuit& circuit, const MotorChannel& c) {
  if (c.negative < 0)
    return fmt::format("{} * act({}) (one-sided)", c.upper, name_of(circuit, c.positive));
  return fmt::format("{} * act({}) + {} * act({})", c.upper, name_of(circuit, c.positive), c.lower,
                     name_of(circuit, c.negative));
}

std::string channel_source(const SensoryChannel& c) {
  return c.projected ? fmt::format("(obs @ input projection)[{}]", c.observation)
                     : fmt::format("obs[{}]", c.observation);
}

std::string channel_target(const Interface& interface, const MotorChannel& c) {
  return interface.projection().output.empty()
             ? fmt::format("action[{}]", c.action)
             : fmt::format("action[] via output projection row {}", c.action);
}

std::string controller_header(const HeaderFacts& f) {
  CodeWriter w;
  w.line("/* {}.h - a neuronal circuit policy exported by `ncp export`; do not edit.", f.name);
  w.line(" *");
  header_description(w, f);
  w.line(" */");
  open_header(w, f.macro);
  w.line("#define {}_NEURONS {}", f.macro, f.model.circuit().size());
  w.line("#define {}_OBSERVATIONS {} /* length of obs[] */", f.macro,
         f.interface.observation_size());
  w.line("#define {}_ACTIONS {} /* length of action[] */", f.macro, f.interface.action_size());
  w.line("#define {}_UNFOLDS {} /* solver steps per step */", f.macro, f.model.options().unfolds);
  w.line("#define {}_DT {} /* seconds per solver step */", f.macro,
         float_literal(f.model.options().dt, "dt"));
  w.line("#define {}_WARMUP_STEP {} /* the task's warm-up step on the first observation */",
         f.macro, f.options.warmup_step ? 1 : 0);
  w.blank();
  w.line("/* All the controller's mutable data; the caller owns it (static, stack or a member).");
  w.line("   Several states may step side by side: the code has no writable globals. */");
  w.line("typedef struct {}_state {{", f.name);
  w.line("  float v[{}_NEURONS]; /* membrane potentials (mV), named by {}_neuron_names */", f.macro,
         f.name);
  w.line("  int warmup_pending;     /* nonzero: the next step first runs the warm-up step */");
  w.line("}} {}_state;", f.name);
  w.blank();
  w.line("/* Static memory: the state ({} bytes with 32-bit float and int). */", f.state_bytes);
  w.line("#define {}_STATE_BYTES (sizeof({}_state))", f.macro, f.name);
  if (f.options.stack) {
    w.line("/* Stack use of {}_step, including what it calls except expf/asinf of the C", f.name);
    w.line("   library, measured with -fstack-usage by: {}{} */",
           comment_text(f.options.stack->compiler),
           f.options.stack->bounded ? "" : " (the compiler reported a dynamic frame)");
    w.line("#define {}_STEP_STACK_BYTES {}", f.macro, f.options.stack->bytes);
  } else {
    w.line("/* Stack use of {}_step: not measured at export (build with -fstack-usage). */",
           f.name);
  }
  w.blank();
  w.line("/* The neurons' names, index i naming state->v[i] (for logging). */");
  w.line("#define {}_NAME_SIZE {} /* longest name + 1 */", f.macro, name_size(f.model.circuit()));
  w.line("extern const char {}_neuron_names[{}_NEURONS][{}_NAME_SIZE];", f.name, f.macro, f.macro);
  w.blank();
  w.line("/* Prepares a state before its first use. */");
  w.line("void {}_init({}_state *state);", f.name, f.name);
  w.line("/* Starts an episode: every neuron at -70 mV (held neurons at their value), and the");
  w.line("   warm-up step pending if {}_WARMUP_STEP. Clear state->warmup_pending after it to",
         f.macro);
  w.line("   skip the warm-up (as `ncp simulate --no-warmup`). */");
  w.line("void {}_reset({}_state *state);", f.name, f.name);
  w.line("/* Runs the warm-up step on obs now (output discarded) and clears warmup_pending: call");
  w.line(
      "   it right after reset to keep the first step in the control loop as fast as the rest. "
      "*/");
  w.line("void {}_warmup({}_state *state, const float *obs);", f.name, f.name);
  w.line("/* One control step: obs[{}_OBSERVATIONS] in, action[{}_ACTIONS] out. If the warm-up",
         f.macro, f.macro);
  w.line("   is pending, it runs first on the same obs (this step then costs about twice). */");
  w.line("void {}_step({}_state *state, const float *obs, float *action);", f.name, f.name);
  w.blank();
  close_header(w, f.macro);
  return w.text();
}

}  // namespace ncp::detail
