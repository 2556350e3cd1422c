#pragma once
// MuJoCo models compiled from MJCF text, shared read-only between environment instances.
// Also routes MuJoCo's error and warning callbacks away from its defaults (which wait for
// Enter on stdin, write MUJOCO_LOG.TXT and exit the process).
#include <mujoco/mujoco.h>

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

// Makes MuJoCo's mju_error throw ncp::Error and its warnings silent (environments check
// mjData::warning themselves). Idempotent and thread-safe.
void install_mujoco_handlers();

}  // namespace ncp::env
