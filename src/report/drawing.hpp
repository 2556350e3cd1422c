#pragma once
// What the figures (figures.cpp), the animations (animation.cpp) and the episode viewer share
// (not public API): where the wiring diagram places each neuron, how observations and actions
// are labelled, the pace of a scene, so that the gnuplot pictures and the viewer's page show
// a circuit and an episode the same way.
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "ncp/circuit.hpp"
#include "ncp/environment.hpp"
#include "ncp/task.hpp"

namespace ncp::report {

struct WiringPosition {
  double x = 0, y = 0;  // x in [0, 4]; y = 3 (sensory), 2 (inter), 1 (command), 0 (motor)
};

// Layers top to bottom: sensory, inter, command, motor; within a layer ordered by the mean
// position of the neurons they connect to in the layers above (fewer crossings). `layers`
// receives each layer's neurons in that order.
std::vector<WiringPosition> layered_layout(const Circuit& circuit,
                                           std::vector<std::vector<int>>& layers);

// "theta (obs 1) -> PLM+ / AVM-" for the observations a task maps, "x_dot (obs 2)" otherwise,
// with the names of a built-in environment ("obs 2" for one that names none). For a network
// policy (`network`) the input it feeds instead: "theta (obs 1) -> input 0" (NetworkPolicy:
// one input per sensory channel, or the whole observation on a projection task).
std::vector<std::string> observation_labels(const Task& task, int count, bool network = false);
// "action 0 <- FWD+ / REV-" likewise ("action 0 <- output 0").
std::vector<std::string> action_labels(const Task& task, int count, bool network = false);

// Seconds of simulated time per environment step of a scene, for real-time playback.
double step_seconds(Scene scene);
// The environment, if it is a built-in one (an environment written in Python is not): null
// otherwise.
std::unique_ptr<Environment> built_in_environment(std::string_view environment);

}  // namespace ncp::report
