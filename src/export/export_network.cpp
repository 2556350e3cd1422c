// Generates C99 for one baseline network policy: NetworkPolicy::step (trainable.cpp) around
// NetworkRunner::step (network.cpp), in float32. The weights are static const float tables in
// the order of the network file, and every sum runs in the library's order (s = 0, s += w x
// over the columns, then s + b), so that float32 rounding is the only difference from the
// library. The mapping's constants (1 / bound) are folded into float literals here, in double.
// The generated functions form the circuit export's call graph (NAME_step -> NAME_advance ->
// NAME_encode, NAME_step -> NAME_decode) because measure_step_stack (stack_usage.cpp) sums
// the frames along exactly those names: a helper of another name would be left out of the
// stack figure whenever the compiler does not inline it.
#include <fmt/format.h>

#include <algorithm>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "export/c_header.hpp"
#include "export/c_text.hpp"
#include "ncp/error.hpp"
#include "ncp/export.hpp"
#include "ncp/task.hpp"
#include "ncp/trainable.hpp"

namespace ncp {
namespace {

using detail::close_header;
using detail::CodeWriter;
using detail::comment_text;
using detail::float_literal;
using detail::open_header;

// One layer's block of the parameters (docs/network-format.md): rows x cols weights row-major
// from `offset`, then the rows biases.
struct Layer {
  std::string name;  // "layer1", "lstm", "out": the prefix of Network::parameter_name
  std::size_t rows, cols, offset;
};

std::vector<Layer> layers_of(const Network& network) {
  std::vector<Layer> layers;
  std::size_t offset = 0;
  const auto add = [&](std::string name, int rows, int cols) {
    const auto r = static_cast<std::size_t>(rows), c = static_cast<std::size_t>(cols);
    layers.push_back({std::move(name), r, c, offset});
    offset += r * (c + 1);
  };
  const auto& hidden = network.spec().hidden;
  int fan_in = network.inputs();
  if (network.spec().kind == NetworkKind::lstm) {
    add("lstm", 4 * hidden.at(0), fan_in + hidden.at(0));
    fan_in = hidden.at(0);
  } else {
    for (std::size_t k = 0; k < hidden.size(); ++k) {
      add(fmt::format("layer{}", k + 1), hidden[k], fan_in);
      fan_in = hidden[k];
    }
  }
  add("out", network.outputs(), fan_in);
  if (offset != network.parameter_count())
    throw Error(fmt::format("network {}: {} parameters, but its layers need {}",
                            to_string(network.spec()), network.parameter_count(), offset));
  return layers;
}

// A vector the generated code reads or writes: array[offset + index].
struct Slice {
  std::string array;
  std::size_t offset = 0;
  std::string at(std::string_view index) const {
    return offset == 0 ? fmt::format("{}[{}]", array, index)
                       : fmt::format("{}[{} + {}]", array, offset, index);
  }
};

// std::clamp(x, lo, hi) of the library, NaN included (it passes through).
std::string clamp_text(std::string_view x, std::string_view lo, std::string_view hi) {
  return fmt::format("{} < {} ? {} : ({} > {} ? {} : {})", x, lo, lo, x, hi, hi, x);
}

// u times `above` where u >= 0, else times `below` (float literals), and its operations.
// Equal factors need no sign test (a symmetric bound), and a factor of 1 no multiply: the
// same float32 value.
std::string scaled_text(const std::string& above, const std::string& below, OperationCounts& ops) {
  if (above != below) {
    ops.compare += 1;
    ops.multiply += 1;
    return fmt::format("(u >= 0.0f ? u * {} : u * {})", above, below);
  }
  if (above == "1.0f") return "u";
  ops.multiply += 1;
  return fmt::format("u * {}", above);
}

std::string plural(std::size_t count, std::string_view noun) {
  return fmt::format("{} {}{}", count, noun, count == 1 ? "" : "s");
}

std::string describe_sensory(const SensorySpec& c) {
  const std::string transform = c.transform == InputTransform::arcsin ? "asin(x), " : "";
  if (c.negative.empty())
    return fmt::format("{}x / x_max (one-sided, x_max {})", transform, c.upper);
  return fmt::format("{}[x_min {}, x_max {}] -> [-1, 1]", transform, c.lower, c.upper);
}

std::string describe_motor(const MotorSpec& c) {
  if (c.negative.empty()) return fmt::format("[0, 1] -> [0, {}] (one-sided)", c.upper);
  return fmt::format("[-1, 1] -> [{}, {}]", c.lower, c.upper);
}

class NetworkGenerator {
 public:
  NetworkGenerator(const Network& network, const Task& task, VectorSizes sizes,
                   const ExportOptions& options)
      : network_(network),
        task_(task),
        sizes_(sizes),
        options_(options),
        raw_(task.projection.used()),
        lstm_(network.spec().kind == NetworkKind::lstm),
        layers_(layers_of(network)) {
    check_export_name(options.name);
    // The checks of ncp's own policy, with its messages: the same network is refused alike.
    static_cast<void>(NetworkPolicy(task, network, sizes));
    name_ = options.name;
    macro_ = detail::upper(options.name);
  }

