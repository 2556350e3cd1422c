// The reader of network policy files (docs/network-format.md): any input is either a valid
// network that round-trips bit for bit and steps to finite outputs, or one clear line naming
// the input.
#include <cmath>
#include <vector>

#include "fuzz_support.hpp"
#include "ncp/network.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ncp;
  Network network;
  try {
    network = parse_network(fuzz::as_text(data, size), "fuzz.json");
  } catch (const Error& e) {
    fuzz::check_rejection(e, {"fuzz.json:"});
    return 0;
  }
  fuzz::note("accepted");
  const Network back = parse_network(network_text(network), "round-trip.json");
  fuzz::check(back.spec() == network.spec() && back.inputs() == network.inputs() &&
                  back.outputs() == network.outputs(),
              "the network's shape must round-trip");
  fuzz::check(fuzz::same_bits(back.parameters(), network.parameters()),
              "the weights must round-trip bit for bit");
  if (network.parameter_count() > 100000) return 0;  // stepping huge networks is slow, not wrong
  NetworkRunner runner(network);
  std::vector<double> input(static_cast<std::size_t>(network.inputs()), 0.5);
  std::vector<double> output(static_cast<std::size_t>(network.outputs()));
  for (int step = 0; step < 3; ++step) {
    runner.step(input, output);
    for (const double y : output)
      fuzz::check(std::isfinite(y), "a network of bounded weights must step to finite outputs");
  }
  return 0;
}
