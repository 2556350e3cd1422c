// The distributed hooks of train(): a rollout runner that shares each estimate's episodes
// among the processes, one thread per agent, and checkpoints read on rank 0 only.
#include <fmt/format.h>
#include <mpi.h>

#include <atomic>
#include <chrono>
#include <climits>
#include <exception>
#include <optional>
#include <string>
#include <thread>
#include <type_traits>

#include "ncp/circuit_io.hpp"
#include "ncp/distributed.hpp"
#include "ncp/engine.hpp"
#include "ncp/error.hpp"

namespace ncp::distributed {
namespace {

// An EpisodeResult as it travels: fixed-width fields and no padding, so every byte sent is set.
struct WireResult {
  double training_return;
  double environment_return;
  double return_when_fell;
  std::int32_t steps;
  std::int32_t flags;  // kTerminated | kAbandoned
  std::int32_t fell_below_at;
  std::int32_t unused;  // 0: keeps the struct free of padding
};
static_assert(std::is_trivially_copyable_v<WireResult> && sizeof(WireResult) == 40);
constexpr std::int32_t kTerminated = 1, kAbandoned = 2;

WireResult to_wire(const EpisodeResult& r) {
  return {r.training_return,
          r.environment_return,
          r.return_when_fell,
          r.steps,
          (r.terminated ? kTerminated : 0) | (r.abandoned ? kAbandoned : 0),
          r.fell_below_at,
          0};
}
EpisodeResult from_wire(const WireResult& w) {
  return {w.training_return,
          w.environment_return,
          w.steps,
          (w.flags & kTerminated) != 0,
          (w.flags & kAbandoned) != 0,
          w.fell_below_at,
          w.return_when_fell};
}

// The process that runs episode i of an estimate of `n` episodes of agent `agent`. Agents
// start at different offsets, so with more processes than episodes per estimate the agents
// still keep every process busy.
int owner(int agent, std::size_t i, std::size_t n, int processes) {
  const auto slot = static_cast<std::uint64_t>(agent) * n + i;
  return static_cast<int>(slot % static_cast<std::uint64_t>(processes));
}

// Waits for a non-blocking collective without spinning a core: a dozen agent threads wait at
// once while the episodes of this process need the cores (MPI_Wait busy-polls).
void wait(MPI_Request& request) {
  for (int polls = 0;; ++polls) {
    int done = 0;
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return;
    if (polls < 64)
      std::this_thread::yield();
    else
      std::this_thread::sleep_for(std::chrono::microseconds(100));
  }
}

int checked_int(std::size_t value, const char* what) {
  if (value > static_cast<std::size_t>(INT_MAX))
    throw Error(
        fmt::format("distributed training: {} of {} bytes exceeds one MPI message", what, value));
  return static_cast<int>(value);
}

}  // namespace

struct Cluster::Impl {
  const Session& session;
  std::vector<MPI_Comm> comms;  // one per agent: collectives on one communicator from several
                                // threads would not be ordered
  std::atomic<std::uint64_t> exchanges{0}, episodes_run{0}, bytes_sent{0}, bytes_received{0};

  Impl(const Session& s, int agents) : session(s), comms(static_cast<std::size_t>(agents)) {
    for (auto& c : comms) MPI_Comm_dup(MPI_COMM_WORLD, &c);
  }
  ~Impl() {
    for (auto& c : comms) MPI_Comm_free(&c);
  }

  MPI_Comm comm(int agent) const {
    if (agent < 0 || static_cast<std::size_t>(agent) >= comms.size())
      throw Error(fmt::format("distributed training: agent {} of a cluster set up for {} agents",
                              agent, comms.size()));
    return comms[static_cast<std::size_t>(agent)];
  }

