// Portable kernels (any x86-64, or any other target): one lane per block. __builtin_fma is
// the correctly rounded libm fma here, so the results equal those of the SIMD kernels.
#include "engine/kernel_impl.hpp"

namespace ncp::engine {

void advance_scalar(const Program& program, double* state, double* scratch, int blocks) {
  advance<Scalar>(program, state, scratch, blocks);
}

double engine_exp2(double t) {
  return exp2(Scalar::set(t)).x;
}

}  // namespace ncp::engine
