// A task's mapping onto a circuit: the channels' neuron names resolved (or, in a generated
// wiring, channels assigned in index order) and the projection checked against the task's.
#include <fmt/format.h>

#include <string>
#include <tuple>
#include <vector>

#include "ncp/error.hpp"
#include "ncp/task.hpp"

namespace ncp {

namespace {

std::string shape_text(const Matrix& m) {
  return m.empty() && m.rows == 0 ? std::string("none") : fmt::format("{} x {}", m.rows, m.cols);
}

// The circuit carries the projection the task maps through, of its shape, and no other.
void check_circuit_projection(const Task& task, const Circuit& circuit, VectorSizes sizes) {
  const Projection want = projection_shape(task, sizes);
  const Projection& have = circuit.projection();
  if (!task.projection.used() && !have.empty())
    throw Error(fmt::format(
        "task {}: the circuit has a projection (input {}, output {}), but the task maps its "
        "channels directly",
        task.name, shape_text(have.input), shape_text(have.output)));
  if (task.projection.used() && have.empty())
    throw Error(fmt::format(
        "task {}: the task maps through a projection (input {}, output {}) that the circuit "
        "does not have: train one (ncp train draws it), or load a circuit that carries it (a "
        ".ncp 'projection' section, or a .projection file beside a .bnn)",
        task.name, shape_text(want.input), shape_text(want.output)));
  for (const auto& [w, h, which] : {std::tuple{&want.input, &have.input, "input"},
                                    std::tuple{&want.output, &have.output, "output"}})
    if (w->rows != h->rows || w->cols != h->cols)
      throw Error(fmt::format("task {}: the {} projection must be {}, the circuit's is {}",
                              task.name, which, shape_text(*w), shape_text(*h)));
}

// The neurons of a task's channels: by name; or, in a circuit that has none of the task's
// neuron names (a generated wiring, docs/wiring.md), its sensory and motor neurons in index
// order, a pair per two-sided channel.
class ChannelNeurons {
 public:
  ChannelNeurons(const Task& task, const Circuit& circuit) : task_(task), circuit_(circuit) {
    by_position_ = true;
    const auto known = [&](const std::string& n) { return !n.empty() && circuit.find(n); };
    for (const auto& c : task.sensory) by_position_ &= !known(c.positive) && !known(c.negative);
    for (const auto& c : task.motor) by_position_ &= !known(c.positive) && !known(c.negative);
    sensory_ = circuit.neurons_with_role(Role::sensory);
    motor_ = circuit.neurons_with_role(Role::motor);
  }

  int sensory(const std::string& name) { return pick(name, sensory_, next_sensory_); }
  int motor(const std::string& name) { return pick(name, motor_, next_motor_); }

 private:
  int pick(const std::string& name, const std::vector<int>& in_order, std::size_t& next) {
    if (name.empty()) return -1;
    if (!by_position_) return by_name(name);
    if (next < in_order.size()) return in_order[next++];
    throw Error(fmt::format(
        "task {}: the circuit has none of the task's neuron names, so its channels go onto its "
        "sensory and motor neurons in order, and it has too few: the task needs {} sensory and "
        "{} motor neurons, the circuit has {} and {}",
        task_.name, needed(true), needed(false), sensory_.size(), motor_.size()));
  }

  int by_name(const std::string& name) const {
    if (auto i = circuit_.find(name)) return *i;
    std::string names;
    for (const auto& n : circuit_.neurons()) names += (names.empty() ? "" : ", ") + n.name;
    throw Error(fmt::format("task {}: the circuit has no neuron '{}' (it has {})", task_.name, name,
                            names));
  }

  int needed(bool sensory) const {
    int count = 0;
    const auto add = [&](const auto& channels) {
      for (const auto& c : channels) count += c.negative.empty() ? 1 : 2;
    };
    if (sensory)
      add(task_.sensory);
    else
      add(task_.motor);
    return count;
  }

  const Task& task_;
  const Circuit& circuit_;
  bool by_position_;
  std::vector<int> sensory_, motor_;
  std::size_t next_sensory_ = 0, next_motor_ = 0;
};

}  // namespace

Interface make_interface(const Task& task, const Circuit& circuit, VectorSizes sizes) {
  ChannelNeurons neurons(task, circuit);
  std::vector<SensoryChannel> sensory;
  for (const auto& s : task.sensory) {
    SensoryChannel c;
    c.observation = s.observation;
    c.projected = s.projected;
    c.transform = s.transform;
    c.positive = neurons.sensory(s.positive);
    c.negative = neurons.sensory(s.negative);
    c.lower = s.lower;
    c.upper = s.upper;
    sensory.push_back(c);
  }
  std::vector<MotorChannel> motor;
  for (const auto& m : task.motor)
    motor.push_back(
        {m.action, neurons.motor(m.positive), neurons.motor(m.negative), m.lower, m.upper});
  check_circuit_projection(task, circuit, sizes);
  try {
    return Interface(std::move(sensory), std::move(motor), task.mapping, sizes.observation,
                     sizes.action, circuit.projection());
  } catch (const Error& e) {
    throw Error(fmt::format("task {}: {}", task.name, e.what()));
  }
}

Policy make_policy(const Task& task, const Circuit& circuit, VectorSizes sizes) {
  return Policy(circuit, make_interface(task, circuit, sizes), task.solver, task.warmup_step);
}

Projection projection_shape(const Task& task, VectorSizes sizes) {
  Projection p;
  if (task.projection.inputs > 0) p.input = {sizes.observation, task.projection.inputs, {}};
  if (task.projection.outputs > 0) p.output = {task.projection.outputs, sizes.action, {}};
  return p;
}

Circuit with_task_projection(const Task& task, const Circuit& circuit, VectorSizes sizes) {
  if (!task.projection.used() || !circuit.projection().empty()) return circuit;
  Projection p = projection_shape(task, sizes);
  for (Matrix* m : {&p.input, &p.output})
    m->values.assign(static_cast<std::size_t>(m->rows) * m->cols, 0.0);
  Circuit out = circuit;
  out.set_projection(std::move(p));
  return out;
}

}  // namespace ncp
