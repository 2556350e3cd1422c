#pragma once
// MuJoCo models compiled from MJCF text, shared read-only between environment instances.
// Also routes MuJoCo's error and warning callbacks away from its defaults (which wait for
// Enter on stdin, write MUJOCO_LOG.TXT and exit the process).
#include <mujoco/mujoco.h>

#include <csetjmp>
#include <memory>
#include <string_view>

namespace ncp::env {

using MjModelPtr = std::shared_ptr<const mjModel>;

struct MjDataDeleter {
  void operator()(mjData* data) const { mj_deleteData(data); }
};
using MjDataPtr = std::unique_ptr<mjData, MjDataDeleter>;

// Compiles MJCF text; `source` names it in messages. Throws ncp::Error with MuJoCo's message.
MjModelPtr compile_mjcf(std::string_view xml, std::string_view source);

// The compiled-in model `path` (e.g. "models/invpend-roboschool.xml"), compiled once per
// process on first use; later calls return the same immutable model.
MjModelPtr embedded_model(std::string_view path);

// A fresh mjData for `model`; throws ncp::Error if MuJoCo cannot allocate it.
MjDataPtr make_data(const mjModel& model);

// Runs `substeps` physics steps of `data`; false if MuJoCo flagged a bad position, velocity or
// acceleration on the way (it then resets mjData, so the caller must end the episode). Throws
// ncp::Error if a constraint or contact buffer ran full: the models size them tightly (see
// their <size>), and running out would silently drop constraints and change the physics.
bool step_mujoco(const mjModel& model, mjData& data, int substeps);

// Routes MuJoCo's mju_error to the innermost mujoco_call() of the thread and makes its
// warnings silent (environments check mjData::warning themselves). Idempotent, thread-safe.
void install_mujoco_handlers();

// Where a MuJoCo error inside mujoco_call() jumps back to. MuJoCo's error callback is
// process-wide and takes no user data, so the innermost trap of each thread is found through
// a thread-local pointer (mujoco_model.cpp).
struct MujocoErrorTrap {
  std::jmp_buf resume;
  char message[512] = {};
  MujocoErrorTrap* outer = nullptr;
};
MujocoErrorTrap*& innermost_mujoco_trap();
[[noreturn]] void throw_mujoco_error(const MujocoErrorTrap& trap);

// Runs `calls` (MuJoCo functions and plain assignments only: nothing with a destructor) so
// that a MuJoCo error (mju_error: it cannot go on, e.g. its stack is full) becomes an
// ncp::Error thrown here. The callback longjmps out of MuJoCo's C frames back into this frame,
// instead of unwinding a C++ exception through them (undefined behaviour).
template <class Calls>
void mujoco_call(Calls&& calls) {
  install_mujoco_handlers();
  MujocoErrorTrap trap;
  trap.outer = innermost_mujoco_trap();
  innermost_mujoco_trap() = &trap;
  if (setjmp(trap.resume) != 0) {
    innermost_mujoco_trap() = trap.outer;
    throw_mujoco_error(trap);
  }
  calls();
  innermost_mujoco_trap() = trap.outer;
}

}  // namespace ncp::env
