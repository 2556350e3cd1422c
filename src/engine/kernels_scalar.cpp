// Portable kernels (any x86-64, or any other target): one lane per block. __builtin_fma is
// the correctly rounded libm fma here, so the results equal those of the SIMD kernels.
#include "engine/kernel_f32.hpp"

namespace ncp::engine {

void advance_scalar(const Program& program, double* state, double* scratch, int blocks) {
  advance<Scalar>(program, state, scratch, blocks);
}

void advance_f32_scalar(const ProgramF32& program, double* state, float* scratch, int blocks) {
  advance_f32<ScalarF32>(program, state, scratch, blocks);
}

void advance_f32_lanes_scalar(const ProgramF32& program, const float* lane_numbers, double* state,
                              float* scratch, int blocks) {
  advance_f32_lanes<ScalarF32>(program, lane_numbers, state, scratch, blocks);
}

float engine_exp2_f32(float t) {
  return exp2_f32(ScalarF32::set(t)).x;
}

double engine_exp2(double t) {
  return exp2(Scalar::set(t)).x;
}

}  // namespace ncp::engine