  ExportedController run() {
    ExportedController out;
    out.name = name_;
    out.source = source_file();  // counts the operations while emitting
    out.per_step = encode_ops_ + network_ops_ + decode_ops_;
    out.state_bytes = 4L * state_floats();
    out.header = header_file(out);
    return out;
  }

 private:
  int hidden() const { return network_.spec().hidden.empty() ? 0 : network_.spec().hidden[0]; }
  // lstm: h and c; mlp: every hidden activation; a linear map: one placeholder int.
  long state_floats() const {
    const int activations = network_.activation_count();
    return activations > 0 ? activations : 1;
  }
  std::string lit(double value, std::string_view what) const { return float_literal(value, what); }

  // ---- NAME.c ----

  std::string source_file() {
    CodeWriter w;
    w.line("/* {}.c - generated by `ncp export`; do not edit. Interface and figures: {}.h */",
           name_, name_);
    w.line("#include \"{}.h\"", name_);
    w.blank();
    w.line("#include <math.h>");
    w.blank();
    for (const auto& layer : layers_) emit_tables(w, layer);
    if (!raw_) emit_encode(w);
    emit_advance(w);
    emit_decode(w);
    emit_public_functions(w);
    return w.text();
  }

  // `count` parameters from `first` as float literals, six to a line.
  void emit_values(CodeWriter& w, std::size_t first, std::size_t count, bool braced) {
    constexpr std::size_t kPerLine = 6;
    for (std::size_t start = 0; start < count; start += kPerLine) {
      std::string text;
      for (std::size_t i = start; i < std::min(count, start + kPerLine); ++i)
        text +=
            fmt::format("{}{}", i == start ? "" : ", ",
                        lit(network_.parameters()[first + i], network_.parameter_name(first + i)));
      const char* prefix = !braced ? "  " : start == 0 ? "  {" : "   ";
      const char* suffix = braced && start + kPerLine >= count ? "}," : ",";
      w.line("{}{}{}", prefix, text, suffix);
    }
  }

  void emit_tables(CodeWriter& w, const Layer& layer) {
    w.line("/* {}: the {} x {} weights (row-major, as in the network file) and {}. */", layer.name,
           layer.rows, layer.cols, layer.rows == 1 ? "its bias" : "the biases");
    w.line("static const float {}_{}_w[{}][{}] = {{", name_, layer.name, layer.rows, layer.cols);
    for (std::size_t r = 0; r < layer.rows; ++r)
      emit_values(w, layer.offset + r * layer.cols, layer.cols, true);
    w.line("}};");
    w.line("static const float {}_{}_b[{}] = {{", name_, layer.name, layer.rows);
    emit_values(w, layer.offset + layer.rows * layer.cols, layer.rows, false);
    w.line("}};");
    w.blank();
  }

  // NetworkPolicy's scaled_input for every sensory channel.
  void emit_encode(CodeWriter& w) {
    const bool saturate = task_.mapping.saturate;
    w.line("/* The observation as the network's inputs (NetworkPolicy): each channel's value, its");
    w.line("   transform applied, over its bound (x_max above zero, -x_min below){}. */",
           saturate ? ", clipped to [-1, 1]" : "");
    w.line("static void {}_encode(float *x, const float *obs) {{", name_);
    w.indent();
    w.line("float u;");
    for (std::size_t k = 0; k < task_.sensory.size(); ++k)
      emit_sensory(w, task_.sensory[k], k, saturate);
    w.dedent();
    w.line("}}");
    w.blank();
  }

