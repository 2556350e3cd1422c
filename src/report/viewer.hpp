#pragma once
// The parts of the episode viewer's page (not public API; docs/viewer.md): viewer.cpp puts
// the data below and the files of src/report/viewer/ (compiled in) into one HTML page.
#include <nlohmann/json.hpp>

#include "ncp/environment.hpp"
#include "ncp/report.hpp"

namespace ncp::report {

// `value` to `digits` significant digits: what a picture needs, in fewer bytes of JSON.
double rounded(double value, int digits);

// How the scene of `env` (null: none) draws the episode of `trace`: the static shapes and,
// per step, the coordinates of what moves, so that the page only sets attributes.
nlohmann::json scene_data(const Environment* env, const Trace& trace);

// Per neuron and per synapse of `circuit` (in its order) the importance |change| /
// max |change| (neurons and synapses each among themselves), null where not analysed.
nlohmann::json importance_data(const Analysis& analysis, const Circuit& circuit);

}  // namespace ncp::report
