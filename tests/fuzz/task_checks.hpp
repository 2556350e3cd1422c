#pragma once
// What every accepted task satisfies (docs/task-format.md "Ranges"), for the task harnesses.
#include <cmath>
#include <string>

#include "fuzz_support.hpp"
#include "ncp/solver.hpp"
#include "ncp/task.hpp"

namespace ncp::fuzz {

inline void check_finite(double v, const char* what) {
  check(std::isfinite(v), "an accepted task has a non-finite value", what);
}

inline void check_task(const Task& t) {
  check(t.horizon >= 1, "horizon");
  check_finite(t.solver.dt, "model.dt");
  check(t.solver.dt > 0, "model.dt must be positive");
  check(t.solver.unfolds >= 1 && t.solver.unfolds <= kMaxUnfolds, "model.unfolds");
  check_finite(t.mapping.motor_v_lo, "model.motor_v_lo");
  check_finite(t.mapping.motor_v_hi, "model.motor_v_hi");
  check(t.mapping.motor_v_lo < t.mapping.motor_v_hi, "motor_v_lo < motor_v_hi");
  check(!t.sensory.empty() && !t.motor.empty(), "sensory and motor entries");
  for (const auto& s : t.sensory) {
    check_finite(s.lower, "sensory.lower");
    check_finite(s.upper, "sensory.upper");
    check(s.lower < 0 && s.upper > 0, "sensory bounds");
    check(s.observation >= 0 && !s.positive.empty(), "sensory observation and neuron");
  }
  for (const auto& m : t.motor) {
    check_finite(m.lower, "motor.lower");
    check_finite(m.upper, "motor.upper");
    check(m.lower < 0 && m.upper > 0, "motor bounds");
    check(m.action >= 0 && !m.positive.empty(), "motor action and neuron");
  }
  check_finite(t.shaping.scale, "shaping.scale");
  check(t.shaping.observation >= 0 && t.shaping.action >= 0, "shaping indices");
  check(t.objective.filter >= 1 && t.objective.filter <= t.objective.rollouts, "objective");
  const auto& s = t.search;
  check(s.iterations >= 0 && s.agents >= 1 && s.stall_limit >= 1 && s.eval_interval >= 1 &&
            s.eval_episodes >= 1 && s.restart_patience >= 1,
        "search counts");
  check_finite(s.restart_min_gain, "search.restart_min_gain");
  check(s.restart_min_gain >= 0 && s.restart_min_gain <= 1, "search.restart_min_gain range");
  for (int k = 0; k < kScheduledKinds; ++k) {
    const auto& sched = s.schedule[k];
    check_finite(sched.std_low, "search.KIND.std_low");
    check_finite(sched.std_high, "search.KIND.std_high");
    check(sched.std_low >= 0 && sched.std_low <= sched.std_high, "std_low <= std_high");
    check(sched.floor <= sched.start && sched.start <= sched.cap, "floor <= start <= cap");
    check_finite(s.symmetry_breaking[k].std, "search.KIND.symmetry_std");
    check(s.symmetry_breaking[k].std >= 0 && s.symmetry_breaking[k].count >= 0, "symmetry");
  }
  check_finite(t.success.threshold, "success.threshold");
  check(t.success.episodes >= 1, "success.episodes");
  for (const auto& trap : t.success.traps) {
    check_finite(trap.mean, "success.trap.mean");
    check_finite(trap.tolerance, "success.trap.tolerance");
    check(trap.tolerance >= 0, "success.trap.tolerance >= 0");
  }
}

}  // namespace ncp::fuzz
