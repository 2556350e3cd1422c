#include "search/shared_batches.hpp"

#include <exception>
#include <thread>

namespace ncp::detail {

namespace {
// More agents than this run as before, a pool of threads taking them one after the other.
constexpr int kMaxSharingAgents = 256;
}  // namespace

bool shares_batches(const Task& task, const Trainable& initial, const TrainOptions& options,
                    int agents, int threads, Isa isa) {
  const bool possible = !initial.is_network() && task.solver.precision == Precision::float32 &&
                        agents > threads && agents <= kMaxSharingAgents && !options.runner &&
                        !options.schedule_agents;
  switch (options.lane_sharing) {
    case LaneSharing::never:
      return false;
    case LaneSharing::always:
      return possible;
    case LaneSharing::automatic:
      // Measured (docs/performance.md): parking (one rollout per estimate) 1.5x faster on 2
      // threads; with 20 rollouts, which fill 62 % of their blocks already, 1.2x on the Gym
      // mountain car (which says so) and 0.86-0.99x where MuJoCo or Box2D dominates.
      return possible && task.search.lane_sharing.value_or(2 * task.search_objective().rollouts <=
                                                           block_lanes(isa, Precision::float32));
  }
  return false;
}

namespace {
// Three quarters of the agents' episodes at once over the workers, in whole SIMD blocks.
int server_lanes(int agents, int threads, Isa isa, int rollouts) {
  const int block = block_lanes(isa, Precision::float32);
  const long wanted = 3L * agents * rollouts / (4L * std::max(1, threads));
  return static_cast<int>(std::max<long>(block, wanted / block * block));
}
}  // namespace

SharedBatches::SharedBatches(int agents, int threads, Isa isa, int rollouts)
    : server_(threads, isa, server_lanes(agents, threads, isa, rollouts)),
      seconds_(static_cast<std::size_t>(agents), 0.0),
      computing_since_(static_cast<std::size_t>(agents), Clock::now()) {}

RolloutRunner SharedBatches::runner() {
  return [this](const Evaluator& evaluator, std::span<const std::uint64_t> seeds, int agent,
                const RejectionBound& bound) {
    count_own_time(agent);
    double served = 0;
    auto results = server_.run({&evaluator, seeds, bound}, &served);
    seconds_[static_cast<std::size_t>(agent)] += served;
    computing_since_[static_cast<std::size_t>(agent)] = Clock::now();
    return results;
  };
}

AgentScheduler SharedBatches::scheduler() {
  return [this](int agents, const std::function<void(int)>& body) {
    std::vector<std::exception_ptr> failures(static_cast<std::size_t>(agents));
    const auto agent = [&](int a) {
      computing_since_[static_cast<std::size_t>(a)] = Clock::now();
      try {
        body(a);
      } catch (...) {
        failures[static_cast<std::size_t>(a)] = std::current_exception();
      }
    };
    std::vector<std::thread> threads;
    for (int a = 1; a < agents; ++a) threads.emplace_back(agent, a);
    // Agent 0 on the calling thread: a caller that can only see signals on its own thread
    // (Python's Ctrl-C, checked in the progress callback) keeps seeing them.
    agent(0);
    for (auto& t : threads) t.join();
    for (const auto& f : failures)
      if (f) std::rethrow_exception(f);
  };
}

void SharedBatches::count_own_time(int agent) {
  auto& since = computing_since_[static_cast<std::size_t>(agent)];
  const auto now = Clock::now();
  seconds_[static_cast<std::size_t>(agent)] += std::chrono::duration<double>(now - since).count();
  since = now;
}

double SharedBatches::seconds(int agent) {
  count_own_time(agent);
  return seconds_[static_cast<std::size_t>(agent)];
}

}  // namespace ncp::detail
