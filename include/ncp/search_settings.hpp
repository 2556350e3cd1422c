#pragma once
// Settings of the search-based trainer (search.md): plain data, read from a task's [search].
#include <array>
#include <cstdint>
#include <optional>
#include <string_view>

#include "ncp/types.hpp"

namespace ncp {

// How the perturbation of one parameter kind evolves (search.md table).
struct KindSchedule {
  double std_low;  // per-iteration std ~ U(std_low, std_high)
  double std_high;
  int start;  // n_kind at the start
  int floor;  // lower limit after accepted steps
  int cap;    // upper limit after stalls
  // The value n_kind takes when a stall would raise it past `cap`; -1: it stays at `cap`.
  // The mountain-car script sets the weight count back to 12 instead of holding it at 16.
  int over_cap = -1;
};

struct SymmetryBreaking {
  int count;  // samples of this kind added once before the search
  double std;
};

// The search an agent runs (docs/training.md "Methods").
enum class SearchMethod {
  // Algorithm 1 exactly as the original code runs it: strict improvement, one run per agent.
  paper,
  // Algorithm 1 plus neutral moves (ties accepted), restarts of a run that has stopped
  // improving before it solved the task, and the best evaluated parameters kept as the result.
  restarts,
};
std::string_view to_string(SearchMethod method);
std::optional<SearchMethod> search_method_from_string(std::string_view name);

struct SearchSettings {
  SearchMethod method = SearchMethod::restarts;
  int iterations = 50000;
  int agents = 12;
  int stall_limit = 50;     // M: re-evaluate after this many iterations without improvement
  bool reevaluate = true;   // re-estimate theta after a stall (pointless on deterministic tasks)
  int eval_interval = 250;  // log a fresh evaluation of the current theta this often
  int eval_episodes = 50;
  // restarts: while no evaluation has reached the success threshold, a run whose best
  // evaluation rose by less than restart_min_gain times its distance to the threshold over
  // the last restart_patience iterations starts again from fresh symmetry breaking, unless
  // fewer than restart_patience iterations of the budget (`iterations`) are left.
  int restart_patience = 2500;
  double restart_min_gain = 0.1;
  // restarts: each restart of an agent makes the next run's window this many times as long
  // (restart_patience x growth^restarts iterations, a geometric schedule as IPOP's: a run that
  // needs long to climb gets the time once the short runs have failed). 1: every window is
  // restart_patience.
  double restart_patience_growth = 1;
  bool grows_patience() const {
    return method == SearchMethod::restarts && restart_patience_growth != 1;
  }
  int patience_after(int restarts) const;
  // restarts: a new run starts from the agent's best evaluated parameters so far (its result
  // until then) with the symmetry breaking added on top as a kick, instead of from the task's
  // untrained circuit: an iterated local search that keeps what the stalled runs found.
  bool restart_from_elite = false;
  // restarts, circuits: once the current theta's objective estimate is at least
  // refine_objective, every kind's perturbation std is scaled by refine_std_scale (finer steps
  // near the threshold, where parking-4dof's runs crawl along a narrow ridge). 1: off.
  double refine_objective = std::numeric_limits<double>::infinity();
  double refine_std_scale = 1;
  bool refines() const { return method == SearchMethod::restarts && refine_std_scale != 1; }
  // restarts, circuits: a success rule (Rechenberg's, in the form of Kern et al. 2004) scales
  // every kind's perturbation std: by exp(1/4) after an accepted candidate and by
  // exp(-p / (1 - p) / 4) after a rejected one, p = step_success_rate, within
  // [step_scale_min, step_scale_max], from 1 at the start of every run; so steps grow while more
  // than a fraction p of the candidates are accepted and shrink while fewer are. 0: off.
  double step_success_rate = 0;
  double step_scale_min = 0.25;
  double step_scale_max = 4;
  bool adapts_steps() const { return method == SearchMethod::restarts && step_success_rate > 0; }
  // restarts: N and k of the search's objective estimates instead of the task's
  // objective.rollouts and filter, which `paper` and every evaluation keep (Task::
  // search_objective). 0 and 0: the objective's.
  int estimate_rollouts = 0;
  int estimate_filter = 0;
  bool sizes_estimates() const { return method == SearchMethod::restarts && estimate_rollouts > 0; }
  // restarts: an agent stops as soon as an evaluation reaches the success threshold and its
  // check on confirm_episodes more episodes is two standard errors above it, with that theta
  // the elite (the result), its budget unspent; off: every agent runs its whole budget, as the
  // paper's.
  bool stop_when_solved = false;
  // Stop a candidate's episodes once those ended prove that it will be rejected (its estimate
  // is then not known: the running means over training skip it). Circuits and every
  // evaluation are exactly those of a run without it; fewer environment steps are run. Unset:
  // on for "restarts", off for "paper" (whose Table 2 average needs every estimate).
  std::optional<bool> early_rejection;
  bool rejects_early() const { return early_rejection.value_or(method == SearchMethod::restarts); }
  // Common random numbers (PEGASUS): score every candidate on the same episode seeds as the
  // current theta's estimate, drawing a new set (and re-estimating theta on it) once a set
  // served more than stall_limit iterations, instead of fresh seeds per estimate. Unset: on
  // for "restarts", off for "paper" (Algorithm 1 draws fresh seeds for every estimate).
  std::optional<bool> common_seeds;
  bool uses_common_seeds() const { return common_seeds.value_or(method == SearchMethod::restarts); }
  // Whether `ncp train --lane-sharing auto` lets the agents' rollouts share SIMD blocks (the
  // results are the same; a choice of speed, measured per task). Unset: when an estimate's
  // rollouts fill at most half a block.
  std::optional<bool> lane_sharing;
  // restarts: an evaluation that reaches the success threshold is checked on this many more
  // fresh episodes, and the agent's result is the theta with the best such check (the
  // evaluation alone saturates: every theta that holds the pendulum for 50 episodes scores
  // 1000). 0: no check. Unset: the task's success.episodes for "restarts", 0 for "paper".
  std::optional<int> confirm_episodes;
  int confirmation_episodes(int success_episodes) const {
    return confirm_episodes.value_or(method == SearchMethod::restarts ? success_episodes : 0);
  }
  bool perturb_clamped_neurons = true;  // the original perturbs sensory neurons' parameters too
  // A task's learned projection (its [projection]): every iteration N(0, projection_std) is
  // added to every entry, and a run whose circuit brought none starts from entries drawn from
  // N(0, projection_initial_std) (the original's HalfCheetah: 1 and 1).
  double projection_std = 1.0;
  double projection_initial_std = 1.0;
  // A network policy (ncp/network.hpp; the original's baseline search, not Algorithm 1's
  // schedule): every iteration N(0, noise^2) is added to every weight; noise starts at
  // network_noise_start, halves when a candidate is accepted (not below network_noise_floor)
  // and grows 5x after a stall (not above network_noise_cap). A run starts from zero weights
  // plus N(0, network_initial_std^2) on each (the original's MLP: noise 0.01).
  double network_noise_start = 0.1;
  double network_noise_floor = 0.01;
  double network_noise_cap = 1.0;
  double network_initial_std = 0.01;
  // Indexed by ParameterKind: weight, sigma, vleak, gleak, cm.
  std::array<KindSchedule, kScheduledKinds> schedule{{{0.01, 0.4, 4, 4, 12},
                                                      {0.01, 0.05, 3, 3, 8},
                                                      {0.1, 3.0, 2, 2, 6},
                                                      {0.05, 0.5, 2, 2, 6},
                                                      {0.01, 0.1, 2, 2, 4}}};
  std::array<SymmetryBreaking, kScheduledKinds> symmetry_breaking{
      {{15, 0.5}, {10, 0.2}, {8, 8.0}, {8, 0.2}, {10, 0.1}}};
};

}  // namespace ncp
