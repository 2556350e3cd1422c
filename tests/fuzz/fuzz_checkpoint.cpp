// The checkpoint reader of `ncp train --resume` (src/search/checkpoint.cpp), for agent 0 of a
// 500-iteration run of the built-in mountaincar-gym task. Most mutations break the checksum,
// so when the first byte is odd the harness recomputes it first (as a forger would), to reach
// the validation behind it. Any input is either a state in range that round-trips bit for bit
// through the writer, or one clear line naming the file.
#include <nlohmann/json.hpp>

#include "fuzz_support.hpp"
#include "ncp/task.hpp"
#include "search/checkpoint.hpp"

namespace {

constexpr int kIterations = 500;
constexpr const char* kSource = "agent-00/checkpoint.json";

std::string forged(std::string_view text) {
  auto j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_discarded() || !j.is_object()) return std::string(text);
  j.erase("checksum");
  std::uint64_t hash = 0xcbf29ce484222325ULL;
  for (const unsigned char c : j.dump()) hash = (hash ^ c) * 0x100000001b3ULL;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  j["checksum"] = hex;
  return j.dump();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ncp;
  static const Task task = load_task("mountaincar-gym");
  static const Circuit circuit = load_task_circuit(task);
  if (size == 0) return 0;
  const auto raw = fuzz::as_text(data + 1, size - 1);
  const std::string text = data[0] % 2 ? forged(raw) : std::string(raw);
  AgentState state;
  try {
    state = detail::parse_checkpoint(text, kSource, task, circuit, 0, kIterations);
  } catch (const Error& e) {
    fuzz::check_rejection(e, {"agent-00/checkpoint.json: corrupt checkpoint: "});
    return 0;
  }
  fuzz::note("accepted");
  const auto layout = circuit.parameter_layout();
  fuzz::check(state.agent == 0 && state.iteration >= 0 && state.iteration <= kIterations,
              "agent or iteration out of range");
  fuzz::check(state.theta.size() == layout.size(), "theta of the wrong size");
  for (std::size_t i = 0; i < layout.size(); ++i)
    fuzz::check(layout[i].bounds.contains(state.theta[i]), "theta out of bounds");
  for (int k = 0; k < kScheduledKinds; ++k)
    fuzz::check(state.counts[k] >= 0 && state.counts[k] <= std::max(task.search.schedule[k].cap,
                                                                    task.search.schedule[k].start),
                "counts out of range");
  const auto& w = state.random.words;
  fuzz::check((w[0] | w[1] | w[2] | w[3]) != 0, "an all-zero random state");
  const auto written = detail::format_checkpoint(state);
  AgentState back;
  try {
    back = detail::parse_checkpoint(written, "round-trip.json", task, circuit, 0, kIterations);
  } catch (const Error& e) {
    fuzz::fail("a checkpoint ncp wrote cannot be read back", e.what());
  }
  fuzz::check(detail::format_checkpoint(back) == written, "the checkpoint round trip changed it",
              written);
  fuzz::check(fuzz::same_bits(back.theta, state.theta) && back.counts == state.counts,
              "the checkpoint round trip changed theta or counts", written);
  return 0;
}
