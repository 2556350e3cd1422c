#pragma once
// Internal: the agents of an ensemble stepped side by side, their rollouts in shared SIMD
// blocks (an EpisodeServer; each lane with its own agent's circuit).
#include <chrono>
#include <vector>

#include "ncp/engine.hpp"
#include "ncp/rollout.hpp"
#include "ncp/search.hpp"

namespace ncp::detail {

// Every agent runs on a thread of its own (scheduler()); its RolloutRunner (runner()) hands
// its episodes to an EpisodeServer with one worker per thread the run may use, whose batches
// mix the agents' rollouts. Each agent's episodes are those it would run alone, so the results
// do not depend on this, only how many SIMD lanes are busy does. The agents' computing
// between their requests is cheap next to the episodes, so threads that mostly wait cost
// nothing.
class SharedBatches {
 public:
  // `rollouts`: of an objective estimate, so that the workers' lanes can be fewer than all
  // agents' at once (a backlog keeps their blocks full).
  SharedBatches(int agents, int threads, Isa isa, int rollouts);
  RolloutRunner runner();
  AgentScheduler scheduler();
  // The seconds spent on `agent` so far: its own computing, and of each batch the part its
  // lanes took (what its clock would show were it alone). Called from the agent's thread.
  double seconds(int agent);

 private:
  using Clock = std::chrono::steady_clock;
  void count_own_time(int agent);

  EpisodeServer server_;
  // Per agent, used on the agent's thread only.
  std::vector<double> seconds_;
  std::vector<Clock::time_point> computing_since_;
};

// Whether train() steps its agents this way (TrainOptions::lane_sharing): possible for
// circuits in float32 (the per-lane kernels), more agents than threads (otherwise each has a
// thread to itself) and no runner or scheduler of a caller's (a distributed run).
bool shares_batches(const Task& task, const Trainable& initial, const TrainOptions& options,
                    int agents, int threads, Isa isa);

}  // namespace ncp::detail
