#pragma once
// Export of a circuit or baseline network policy as dependency-free C99 (float32, no heap, no
// global mutable state) for real-time controllers: docs/deploy.md.
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "ncp/interface.hpp"
#include "ncp/model.hpp"
#include "ncp/network.hpp"
#include "ncp/types.hpp"

namespace ncp {

struct Task;  // ncp/task.hpp

// Floating-point operations of one controller step, counted while the code is generated.
struct OperationCounts {
  long exp = 0;   // expf calls (one per chemical synapse per solver step)
  long asin = 0;  // asinf calls (arcsin sensory transforms)
  long multiply = 0;
  long add = 0;  // additions and subtractions
  long divide = 0;
  long compare = 0;  // comparisons (sign of an input, clamps)
  long tanh = 0;     // tanhf calls (a network's tanh units and LSTM cells); last: aggregates
                     // that initialise the fields above by position stay valid
};
inline OperationCounts operator*(OperationCounts c, long k) {
  return {c.exp * k,    c.asin * k,    c.multiply * k, c.add * k,
          c.divide * k, c.compare * k, c.tanh * k};
}
inline OperationCounts operator+(OperationCounts a, const OperationCounts& b) {
  return {a.exp + b.exp,       a.asin + b.asin,       a.multiply + b.multiply, a.add + b.add,
          a.divide + b.divide, a.compare + b.compare, a.tanh + b.tanh};
}
// "210 exp, 0 asin, 0 tanh, 446 multiplies, 1006 adds, 280 divides, 6 comparisons": what
// `ncp export` prints and the generated headers say.
std::string to_string(const OperationCounts& counts);

// What -fstack-usage reported for NAME_step and what it calls (excluding the C library).
struct StackUsage {
  long bytes = 0;
  bool bounded = true;   // false if the compiler reported a dynamic, unbounded frame
  std::string compiler;  // the command it was measured with
};

struct ExportOptions {
  std::string name;                 // C identifier prefixing every exported symbol
  bool warmup_step = false;         // a task's model.warmup_step: the controller does it too
  std::string circuit_source;       // provenance comments: where the circuit (network) came from,
  std::string task_name;            // the task
  std::string environment;          // and its environment
  std::optional<StackUsage> stack;  // written into the header when known
};

struct ExportedController {
  std::string name;
  std::string header;        // NAME.h
  std::string source;        // NAME.c
  OperationCounts per_step;  // one ordinary step
  OperationCounts warmup;    // the extra work of the warm-up on the first step after reset
  long state_bytes = 0;      // sizeof(NAME_state) on targets with 32-bit float and int
};

// Generates the C code of a policy: the model (circuit, clamped neurons, solver options) and
// the mapping (`interface`, as built by make_interface, with the model's clamped neurons).
// Throws ncp::Error for a bad name, a mismatched mapping or a non-finite parameter.
ExportedController export_c(const Model& model, const Interface& interface,
                            const ExportOptions& options);

// Generates the C code of a baseline network policy: the network's step (network.hpp) and the
// task's mapping as NetworkPolicy applies it (ncp/trainable.hpp), for a task's environment of
// `sizes`. options.warmup_step is ignored: a network has no warm-up step. Throws ncp::Error
// for a bad name or a network whose sizes are not the task's.
ExportedController export_network_c(const Network& network, const Task& task, VectorSizes sizes,
                                    const ExportOptions& options);

// A valid export name from a task name: "mountaincar-gym" -> "mountaincar_gym".
std::string default_export_name(std::string_view task_name);
// Throws ncp::Error unless `name` is a C identifier that is neither reserved nor a keyword.
void check_export_name(std::string_view name);

// Compiles the generated source with `compiler` (a shell command prefix such as "cc -O2" or
// "arm-none-eabi-gcc -mcpu=cortex-m4 -O2") and -fstack-usage in a temporary directory.
// Returns nothing and fills `diagnostics` when the compiler fails or reports nothing.
std::optional<StackUsage> measure_step_stack(const ExportedController& code,
                                             const std::string& compiler, std::string& diagnostics);

// Writes DIR/NAME.h and DIR/NAME.c (creating DIR); returns the two paths.
std::pair<std::filesystem::path, std::filesystem::path> write_exported(
    const ExportedController& code, const std::filesystem::path& dir);

}  // namespace ncp
