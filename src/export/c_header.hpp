#pragma once
// NAME.h of `ncp export`: the controller's interface, constants and the figures that describe
// it (cost per step, memory, the mapping); and the channel descriptions the code also uses.
#include <cstddef>
#include <string>
#include <string_view>

#include "ncp/circuit.hpp"
#include "ncp/export.hpp"
#include "ncp/interface.hpp"
#include "ncp/model.hpp"

namespace ncp::detail {

// What the header states; references valid during controller_header().
struct HeaderFacts {
  const std::string& name;   // C identifier prefix
  const std::string& macro;  // the same in upper case
  const Model& model;
  const Interface& interface;
  const ExportOptions& options;
  OperationCounts per_step, warmup;
  long state_bytes;
};
std::string controller_header(const HeaderFacts& facts);

std::string upper(std::string_view text);
// "PLM (x >= 0, x_max 1) / AVM (x < 0, x_min -1)" and "1 * act(DB) + -1 * act(VB)" style.
std::string describe_channel(const Circuit& circuit, const SensoryChannel& channel);
std::string describe_channel(const Circuit& circuit, const MotorChannel& channel);
// What a channel reads and writes: "obs[1]" or "(obs @ input projection)[0]"; "action[0]" or
// "action[] via output projection row 0".
std::string channel_source(const SensoryChannel& channel);
std::string channel_target(const Interface& interface, const MotorChannel& channel);

}  // namespace ncp::detail
