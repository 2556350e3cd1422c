#pragma once
// Training over several processes with MPI (docs/distributed.md). Session and Cluster exist in
// builds with NCP_WITH_MPI only (library ncp_distributed); launched_by_mpi() in every build.
//
// Every process replays every agent's search: all random draws are counter-based, so each
// process derives the same perturbations and episode seeds. Only the episode results
// (returns and step counts) travel: each process runs its share of an estimate's episodes and
// an allgather gives every process all of them, so the run is bit-identical to a
// single-process run whatever the number of processes.
#include <cstdint>
#include <cstdlib>
#include <memory>
#include <string_view>

#include "ncp/search.hpp"

namespace ncp::distributed {

// Whether this process was started by an MPI launcher (Open MPI's mpirun, MPICH's Hydra or
// Slurm's PMI): it then has peers. Reads the environment only, so it works in builds without
// MPI too (which must refuse such a start rather than run R unaware copies).
inline bool launched_by_mpi() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(name) != nullptr) return true;
  return false;
}

// MPI for the life of the object (one per process): initialised with MPI_THREAD_MULTIPLE,
// since agents exchange results from their own threads, and finalised at the end.
class Session {
 public:
  Session();  // throws ncp::Error if MPI cannot serve threads
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  // Ends every process of the job after printing `message` (a failing process must not
  // leave its peers waiting for results that never come). Checkpoints are written by
  // atomic rename, so the last one of every agent stays intact.
  [[noreturn]] void abort(std::string_view message) const;

 private:
  int rank_ = 0;
  int size_ = 1;
};

// What one process sent and received in the exchanges (for docs/distributed.md).
struct Traffic {
  std::uint64_t exchanges = 0;       // collective operations (one per estimate or evaluation)
  std::uint64_t episodes_run = 0;    // episodes this process ran
  std::uint64_t bytes_sent = 0;      // payload this process contributed
  std::uint64_t bytes_received = 0;  // payload it received from the others
};

// The per-agent communicators and the hooks that make train() distributed.
class Cluster {
 public:
  // Collective: every process must construct it with the same number of agents.
  Cluster(const Session& session, int agents);
  ~Cluster();
  Cluster(const Cluster&) = delete;
  Cluster& operator=(const Cluster&) = delete;

  // Sets the rollout runner, the agent scheduler, the checkpoint source and write_outputs
  // (rank 0 writes). `options` then refers to this object, which must outlive train().
  void configure(TrainOptions& options) const;
  Traffic traffic() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ncp::distributed
