#include <utility>

#include "ncp/environment.hpp"
#include "ncp/error.hpp"

namespace ncp {

EnvironmentPool::EnvironmentPool(EnvironmentFactory factory) : factory_(std::move(factory)) {
  if (!factory_) throw Error("an environment pool needs a factory");
}

std::unique_ptr<Environment> EnvironmentPool::acquire() {
  {
    const std::lock_guard lock(mutex_);
    if (!free_.empty()) {
      auto environment = std::move(free_.back());
      free_.pop_back();
      return environment;
    }
  }
  return factory_();  // outside the lock: making one may take a while
}

void EnvironmentPool::release(std::unique_ptr<Environment> environment) {
  if (!environment) return;
  const std::lock_guard lock(mutex_);
  free_.push_back(std::move(environment));
}

}  // namespace ncp