  void emit_sensory(CodeWriter& w, const SensorySpec& c, std::size_t k, bool saturate) {
    w.line("/* obs[{}] -> x[{}]: {} */", c.observation, k, comment_text(describe_sensory(c)));
    w.line("u = obs[{}];", c.observation);
    if (c.transform == InputTransform::arcsin) {
      w.line("u = asinf({});", clamp_text("u", "-1.0f", "1.0f"));
      encode_ops_.asin += 1;
      encode_ops_.compare += 2;
    }
    const std::string what =
        fmt::format("the bound of sensory channel {} (obs[{}])", k, c.observation);
    const std::string above = lit(1.0 / c.upper, what);
    const std::string below = c.negative.empty() ? above : lit(-1.0 / c.lower, what);
    const std::string scaled = scaled_text(above, below, encode_ops_);
    if (!saturate) {
      w.line("x[{}] = {};", k, scaled);
      return;
    }
    if (scaled != "u") w.line("u = {};", scaled);
    w.line("x[{}] = {};", k, clamp_text("u", "-1.0f", "1.0f"));
    encode_ops_.compare += 2;
  }

  void emit_advance(CodeWriter& w) {
    w.line("/* The network's step (docs/network-format.md): the inputs to the outputs y[]. */");
    w.line("static void {}_advance({}_state *state, const float *obs, float *y) {{", name_, name_);
    w.indent();
    if (!raw_) w.line("float x[{}_INPUTS];", macro_);
    w.line("float s;");
    w.line("int r, k;");
    if (lstm_) {
      w.line("float z[4], hnext[{}_HIDDEN], gi, gf, gg, go;", macro_);
      w.line("int j, q;");
    }
    if (network_.activation_count() == 0) w.line("(void)state; /* a linear map keeps nothing */");
    if (!raw_) w.line("{}_encode(x, obs);", name_);
    Slice in{raw_ ? "obs" : "x"};
    if (lstm_) {
      emit_lstm(w, in);
      in = Slice{"state->h"};
    } else {
      in = emit_mlp_hidden(w, in);
    }
    emit_affine(w, layers_.back(), in, Slice{"y"}, false);
    w.dedent();
    w.line("}}");
    w.blank();
  }

  // The hidden layers into state->a, layer after layer; returns the last one's activations.
  Slice emit_mlp_hidden(CodeWriter& w, Slice in) {
    std::size_t offset = 0;
    for (std::size_t l = 0; l + 1 < layers_.size(); ++l) {
      const Slice out{"state->a", offset};
      emit_affine(w, layers_[l], in, out, true);
      in = out;
      offset += layers_[l].rows;
    }
    return in;
  }

  // out = W in + b (tanh of it for a hidden layer), summed as network.cpp's affine().
  void emit_affine(CodeWriter& w, const Layer& layer, const Slice& in, const Slice& out,
                   bool tanh_units) {
    const std::string table = name_ + "_" + layer.name;
    w.line("/* {}: {} of {} */", layer.name,
           plural(layer.rows, tanh_units ? "tanh unit" : "linear output"),
           plural(layer.cols, "value"));
    w.line("for (r = 0; r < {}; ++r) {{", layer.rows);
    w.line("  s = 0.0f;");
    w.line("  for (k = 0; k < {}; ++k) s += {}_w[r][k] * {};", layer.cols, table, in.at("k"));
    if (tanh_units)
      w.line("  {} = tanhf(s + {}_b[r]);", out.at("r"), table);
    else
      w.line("  {} = s + {}_b[r];", out.at("r"), table);
    w.line("}}");
    const auto rows = static_cast<long>(layer.rows), cols = static_cast<long>(layer.cols);
    network_ops_.multiply += rows * cols;
    network_ops_.add += rows * cols + rows;
    if (tanh_units) network_ops_.tanh += rows;
  }

