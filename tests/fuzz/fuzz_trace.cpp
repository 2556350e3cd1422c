// The episode trace reader (`ncp plot activity --trace`, src/report/trace.cpp): any input is
// either a consistent trace of finite values that round-trips bit for bit through the writer,
// or one clear line naming the input.
#include "fuzz_support.hpp"
#include "ncp/report.hpp"

namespace {

void check_trace(const ncp::report::Trace& t) {
  using ncp::fuzz::check;
  check(t.observation_size > 0 && t.action_size > 0 && !t.neuron_names.empty(), "trace layout");
  const auto n = static_cast<std::size_t>(t.size());
  check(n > 0, "an accepted trace has no steps");
  check(t.observations.size() == n && t.actions.size() == n && t.potentials.size() == n &&
            t.rewards.size() == n && t.training_rewards.size() == n,
        "trace columns of different lengths");
  for (std::size_t i = 0; i < n; ++i) {
    check(t.steps[i] >= 0, "a negative step");
    check(t.observations[i].size() == static_cast<std::size_t>(t.observation_size) &&
              t.actions[i].size() == static_cast<std::size_t>(t.action_size) &&
              t.potentials[i].size() == t.neuron_names.size(),
          "a trace row of the wrong width");
    const auto finite = [](const std::vector<double>& v) {
      for (const double x : v)
        if (!std::isfinite(x)) return false;
      return true;
    };
    check(finite(t.observations[i]) && finite(t.actions[i]) && finite(t.potentials[i]) &&
              std::isfinite(t.rewards[i]) && std::isfinite(t.training_rewards[i]),
          "a non-finite value in an accepted trace");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ncp;
  report::Trace trace;
  try {
    trace = report::parse_trace(fuzz::as_text(data, size), "fuzz.csv");
  } catch (const Error& e) {
    fuzz::check_rejection(e, {"fuzz.csv:"});
    return 0;
  }
  fuzz::note("accepted");
  check_trace(trace);
  const auto text = report::format_trace(trace);
  report::Trace back;
  try {
    back = report::parse_trace(text, "round-trip.csv");
  } catch (const Error& e) {
    fuzz::fail("a trace ncp wrote cannot be read back", std::string(e.what()) + "\n" + text);
  }
  fuzz::check(report::format_trace(back) == text, "the trace round trip changed the text", text);
  fuzz::check(back.neuron_names == trace.neuron_names && back.steps == trace.steps,
              "the trace round trip changed names or steps", text);
  for (int i = 0; i < trace.size(); ++i)
    fuzz::check(fuzz::same_bits(trace.observations[i], back.observations[i]) &&
                    fuzz::same_bits(trace.actions[i], back.actions[i]) &&
                    fuzz::same_bits(trace.potentials[i], back.potentials[i]) &&
                    fuzz::same_bits(trace.rewards[i], back.rewards[i]) &&
                    fuzz::same_bits(trace.training_rewards[i], back.training_rewards[i]),
                "the trace round trip changed a value", text);
  return 0;
}
