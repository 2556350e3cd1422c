// MPI initialisation and the job-wide abort.
#include <fmt/format.h>
#include <mpi.h>

#include <cstdio>
#include <cstdlib>

#include "ncp/distributed.hpp"
#include "ncp/error.hpp"

namespace ncp::distributed {

Session::Session() {
  int provided = MPI_THREAD_SINGLE;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_MULTIPLE, &provided);
  if (provided < MPI_THREAD_MULTIPLE) {
    MPI_Finalize();
    throw Error(
        fmt::format("the MPI library provides thread level {}; distributed training needs "
                    "MPI_THREAD_MULTIPLE ({}), since every agent exchanges results from "
                    "its own thread",
                    provided, MPI_THREAD_MULTIPLE));
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

Session::~Session() {
  MPI_Finalize();
}

void Session::abort(std::string_view message) const {
  fmt::print(stderr, "ncp: error: {} (process {} of {}; ending the whole job)\n", message, rank_,
             size_);
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, 1);
  std::abort();  // MPI_Abort does not return; this is for the compiler
}

}  // namespace ncp::distributed