  // Each process may stop its share early under `bound`: a rejection its own episodes prove
  // holds for all of them, and the gathered results still let apply_rejection_bound() find
  // the step every process ran to.
  std::vector<EpisodeResult> run(const Evaluator& evaluator, std::span<const std::uint64_t> seeds,
                                 int agent, const RejectionBound& bound) {
    const MPI_Comm c = comm(agent);
    const int processes = session.size(), me = session.rank();
    const std::size_t n = seeds.size();
    std::vector<int> counts(static_cast<std::size_t>(processes), 0);
    std::vector<std::uint64_t> mine;
    for (std::size_t i = 0; i < n; ++i) {
      const int q = owner(agent, i, n, processes);
      ++counts[static_cast<std::size_t>(q)];
      if (q == me) mine.push_back(seeds[i]);
    }
    std::vector<WireResult> local;
    if (!mine.empty())
      for (const auto& r : evaluator.episodes(mine, best_isa(), 0, bound))
        local.push_back(to_wire(r));

    std::vector<int> byte_counts(counts.size()), byte_offsets(counts.size());
    std::size_t offset = 0;
    for (std::size_t q = 0; q < counts.size(); ++q) {
      byte_counts[q] =
          checked_int(static_cast<std::size_t>(counts[q]) * sizeof(WireResult), "a share");
      byte_offsets[q] = checked_int(offset * sizeof(WireResult), "an exchange");
      offset += static_cast<std::size_t>(counts[q]);
    }
    std::vector<WireResult> gathered(n);
    MPI_Request request = MPI_REQUEST_NULL;
    MPI_Iallgatherv(local.data(), byte_counts[static_cast<std::size_t>(me)], MPI_BYTE,
                    gathered.data(), byte_counts.data(), byte_offsets.data(), MPI_BYTE, c,
                    &request);
    wait(request);

    // gathered holds process 0's share, then process 1's, ...; each in seed order.
    std::vector<std::size_t> next(counts.size());
    for (std::size_t q = 0; q < counts.size(); ++q)
      next[q] = static_cast<std::size_t>(byte_offsets[q]) / sizeof(WireResult);
    std::vector<EpisodeResult> results(n);
    for (std::size_t i = 0; i < n; ++i)
      results[i] =
          from_wire(gathered[next[static_cast<std::size_t>(owner(agent, i, n, processes))]++]);

    ++exchanges;
    episodes_run += mine.size();
    bytes_sent += mine.size() * sizeof(WireResult);
    bytes_received += (n - mine.size()) * sizeof(WireResult);
    return results;
  }

  // Runs every agent on its own thread: an agent blocks in its exchanges until every process
  // has run its share, so all agents must be under way on every process at once (a thread
  // pool smaller than the ensemble could have the processes wait on different agents).
  void schedule(int agents, const std::function<void(int)>& body) const {
    std::vector<std::jthread> threads;
    threads.reserve(static_cast<std::size_t>(agents));
    for (int a = 0; a < agents; ++a)
      threads.emplace_back([this, &body, a] {
        try {
          body(a);
        } catch (const std::exception& e) {
          session.abort(fmt::format("agent {}: {}", a, e.what()));
        }
      });
  }

  // Rank 0 reads the checkpoint and sends it to the others, which may not share its disk.
  std::optional<std::string> checkpoint(int agent, const std::filesystem::path& file) const {
    const MPI_Comm c = comm(agent);
    std::string text;
    std::int64_t length = -1;  // no checkpoint
    if (session.rank() == 0) {
      std::error_code ec;
      if (std::filesystem::exists(file, ec)) {
        text = read_text_file(file);
        length = static_cast<std::int64_t>(text.size());
      }
    }
    broadcast(&length, 1, MPI_INT64_T, c);
    if (length < 0) return std::nullopt;
    text.resize(static_cast<std::size_t>(length));
    broadcast(text.data(), checked_int(text.size(), "a checkpoint"), MPI_CHAR, c);
    return text;
  }

  static void broadcast(void* data, int count, MPI_Datatype type, MPI_Comm c) {
    MPI_Request request = MPI_REQUEST_NULL;
    MPI_Ibcast(data, count, type, 0, c, &request);
    wait(request);
  }
};

Cluster::Cluster(const Session& session, int agents)
    : impl_(std::make_unique<Impl>(session, agents)) {}

Cluster::~Cluster() = default;

void Cluster::configure(TrainOptions& options) const {
  Impl* impl = impl_.get();
  options.runner = [impl](const Evaluator& evaluator, std::span<const std::uint64_t> seeds,
                          int agent, const RejectionBound& bound) {
    return impl->run(evaluator, seeds, agent, bound);
  };
  options.schedule_agents = [impl](int agents, const std::function<void(int)>& body) {
    impl->schedule(agents, body);
  };
  options.checkpoint_source = [impl](int agent, const std::filesystem::path& file) {
    return impl->checkpoint(agent, file);
  };
  options.write_outputs = impl->session.rank() == 0;
}

Traffic Cluster::traffic() const {
  return {impl_->exchanges.load(), impl_->episodes_run.load(), impl_->bytes_sent.load(),
          impl_->bytes_received.load()};
}

}  // namespace ncp::distributed
