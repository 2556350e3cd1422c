#include "env/mujoco_model.hpp"

#include <fmt/format.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <mutex>
#include <string>

#include "env/embedded_data.hpp"
#include "ncp/error.hpp"

namespace ncp::env {
namespace {

// MuJoCo calls this instead of exiting: back to the thread's innermost mujoco_call(). Outside
// one there is nowhere safe to go (MuJoCo's state is broken and it would go on with it).
[[noreturn]] void jump_out_of_mujoco(const char* message) {
  MujocoErrorTrap* trap = innermost_mujoco_trap();
  if (!trap) {
    std::fprintf(stderr, "ncp: MuJoCo error outside a guarded call: %s\n", message);
    std::abort();
  }
  std::snprintf(trap->message, sizeof trap->message, "%s", message);
  std::longjmp(trap->resume, 1);
}

// Warnings (e.g. an unstable simulation) are also counted in mjData::warning, which the
// environments check after every step; printing them here would only add noise.
void ignore_mujoco_warning(const char*) {}

struct VfsDeleter {
  void operator()(mjVFS* vfs) const {
    mj_deleteVFS(vfs);
    delete vfs;
  }
};

}  // namespace

MujocoErrorTrap*& innermost_mujoco_trap() {
  thread_local MujocoErrorTrap* innermost = nullptr;
  return innermost;
}

void throw_mujoco_error(const MujocoErrorTrap& trap) {
  throw Error(fmt::format("MuJoCo error: {}", trap.message));
}

void install_mujoco_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = &jump_out_of_mujoco;
    mju_user_warning = &ignore_mujoco_warning;
  });
}

MjModelPtr compile_mjcf(std::string_view xml, std::string_view source) {
  install_mujoco_handlers();
  // MuJoCo 2.2.2 has no load-from-string: the text goes through a virtual file system,
  // which is about 2 MB and so lives on the heap.
  std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
  mj_defaultVFS(vfs.get());
  const char* const file_name = "model.xml";
  const int size = static_cast<int>(xml.size());
  if (mj_makeEmptyFileVFS(vfs.get(), file_name, size) != 0)
    throw Error(fmt::format("{}: MuJoCo could not allocate its virtual file", source));
  const int index = mj_findFileVFS(vfs.get(), file_name);
  std::memcpy(vfs->filedata[index], xml.data(), xml.size());
  std::array<char, 1000> error{};
  mjModel* model = nullptr;
  mujoco_call([&] {
    model = mj_loadXML(file_name, vfs.get(), error.data(), static_cast<int>(error.size()));
  });
  if (!model)
    throw Error(fmt::format("{}: MuJoCo cannot load the model: {}", source, error.data()));
  return MjModelPtr(model, [](const mjModel* m) { mj_deleteModel(const_cast<mjModel*>(m)); });
}

MjModelPtr embedded_model(std::string_view path) {
  // Immutable once compiled; the mutex only guards the first compilation of each path.
  static std::mutex mutex;
  static std::map<std::string, MjModelPtr, std::less<>> cache;
  std::lock_guard lock(mutex);
  if (const auto it = cache.find(path); it != cache.end()) return it->second;
  auto model = compile_mjcf(embedded_text(path), path);
  cache.emplace(std::string(path), model);
  return model;
}

namespace {

int instability_warnings(const mjData& data) {
  return data.warning[mjWARN_BADQPOS].number + data.warning[mjWARN_BADQVEL].number +
         data.warning[mjWARN_BADQACC].number;
}

}  // namespace

bool step_mujoco(const mjModel& model, mjData& data, int substeps) {
  const int unstable_before = instability_warnings(data);
  mujoco_call([&] {
    for (int i = 0; i < substeps; ++i) mj_step(&model, &data);
  });
  if (data.warning[mjWARN_CNSTRFULL].number > 0 || data.warning[mjWARN_CONTACTFULL].number > 0)
    throw Error("MuJoCo: the model's constraint or contact buffer is full (raise njmax/nconmax)");
  return instability_warnings(data) == unstable_before;
}

MjDataPtr make_data(const mjModel& model) {
  mjData* raw = nullptr;
  mujoco_call([&] { raw = mj_makeData(&model); });
  MjDataPtr data(raw);
  if (!data) throw Error("MuJoCo could not allocate the simulation data");
  return data;
}

}  // namespace ncp::env
