#pragma once
// Internal: a simulator's aligned storage (engine.cpp only; the kernel units see raw pointers).
#include <algorithm>
#include <cstddef>
#include <memory>
#include <new>

namespace ncp::engine {

// 64-byte aligned numbers, zeroed (one AVX-512 vector per cache line).
template <class T>
class AlignedArray {
 public:
  AlignedArray() = default;
  explicit AlignedArray(std::size_t count)
      : values_(new (std::align_val_t{64}) T[std::max<std::size_t>(count, 1)]()) {}
  T* data() { return values_.get(); }

 private:
  struct Free {
    void operator()(T* p) const { ::operator delete[](p, std::align_val_t{64}); }
  };
  std::unique_ptr<T[], Free> values_;
};

// The potentials (blocked by lanes for a batch), the kernels' scratch of one precision and,
// for a batch with per-lane circuits, every lane's numbers (engine::lane_layout_f32).
struct Buffers {
  AlignedArray<double> state, scratch;
  AlignedArray<float> scratch_f32, lane_numbers;
};

}  // namespace ncp::engine