  // network.cpp's step_lstm, one unit at a time: a unit's four gates read the previous h only,
  // so the new h waits in hnext (H floats, not the library's 4H gate values) until all are done.
  void emit_lstm(CodeWriter& w, const Slice& in) {
    const std::string table = name_ + "_lstm";
    const int inputs = network_.inputs();
    w.line("/* lstm: unit j's gates i, f, g, o (rows j, H + j, 2H + j, 3H + j of W) from [x; h],");
    w.line("   then its c and h; sigmoid(v) = 1 / (1 + exp(-v)). */");
    w.line("for (j = 0; j < {}_HIDDEN; ++j) {{", macro_);
    w.indent();
    w.line("for (q = 0; q < 4; ++q) {{");
    w.line("  r = q * {}_HIDDEN + j;", macro_);
    w.line("  s = 0.0f;");
    w.line("  for (k = 0; k < {}; ++k) s += {}_w[r][k] * {};", inputs, table, in.at("k"));
    w.line("  for (k = 0; k < {}_HIDDEN; ++k) s += {}_w[r][{} + k] * state->h[k];", macro_, table,
           inputs);
    w.line("  z[q] = s + {}_b[r];", table);
    w.line("}}");
    w.line("gi = 1.0f / (1.0f + expf(-z[0]));");
    w.line("gf = 1.0f / (1.0f + expf(-z[1]));");
    w.line("gg = tanhf(z[2]);");
    w.line("go = 1.0f / (1.0f + expf(-z[3]));");
    w.line("state->c[j] = gf * state->c[j] + gi * gg;");
    w.line("hnext[j] = go * tanhf(state->c[j]);");
    w.dedent();
    w.line("}}");
    w.line("for (j = 0; j < {}_HIDDEN; ++j) state->h[j] = hnext[j];", macro_);
    const long h = hidden(), rows = 4 * h, cols = inputs + h;
    network_ops_.multiply += rows * cols + 3 * h;
    network_ops_.add += rows * cols + rows + 4 * h;  // the sums, 1 + exp per sigmoid, c
    network_ops_.exp += 3 * h;
    network_ops_.divide += 3 * h;
    network_ops_.tanh += 2 * h;
  }

  // NetworkPolicy's scaled_output for every motor channel, or the raw mode's clip.
  void emit_decode(CodeWriter& w) {
    if (raw_) {
      w.line(
          "/* The network's outputs as the actions (NetworkPolicy): each clipped to [-1, 1]. */");
    } else {
      w.line("/* The network's outputs as the actions (NetworkPolicy): each clipped to [-1, 1]");
      w.line("   ([0, 1] one-sided), scaled to its channel's bounds and added to its action. */");
    }
    w.line("static void {}_decode(const float *y, float *action) {{", name_);
    w.indent();
    if (raw_) {
      w.line("int i;");
      w.line("for (i = 0; i < {}_ACTIONS; ++i) action[i] = {};", macro_,
             clamp_text("y[i]", "-1.0f", "1.0f"));
      decode_ops_.compare += 2L * network_.outputs();
    } else {
      w.line("float u;");
      for (int a = 0; a < sizes_.action; ++a) w.line("action[{}] = 0.0f;", a);
      for (std::size_t k = 0; k < task_.motor.size(); ++k) emit_motor(w, task_.motor[k], k);
    }
    w.dedent();
    w.line("}}");
    w.blank();
  }

  void emit_motor(CodeWriter& w, const MotorSpec& c, std::size_t k) {
    const std::string y = fmt::format("y[{}]", k);
    const std::string what = fmt::format("the bound of motor channel {} (action[{}])", k, c.action);
    const std::string above = lit(c.upper, what);
    w.line("/* action[{}] += {}: {} */", c.action, y, comment_text(describe_motor(c)));
    decode_ops_.compare += 2;
    decode_ops_.add += 1;
    const bool one_sided = c.negative.empty();
    w.line("u = {};", clamp_text(y, one_sided ? "0.0f" : "-1.0f", "1.0f"));
    const std::string below = one_sided ? above : lit(-c.lower, what);
    w.line("action[{}] += {};", c.action, scaled_text(above, below, decode_ops_));
  }

