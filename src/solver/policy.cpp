#include "ncp/policy.hpp"

namespace ncp {

Policy::Policy(const Circuit& circuit, Interface interface, SolverOptions options, bool warmup_step)
    : interface_(std::move(interface)),
      solver_(circuit, interface_.clamped_neurons(), options),
      potentials_(circuit.size()),
      scratch_(circuit.size()),
      clamp_values_(interface_.clamped_neurons().size()),
      warmup_step_(warmup_step) {
  reset();
}

void Policy::reset() {
  solver_.reset(potentials_);
  warmup_pending_ = warmup_step_;
}

void Policy::step(std::span<const double> observation, std::span<double> action) {
  interface_.encode(observation, clamp_values_);
  if (warmup_pending_) {  // its action is never used, so it is not decoded
    warmup_pending_ = false;
    solver_.advance(potentials_, clamp_values_, scratch_);
  }
  solver_.advance(potentials_, clamp_values_, scratch_);
  interface_.decode(potentials_, action);
}

}  // namespace ncp
