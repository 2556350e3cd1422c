#pragma once
// An agent's checkpoint (DIR/agent-NN/checkpoint.json): written after every evaluation,
// read back by `ncp train --resume`, never trusted (docs/guarantees.md). Not public API.
#include <string>
#include <string_view>

#include "ncp/circuit.hpp"
#include "ncp/search.hpp"
#include "ncp/task.hpp"
#include "ncp/trainable.hpp"

namespace ncp::detail {

inline constexpr int kCheckpointVersion = 2;

// The JSON text, with a checksum over its content, ending in a newline.
std::string format_checkpoint(const AgentState& state);

// The state in `text`, for agent `agent` of a run of `iterations` iterations of `task` from
// `initial`. Throws ncp::Error "SOURCE: corrupt checkpoint: what is wrong" for anything that
// is not exactly what format_checkpoint() could have written for such a run: another version,
// a checksum mismatch, a missing or mistyped field, a value out of its range.
AgentState parse_checkpoint(std::string_view text, std::string_view source, const Task& task,
                            const Trainable& initial, int agent, int iterations);

}  // namespace ncp::detail
