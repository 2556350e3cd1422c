// The reader of the original `.bnn` circuit format: any input is either a valid circuit that
// round-trips bit for bit through .bnn and .ncp, or one clear line naming the input.
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace ncp;
  Circuit circuit;
  try {
    circuit = parse_bnn(fuzz::as_text(data, size), "fuzz.bnn");
  } catch (const Error& e) {
    fuzz::check_rejection(e, {"fuzz.bnn:"});
    return 0;
  }
  fuzz::note("accepted");
  fuzz::check_circuit(circuit);
  if (circuit.size() <= fuzz::kRoundTripNeurons) {
    fuzz::check_bnn_round_trip(circuit);
    fuzz::check_ncp_round_trip(circuit);
  }
  return 0;
}