  void emit_public_functions(CodeWriter& w) {
    w.line("void {}_reset({}_state *state) {{", name_, name_);
    w.indent();
    if (lstm_) {
      w.line("int j;");
      w.line("for (j = 0; j < {}_HIDDEN; ++j) state->h[j] = state->c[j] = 0.0f;", macro_);
    } else if (network_.activation_count() > 0) {
      w.line("int i;");
      w.line("for (i = 0; i < {}_ACTIVATIONS; ++i) state->a[i] = 0.0f;", macro_);
    } else {
      w.line("state->unused = 0;");
    }
    w.dedent();
    w.line("}}");
    w.blank();
    w.line("void {}_init({}_state *state) {{ {}_reset(state); }}", name_, name_, name_);
    w.blank();
    w.line("void {}_warmup({}_state *state, const float *obs) {{", name_, name_);
    w.line("  (void)state;");
    w.line("  (void)obs;");
    w.line("}}");
    w.blank();
    w.line("void {}_step({}_state *state, const float *obs, float *action) {{", name_, name_);
    w.line("  float y[{}_OUTPUTS];", macro_);
    w.line("  {}_advance(state, obs, y);", name_);
    w.line("  {}_decode(y, action);", name_);
    w.line("}}");
  }

  // ---- NAME.h ----

  std::string header_file(const ExportedController& out) const {
    CodeWriter w;
    w.line("/* {}.h - a network policy exported by `ncp export`; do not edit.", name_);
    w.line(" *");
    header_description(w, out);
    w.line(" */");
    open_header(w, macro_);
    header_macros(w);
    header_state(w, out.state_bytes);
    header_functions(w);
    close_header(w, macro_);
    return w.text();
  }

  std::string layers_text() const {
    const std::string out =
        "out " + plural(static_cast<std::size_t>(network_.outputs()), "linear output");
    if (lstm_)
      return fmt::format("lstm {}, {}", plural(static_cast<std::size_t>(hidden()), "unit"), out);
    std::string text;
    for (std::size_t l = 0; l + 1 < layers_.size(); ++l)
      text += fmt::format("{} {}, ", layers_[l].name, plural(layers_[l].rows, "tanh unit"));
    return text + out;
  }

  std::string math_functions(const OperationCounts& c) const {
    std::string text;
    for (const auto& [count, function] :
         {std::pair{c.tanh, "tanhf"}, std::pair{c.exp, "expf"}, std::pair{c.asin, "asinf"}})
      if (count > 0) text += fmt::format("{}{}", text.empty() ? "" : ", ", function);
    return text.empty() ? "nothing" : text;
  }

  void header_description(CodeWriter& w, const ExportedController& out) const {
    const std::string spec = to_string(network_.spec());
    w.line(" * Network: {} ({}: {}, {}, {})",
           comment_text(options_.circuit_source.empty() ? spec : options_.circuit_source), spec,
           plural(static_cast<std::size_t>(network_.inputs()), "input"),
           plural(static_cast<std::size_t>(network_.outputs()), "output"),
           plural(network_.parameter_count(), "weight"));
    w.line(" * Task: {} (environment {})", comment_text(options_.task_name),
           comment_text(options_.environment));
    w.line(" * Layers: {};", layers_text());
    if (lstm_) w.line(" *   gates i, f, g, o from [x; h], c = f c + i g, h = o tanh(c);");
    w.line(" *   float32 throughout, each sum in the library's order (docs/network-format.md).");
    header_mapping(w);
    w.line(" * Warm-up: none (a network has no transient to settle; {}_warmup does nothing).",
           name_);
    w.line(" *");
    w.line(" * Cost per step: {}.", to_string(out.per_step));
    w.line(" * Memory: {} bytes of state (sizeof({}_state), 32-bit float and int), no heap,",
           out.state_bytes, name_);
    w.line(" *   the weights are static const float tables; only <math.h> ({}).",
           math_functions(out.per_step));
  }

  void header_mapping(CodeWriter& w) const {
    if (raw_) {
      w.line(" * Observations: obs[] as it is is the network's input (the task maps through a");
      w.line(" *   projection: a network reads the whole observation).");
      w.line(" * Actions: action[i] = clamp(y[i], -1, 1) of the network's outputs y[].");
      return;
    }
    w.line(" * Observations (obs[i] -> network input x[k]: the value over its bound, {}):",
           task_.mapping.saturate ? "clipped to [-1, 1]" : "not clipped");
    for (std::size_t k = 0; k < task_.sensory.size(); ++k)
      w.line(" *   obs[{}] -> x[{}]: {}", task_.sensory[k].observation, k,
             comment_text(describe_sensory(task_.sensory[k])));
    w.line(" * Actions (network output y[k] clipped to [-1, 1], one-sided [0, 1], then scaled):");
    for (std::size_t k = 0; k < task_.motor.size(); ++k)
      w.line(" *   action[{}] += y[{}]: {}", task_.motor[k].action, k,
             comment_text(describe_motor(task_.motor[k])));
  }

