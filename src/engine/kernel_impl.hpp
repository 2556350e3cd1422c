#pragma once
// Internal: the kernels as templates over a SIMD type V, included by each per-ISA translation
// unit. Everything here sits in an anonymous namespace: each unit gets its own copy with
// internal linkage, so no code compiled for one ISA can be picked by the linker for another.
//
// V provides: lanes, set, load, store, +, -, *, /, fma(a, b, c) = a*b + c rounded once,
// min(a, b) = a < b ? a : b, max(a, b) = a > b ? a : b, round (to nearest even), add_exponent(p,
// kd), which adds the integer held in the low mantissa bits of kd to p's binary exponent, and
// inverse_power_of_two(q) = 2^-floor(log2 q) for a positive normal q. The kernel units are
// compiled with -ffp-contract=off, so no compiler fuses a multiply and an add differently on
// different ISAs.
#include "engine/program.hpp"

#ifndef NCP_ENGINE_EXP_DEGREE
#define NCP_ENGINE_EXP_DEGREE 9
#endif

namespace ncp::engine {
namespace {  // NOLINT: deliberately one private copy per kernel translation unit

// Minimax polynomials (relative error) for 2^f on [-1/2, 1/2], computed by
// bench/exp_coefficients.py (Remez exchange in 60-digit arithmetic, rounded to double).
// Error of the polynomial alone with these double coefficients: degree 8: 7.7e-13,
// degree 9: 1.4e-14, degree 10: 2.8e-16. The measured error of the whole engine_exp2 is in
// docs/performance.md.
template <int Degree>
struct ExpPolynomial;
template <>
struct ExpPolynomial<8> {
  static constexpr double c[9] = {
      0x1.ffffffffff7a3p-1,  0x1.62e42fef8615ep-1,  0x1.ebfbdff9319e1p-3,
      0x1.c6b08dd46d38fp-5,  0x1.3b2ab5c529311p-7,  0x1.5d87483855455p-10,
      0x1.430acca32fd76p-13, 0x1.00dad250bededp-16, 0x1.61afced541895p-20,
  };
};
template <>
struct ExpPolynomial<9> {
  static constexpr double c[10] = {
      0x1.0000000000039p+0,  0x1.62e42fefa3752p-1,  0x1.ebfbdff81570dp-3,  0x1.c6b08d70d2003p-5,
      0x1.3b2ab72a1098dp-7,  0x1.5d87fd9011eeep-10, 0x1.43088fca9a183p-13, 0x1.ffce24611c0dap-17,
      0x1.63edf1058a76ep-20, 0x1.b3f421492867dp-24,
  };
};
template <>
struct ExpPolynomial<10> {
  static constexpr double c[11] = {
      0x1.0000000000000p+0,  0x1.62e42fefa3a17p-1,  0x1.ebfbdff82c3b9p-3,  0x1.c6b08d703d48ap-5,
      0x1.3b2ab6fbde0f7p-7,  0x1.5d87fe9cc5d6fp-10, 0x1.4309126056718p-13, 0x1.ffcb55e82f22cp-17,
      0x1.62c157ee59177p-20, 0x1.b6740fc28f781p-24, 0x1.e3991e644e6abp-28,
  };
};
inline constexpr int kExpDegree = NCP_ENGINE_EXP_DEGREE;

// The argument is clamped to [-60, 60]: below, 1 + 2^t rounds to exactly 1 anyway; above, a
// synapse's conductance w / (1 + 2^t) is below 1e-18 w, under half an ulp of any denominator
// (which is at least C_m/dt + G_leak >= 0.15). It also keeps products of many such
// denominators finite (see add_synapse).
inline constexpr double kExpClamp = 60.0;
// Adding 1.5 * 2^52 rounds to an integer (round to nearest even) held in the low bits.
inline constexpr double kRoundShifter = 0x1.8p52;

// Estrin's scheme: pairs (c0 + c1 f), (c2 + c3 f), ... combined with f^2, f^4, f^8. Two
// operations more than Horner's rule, but 16 cycles of latency instead of 36: the kernels
// are bound by how many such chains the core can keep in flight.
template <class V>
inline V exp_polynomial(V f) {
  static_assert(kExpDegree == 9, "Estrin's scheme below is written out for degree 9");
  constexpr const double* c = ExpPolynomial<kExpDegree>::c;
  const V f2 = f * f;
  const V f4 = f2 * f2;
  const V f8 = f4 * f4;
  const V p01 = V::fma(V::set(c[1]), f, V::set(c[0]));
  const V p23 = V::fma(V::set(c[3]), f, V::set(c[2]));
  const V p45 = V::fma(V::set(c[5]), f, V::set(c[4]));
  const V p67 = V::fma(V::set(c[7]), f, V::set(c[6]));
  const V p89 = V::fma(V::set(c[9]), f, V::set(c[8]));
  const V p03 = V::fma(p23, f2, p01);
  const V p47 = V::fma(p67, f2, p45);
  return V::fma(p89, f8, V::fma(p47, f4, p03));
}

// 2^t for every lane.
template <class V>
inline V exp2(V t) {
  t = V::min(V::max(t, V::set(-kExpClamp)), V::set(kExpClamp));
  const V kd = t + V::set(kRoundShifter);  // the integer part, for the exponent
  const V f = t - V::round(t);             // exact, in [-1/2, 1/2]; round to nearest even
  return V::add_exponent(exp_polynomial(f), kd);
}

// The update of one neuron without a division per synapse. With a common denominator Q the
// running sums are num/Q and den/Q; a chemical synapse adds g = w/q (q = 1 + 2^(a v + b)) to
// the denominator sum and g E to the numerator sum:
//   den <- den q + w Q,   num <- num q + (w E) Q,   Q <- Q q,
// and the new potential is num/den (Q cancels). After every 8th synapse all three are scaled
// by the same power of two (exact), so that Q (at most 2^61 per synapse) never overflows.
template <class V>
struct NeuronSums {
  V num, den, common;
};

template <class V>
inline void add_synapse(NeuronSums<V>& s, V q, V w, V we, bool excitatory) {
  const V wq = w * s.common;
  s.den = V::fma(s.den, q, wq);
  s.num = excitatory ? s.num * q : V::fma(s.num, q, we * s.common);
  s.common = s.common * q;
}

template <class V>
inline void rescale(NeuronSums<V>& s) {
  const V scale = V::inverse_power_of_two(s.common);
  s.num = s.num * scale;
  s.den = s.den * scale;
  s.common = s.common * scale;
}

inline constexpr int kRescaleEvery = 8;

// q = 1 + 2^(a v + b) for every lane.
template <class V>
inline V synapse_denominator(V a, V v, V b) {
  return V::set(1.0) + exp2(V::fma(a, v, b));
}

// Where the kernels keep things in `scratch`, for a group of B blocks of L lanes.
template <int B, int L>
struct ScratchLayout {
  const Program& p;
  double* scratch;
  double* next(int b, int j) const {  // [B][m][L]
    return scratch + (static_cast<long>(b) * p.integrated_count + j) * L;
  }
  // [m][3][B][L]: a neuron's constant-source sums (numerator, denominator, common factor).
  double* fixed(int j, int part, int b) const {
    return scratch + static_cast<long>(B) * p.integrated_count * L +
           ((static_cast<long>(j) * 3 + part) * B + b) * L;
  }
  double* q(int k, int b) const {  // [chemical][B][L]
    return scratch + 4L * B * p.integrated_count * L + (static_cast<long>(k) * B + b) * L;
  }
};

// The denominators q of chemical synapses [begin, end), for every lane of B blocks.
template <class V, int B>
inline void store_denominators(const Program& p, const double* state,
                               const ScratchLayout<B, V::lanes>& at, int begin, int end) {
  const long block = static_cast<long>(p.neurons) * V::lanes;
  for (int k = begin; k < end; ++k) {
    const double* source = state + static_cast<long>(p.chem_src[k]) * V::lanes;
    const V a = V::set(p.chem_a[k]), bias = V::set(p.chem_b[k]);
    for (int b = 0; b < B; ++b)
      V::store(at.q(k, b), synapse_denominator(a, V::load(source + b * block), bias));
  }
}

// Adds chemical synapses [begin, end) (denominators already stored) to the sums of B blocks.
template <class V, int B>
inline void add_synapses(const Program& p, const ScratchLayout<B, V::lanes>& at, int begin, int end,
                         NeuronSums<V> (&s)[B]) {
  for (int k = begin; k < end; ++k) {
    const V w = V::set(p.chem_w[k]), we = V::set(p.chem_we[k]);
    const bool excitatory = p.chem_we[k] == 0.0;
    for (int b = 0; b < B; ++b) add_synapse(s[b], V::load(at.q(k, b)), w, we, excitatory);
    if ((k - begin) % kRescaleEvery == kRescaleEvery - 1)
      for (int b = 0; b < B; ++b) rescale(s[b]);
  }
}

// Once per environment step: the effect of the synapses from constant sources. The update of
// add_synapse is linear in (num, den, common), so starting from (num0, den0, 1) these synapses
// lead to (num0 Qf + Nf, den0 Qf + Df, Qf), where (Nf, Df, Qf) is where they lead (0, 0, 1).
// Stored: Nf, den0 Qf + Df and Qf, scaled so that Qf is in [1, 2).
template <class V, int B>
inline void store_fixed_sums(const Program& p, const double* state,
                             const ScratchLayout<B, V::lanes>& at) {
  for (int j = 0; j < p.integrated_count; ++j) {
    store_denominators<V, B>(p, state, at, p.chem_begin[j], p.chem_vary[j]);
    NeuronSums<V> s[B];
    for (int b = 0; b < B; ++b) s[b] = {V::set(0.0), V::set(0.0), V::set(1.0)};
    add_synapses<V, B>(p, at, p.chem_begin[j], p.chem_vary[j], s);
    for (int b = 0; b < B; ++b) {
      s[b].den = V::fma(V::set(p.den0[j]), s[b].common, s[b].den);
      rescale(s[b]);
      V::store(at.fixed(j, 0, b), s[b].num);
      V::store(at.fixed(j, 1, b), s[b].den);
      V::store(at.fixed(j, 2, b), s[b].common);
    }
  }
}

// One solver step of B blocks at once (B small: the parameters are loaded once per step
// for all of them, and the blocks give the core independent work to overlap). Two phases:
// first every varying-source synapse's denominator q (long chains of operations, but
// independent of each other, so the core overlaps many), then per neuron the short
// accumulations.
template <class V, int B>
inline void step_blocks(const Program& p, double* state, const ScratchLayout<B, V::lanes>& at) {
  constexpr int L = V::lanes;
  const long block = static_cast<long>(p.neurons) * L;
  for (int j = 0; j < p.integrated_count; ++j)
    store_denominators<V, B>(p, state, at, p.chem_vary[j], p.chem_begin[j + 1]);
  for (int j = 0; j < p.integrated_count; ++j) {
    const double* self = state + static_cast<long>(p.integrated[j]) * L;
    const V cm_dt = V::set(p.cm_dt[j]), leak = V::set(p.leak[j]);
    V num[B];
    for (int b = 0; b < B; ++b) num[b] = V::fma(cm_dt, V::load(self + b * block), leak);
    for (int k = p.gap_begin[j]; k < p.gap_begin[j + 1]; ++k) {
      const double* other = state + static_cast<long>(p.gap_other[k]) * L;
      const V w = V::set(p.gap_w[k]);
      for (int b = 0; b < B; ++b) num[b] = V::fma(w, V::load(other + b * block), num[b]);
    }
    NeuronSums<V> s[B];
    for (int b = 0; b < B; ++b) {
      const V common = V::load(at.fixed(j, 2, b));
      s[b] = {V::fma(num[b], common, V::load(at.fixed(j, 0, b))), V::load(at.fixed(j, 1, b)),
              common};
    }
    add_synapses<V, B>(p, at, p.chem_vary[j], p.chem_begin[j + 1], s);
    for (int b = 0; b < B; ++b) V::store(at.next(b, j), s[b].num / s[b].den);
  }
  // Jacobi: every neuron read the old potentials; now write the new ones.
  for (int b = 0; b < B; ++b)
    for (int j = 0; j < p.integrated_count; ++j)
      V::store(state + b * block + static_cast<long>(p.integrated[j]) * L, V::load(at.next(b, j)));
}

template <class V, int B>
inline void advance_group(const Program& p, double* state, double* scratch) {
  const ScratchLayout<B, V::lanes> at{p, scratch};
  store_fixed_sums<V, B>(p, state, at);
  for (int u = 0; u < p.unfolds; ++u) step_blocks<V, B>(p, state, at);
}

// All unfolds of `blocks` blocks, in groups of up to kMaxGroup blocks (one scratch serves
// every group in turn).
template <class V>
inline void advance(const Program& p, double* state, double* scratch, int blocks) {
  static_assert(kMaxGroup == 3);
  const long block = static_cast<long>(p.neurons) * V::lanes;
  int b = 0;
  for (; blocks - b >= 3; b += 3) advance_group<V, 3>(p, state + b * block, scratch);
  if (blocks - b == 2) advance_group<V, 2>(p, state + b * block, scratch);
  if (blocks - b == 1) advance_group<V, 1>(p, state + b * block, scratch);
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
  friend Scalar operator*(Scalar a, Scalar b) { return {a.x * b.x}; }
  friend Scalar operator/(Scalar a, Scalar b) { return {a.x / b.x}; }
  static Scalar fma(Scalar a, Scalar b, Scalar c) { return {__builtin_fma(a.x, b.x, c.x)}; }
  static Scalar min(Scalar a, Scalar b) { return {a.x < b.x ? a.x : b.x}; }
  static Scalar max(Scalar a, Scalar b) { return {a.x > b.x ? a.x : b.x}; }
  static Scalar round(Scalar a) { return {__builtin_roundeven(a.x)}; }
  static Scalar add_exponent(Scalar p, Scalar kd) {
    const auto bits = __builtin_bit_cast(unsigned long long, p.x) +
                      (__builtin_bit_cast(unsigned long long, kd.x) << 52);
    return {__builtin_bit_cast(double, bits)};
  }
  static Scalar inverse_power_of_two(Scalar q) {
    const auto bits = 0x7fe0000000000000ULL -
                      (__builtin_bit_cast(unsigned long long, q.x) & 0x7ff0000000000000ULL);
    return {__builtin_bit_cast(double, bits)};
  }
};

}  // namespace
}  // namespace ncp::engine
