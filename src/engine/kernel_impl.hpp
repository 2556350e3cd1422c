#pragma once
// Internal: the kernels as templates over a SIMD type V, included by each per-ISA translation
// unit. Everything here sits in an anonymous namespace: each unit gets its own copy with
// internal linkage, so no code compiled for one ISA can be picked by the linker for another.
//
// V provides: lanes, set, load, store, +, -, /, fma(a, b, c) = a*b + c rounded once,
// min(a, b) = a < b ? a : b, max(a, b) = a > b ? a : b, and add_exponent(p, kd), which adds
// the integer held in the low mantissa bits of kd to p's binary exponent. There is no plain
// multiply anywhere, so no compiler can contract one differently on different ISAs.
#include "engine/program.hpp"

namespace ncp::engine {
namespace {  // NOLINT: deliberately one private copy per kernel translation unit

// Minimax polynomial (relative error) for 2^f on [-1/2, 1/2], degree 10, computed by
// bench/exp_coefficients.py (Remez exchange in 60-digit arithmetic, then rounded to double).
// Error of the polynomial with these double coefficients: 2.8e-16; measured error of the whole
// engine_exp2 (with its rounding) is in docs/performance.md.
inline constexpr int kExpDegree = 10;
inline constexpr double kExpCoefficients[kExpDegree + 1] = {
    0x1.0000000000000p+0,  0x1.62e42fefa3a17p-1,  0x1.ebfbdff82c3b9p-3,  0x1.c6b08d703d48ap-5,
    0x1.3b2ab6fbde0f7p-7,  0x1.5d87fe9cc5d6fp-10, 0x1.4309126056718p-13, 0x1.ffcb55e82f22cp-17,
    0x1.62c157ee59177p-20, 0x1.b6740fc28f781p-24, 0x1.e3991e644e6abp-28,
};
// Arguments are clamped so that 2^t stays a normal number; a synapse never sees |t| this
// large (that would need a potential some 1400 mV below mu).
inline constexpr double kExpClamp = 1000.0;
// Adding 1.5 * 2^52 rounds to an integer (round to nearest even) held in the low bits.
inline constexpr double kRoundShifter = 0x1.8p52;

// 2^t for every lane.
template <class V>
inline V exp2(V t) {
  t = V::min(V::max(t, V::set(-kExpClamp)), V::set(kExpClamp));
  const V kd = t + V::set(kRoundShifter);
  const V n = kd - V::set(kRoundShifter);
  const V f = t - n;  // exact, in [-1/2, 1/2]
  V p = V::set(kExpCoefficients[kExpDegree]);
  for (int i = kExpDegree - 1; i >= 0; --i) p = V::fma(p, f, V::set(kExpCoefficients[i]));
  return V::add_exponent(p, kd);
}

// The chemical synapse's conductance w / (1 + 2^(a v + b)) for every lane.
template <class V>
inline V conductance(V a, V v, V b, V w) {
  return w / (V::set(1.0) + exp2(V::fma(a, v, b)));
}

// One solver step of B blocks at once (B small: the parameters are loaded once per step
// for all of them, and the blocks give the core independent work to overlap).
template <class V, int B>
inline void step_blocks(const Program& p, double* state, double* scratch) {
  constexpr int L = V::lanes;
  const long block = static_cast<long>(p.neurons) * L;
  const long scratch_block = static_cast<long>(p.integrated_count) * L;
  for (int j = 0; j < p.integrated_count; ++j) {
    const double* self = state + static_cast<long>(p.integrated[j]) * L;
    const V cm_dt = V::set(p.cm_dt[j]), leak = V::set(p.leak[j]);
    V num[B], den[B];
    for (int b = 0; b < B; ++b) {
      num[b] = V::fma(cm_dt, V::load(self + b * block), leak);
      den[b] = V::set(p.den0[j]);
    }
    for (int k = p.chem_begin[j]; k < p.chem_begin[j + 1]; ++k) {
      const double* source = state + static_cast<long>(p.chem_src[k]) * L;
      const V a = V::set(p.chem_a[k]), bias = V::set(p.chem_b[k]);
      const V w = V::set(p.chem_w[k]), e = V::set(p.chem_e[k]);
      for (int b = 0; b < B; ++b) {
        const V g = conductance(a, V::load(source + b * block), bias, w);
        den[b] = den[b] + g;
        num[b] = V::fma(g, e, num[b]);
      }
    }
    for (int k = p.gap_begin[j]; k < p.gap_begin[j + 1]; ++k) {
      const double* other = state + static_cast<long>(p.gap_other[k]) * L;
      const V w = V::set(p.gap_w[k]);
      for (int b = 0; b < B; ++b) num[b] = V::fma(w, V::load(other + b * block), num[b]);
    }
    for (int b = 0; b < B; ++b) V::store(scratch + b * scratch_block + j * L, num[b] / den[b]);
  }
  // Jacobi: every neuron read the old potentials; now write the new ones.
  for (int b = 0; b < B; ++b)
    for (int j = 0; j < p.integrated_count; ++j)
      V::store(state + b * block + static_cast<long>(p.integrated[j]) * L,
               V::load(scratch + b * scratch_block + j * L));
}

template <class V, int B>
inline void advance_group(const Program& p, double* state, double* scratch) {
  for (int u = 0; u < p.unfolds; ++u) step_blocks<V, B>(p, state, scratch);
}

// All unfolds of `blocks` blocks, in groups of up to 3 blocks.
template <class V>
inline void advance(const Program& p, double* state, double* scratch, int blocks) {
  const long block = static_cast<long>(p.neurons) * V::lanes;
  const long scratch_block = static_cast<long>(p.integrated_count) * V::lanes;
  int b = 0;
  for (; blocks - b >= 3; b += 3)
    advance_group<V, 3>(p, state + b * block, scratch + b * scratch_block);
  if (blocks - b == 2) advance_group<V, 2>(p, state + b * block, scratch + b * scratch_block);
  if (blocks - b == 1) advance_group<V, 1>(p, state + b * block, scratch + b * scratch_block);
}

// The scalar form, one lane: V over a double.
struct Scalar {
  static constexpr int lanes = 1;
  double x;
  static Scalar set(double a) { return {a}; }
  static Scalar load(const double* p) { return {*p}; }
  static void store(double* p, Scalar a) { *p = a.x; }
  friend Scalar operator+(Scalar a, Scalar b) { return {a.x + b.x}; }
  friend Scalar operator-(Scalar a, Scalar b) { return {a.x - b.x}; }
  friend Scalar operator/(Scalar a, Scalar b) { return {a.x / b.x}; }
  static Scalar fma(Scalar a, Scalar b, Scalar c) { return {__builtin_fma(a.x, b.x, c.x)}; }
  static Scalar min(Scalar a, Scalar b) { return {a.x < b.x ? a.x : b.x}; }
  static Scalar max(Scalar a, Scalar b) { return {a.x > b.x ? a.x : b.x}; }
  static Scalar add_exponent(Scalar p, Scalar kd) {
    const auto bits = __builtin_bit_cast(unsigned long long, p.x) +
                      (__builtin_bit_cast(unsigned long long, kd.x) << 52);
    return {__builtin_bit_cast(double, bits)};
  }
};

}  // namespace
}  // namespace ncp::engine