  void header_macros(CodeWriter& w) const {
    w.line("#define {}_OBSERVATIONS {} /* length of obs[] */", macro_, sizes_.observation);
    w.line("#define {}_ACTIONS {} /* length of action[] */", macro_, sizes_.action);
    w.line("#define {}_INPUTS {} /* the network's inputs ({}) */", macro_, network_.inputs(),
           raw_ ? "the observation" : "one per sensory channel");
    w.line("#define {}_OUTPUTS {} /* its outputs ({}) */", macro_, network_.outputs(),
           raw_ ? "the actions" : "one per motor channel");
    w.line("#define {}_WEIGHTS {} /* parameters, in the order of the network file */", macro_,
           network_.parameter_count());
    if (lstm_)
      w.line("#define {}_HIDDEN {} /* LSTM units: the length of state->h and state->c */", macro_,
             hidden());
    else if (network_.activation_count() > 0)
      w.line("#define {}_ACTIVATIONS {} /* hidden units of all layers: the length of state->a */",
             macro_, network_.activation_count());
    w.line("#define {}_WARMUP_STEP 0 /* a network has no warm-up step */", macro_);
    w.blank();
  }

  void header_state(CodeWriter& w, long state_bytes) const {
    w.line("/* All the controller's mutable data; the caller owns it (static, stack or a member).");
    w.line("   Several states may step side by side: the code has no writable globals. */");
    w.line("typedef struct {}_state {{", name_);
    if (lstm_) {
      w.line("  float h[{}_HIDDEN]; /* the LSTM's output, read again by the next step */", macro_);
      w.line("  float c[{}_HIDDEN]; /* its cells (memory) */", macro_);
    } else if (network_.activation_count() > 0) {
      w.line("  float a[{}_ACTIVATIONS]; /* the last step's hidden activations, layer by layer",
             macro_);
      w.line("                               (for logging: the next step does not read them) */");
    } else {
      w.line("  int unused; /* a linear map keeps nothing, and C has no empty struct */");
    }
    w.line("}} {}_state;", name_);
    w.blank();
    w.line("/* Static memory: the state ({} bytes with 32-bit float and int). */", state_bytes);
    w.line("#define {}_STATE_BYTES (sizeof({}_state))", macro_, name_);
    if (options_.stack) {
      w.line("/* Stack use of {}_step, including what it calls except the C library's", name_);
      w.line("   functions, measured with -fstack-usage by: {}{} */",
             comment_text(options_.stack->compiler),
             options_.stack->bounded ? "" : " (the compiler reported a dynamic frame)");
      w.line("#define {}_STEP_STACK_BYTES {}", macro_, options_.stack->bytes);
    } else {
      w.line("/* Stack use of {}_step: not measured at export (build with -fstack-usage). */",
             name_);
    }
    w.blank();
  }

  void header_functions(CodeWriter& w) const {
    w.line("/* Prepares a state before its first use. */");
    w.line("void {}_init({}_state *state);", name_, name_);
    w.line("/* Starts an episode: {}. */",
           lstm_ ? "h = c = 0, the LSTM's memory cleared" : "the activations at 0");
    w.line("void {}_reset({}_state *state);", name_, name_);
    w.line("/* Does nothing: a network has no warm-up step ({}_WARMUP_STEP is 0). It is here so",
           macro_);
    w.line("   that a control loop written for an exported circuit compiles unchanged. */");
    w.line("void {}_warmup({}_state *state, const float *obs);", name_, name_);
    w.line("/* One control step: obs[{}_OBSERVATIONS] in, action[{}_ACTIONS] out. */", macro_,
           macro_);
    w.line("void {}_step({}_state *state, const float *obs, float *action);", name_, name_);
    w.blank();
  }

  const Network& network_;
  const Task& task_;
  VectorSizes sizes_;
  const ExportOptions& options_;
  bool raw_, lstm_;
  std::vector<Layer> layers_;
  std::string name_, macro_;
  OperationCounts encode_ops_, network_ops_, decode_ops_;
};

}  // namespace

ExportedController export_network_c(const Network& network, const Task& task, VectorSizes sizes,
                                    const ExportOptions& options) {
  return NetworkGenerator(network, task, sizes, options).run();
}

}  // namespace ncp
