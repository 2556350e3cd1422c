#pragma once
// The TW circuit's neurons in the original .bnn files' index order (reference/README.md),
// shared by the .bnn reader (names on import) and the generators (TW-sized circuits).
#include <array>
#include <string_view>

#include "ncp/types.hpp"

namespace ncp::detail {

struct TwNeuron {
  std::string_view name;
  Role role;
};

inline constexpr std::array<TwNeuron, 11> kTwNeurons{{{"PVD", Role::sensory},
                                                      {"PLM", Role::sensory},
                                                      {"AVA", Role::command},
                                                      {"AVD", Role::inter},
                                                      {"PVC", Role::inter},
                                                      {"AVB", Role::command},
                                                      {"AVM", Role::sensory},
                                                      {"ALM", Role::sensory},
                                                      {"DVA", Role::inter},
                                                      {"FWD", Role::motor},
                                                      {"REV", Role::motor}}};

}  // namespace ncp::detail
