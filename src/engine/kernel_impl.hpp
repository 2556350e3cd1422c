#pragma once
// Internal: the kernels as templates over a SIMD type V, included by each per-ISA translation
// unit. Everything here sits in an anonymous namespace: each unit gets its own copy with
// internal linkage, so no code compiled for one ISA can be picked by the linker for another.
//
// V provides: lanes, set, load, store, +, -, *, /, fma(a, b, c) = a*b + c rounded once,
// clamp(t, c) = t limited to [-c, c] (c > 0; NaN gives c), fraction(t) = t - round(t) (round
// to nearest even; exact), table_power(kd) = 2^(n >> 4) kExpTable[n & 15] for the integer n
// held in the low mantissa bits of kd, and inverse_power_of_two(q) = 2^-floor(log2 q) for a
// positive normal q. The kernel units are compiled with -ffp-contract=off, so no compiler
// fuses a multiply and an add differently on different ISAs.
#include <cmath>
#include <type_traits>

#include "engine/program.hpp"

namespace ncp::engine {
namespace {  // NOLINT: deliberately one private copy per kernel translation unit

// 2^x is computed as 2^(n/16) 2^(f/16) with n = round(16 x) and f = 16 x - n in [-1/2, 1/2]:
// 2^(n/16) = 2^(n >> 4) T[n & 15] from a 16-entry table (one permute on AVX-512), and
// 2^(f/16) by a degree-5 minimax polynomial (relative error) computed by
// bench/exp_coefficients.py 5 16 (Remez exchange in 60-digit arithmetic, rounded to double).
// Error of the polynomial alone with these double coefficients: 4.5e-15; the measured error
// of the whole engine_exp2 is in docs/performance.md.
inline constexpr int kExpTableSize = 16;
alignas(64) inline constexpr double kExpTable[kExpTableSize] = {
    0x1.0000000000000p+0, 0x1.0b5586cf9890fp+0, 0x1.172b83c7d517bp+0, 0x1.2387a6e756238p+0,
    0x1.306fe0a31b715p+0, 0x1.3dea64c123422p+0, 0x1.4bfdad5362a27p+0, 0x1.5ab07dd485429p+0,
    0x1.6a09e667f3bcdp+0, 0x1.7a11473eb0187p+0, 0x1.8ace5422aa0dbp+0, 0x1.9c49182a3f090p+0,
    0x1.ae89f995ad3adp+0, 0x1.c199bdd85529cp+0, 0x1.d5818dcfba487p+0, 0x1.ea4afa2a490dap+0,
};
inline constexpr double kExpPolynomial[6] = {
    0x1.0000000000014p+0,  0x1.62e42fefa397bp-5,  0x1.ebfbdff55592dp-11,
    0x1.c6b08d76a9685p-17, 0x1.3b2c9b8648fc0p-23, 0x1.5d867e9c56fc2p-30,
};

// The argument is clamped to [-60, 60] (16 x to [-960, 960]): below, 1 + 2^x rounds to
// exactly 1 anyway; above, a synapse's conductance w / (1 + 2^x) is below 1e-18 w, under half
// an ulp of any denominator (which is at least C_m/dt + G_leak >= 0.15). It also keeps
// products of many such denominators finite (see add_synapse).
inline constexpr double kExpClamp = 60.0;
inline constexpr double kTableClamp = kExpClamp * kExpTableSize;
// Adding 1.5 * 2^52 rounds to an integer (round to nearest even) held in the low bits.
inline constexpr double kRoundShifter = 0x1.8p52;

// The table as bit patterns less (i << 48): adding n << 48 (mod 2^64) to entry i = n & 15
// then adds exactly (n >> 4) << 52, the power of two, to the exponent field, because
// n << 48 = ((n >> 4) << 52) + (i << 48). One shift and one integer add per lane.
struct ExpTableBits {
  alignas(64) unsigned long long bits[kExpTableSize];
};
inline constexpr ExpTableBits kExpTableBits = [] {
  ExpTableBits t{};
  for (int i = 0; i < kExpTableSize; ++i)
    t.bits[i] = __builtin_bit_cast(unsigned long long, kExpTable[i]) -
                (static_cast<unsigned long long>(i) << 48);
  return t;
}();

// 2^(x) = scale * poly, from t = 16 x, for every lane of N vectors at once. Stage by stage:
// the N chains are independent, and interleaving them in program order lets the core overlap
// them (measured: about 2% faster for the batched kernels than one chain after another).
template <class V, int N>
inline void exp2_parts(V (&t)[N], V (&scale)[N], V (&poly)[N]) {
  // (c0 + c1 f) + f^2 ((c2 + c3 f) + f^2 (c4 + c5 f)): one operation more than Horner's rule,
  // 12 cycles of latency instead of 20 (the single-rollout kernel waits for them).
  constexpr const double* c = kExpPolynomial;
  V kd[N], f[N], f2[N], p01[N], p23[N];
  for (int i = 0; i < N; ++i) t[i] = V::clamp(t[i], kTableClamp);
  for (int i = 0; i < N; ++i) f[i] = V::fraction(t[i]);              // exact, in [-1/2, 1/2]
  for (int i = 0; i < N; ++i) kd[i] = t[i] + V::set(kRoundShifter);  // n in the low bits
  for (int i = 0; i < N; ++i) f2[i] = f[i] * f[i];
  for (int i = 0; i < N; ++i) poly[i] = V::fma(V::set(c[5]), f[i], V::set(c[4]));
  for (int i = 0; i < N; ++i) p23[i] = V::fma(V::set(c[3]), f[i], V::set(c[2]));
  for (int i = 0; i < N; ++i) p01[i] = V::fma(V::set(c[1]), f[i], V::set(c[0]));
  for (int i = 0; i < N; ++i) poly[i] = V::fma(poly[i], f2[i], p23[i]);
  for (int i = 0; i < N; ++i) poly[i] = V::fma(poly[i], f2[i], p01[i]);
  for (int i = 0; i < N; ++i) scale[i] = V::table_power(kd[i]);
}

// 2^x for every lane (docs and tests; the kernels fuse the last step into q, below).
template <class V>
inline V exp2(V x) {
  V t[1] = {x * V::set(kExpTableSize)}, scale[1], poly[1];
  exp2_parts<V, 1>(t, scale, poly);
  return scale[0] * poly[0];
}

// q = 1 + 2^x for every lane of N vectors, from t = a v + b = 16 x (a and b are scaled by 16);
// on return t holds q.
template <class V, int N>
inline void denominators(V (&t)[N]) {
  V scale[N], poly[N];
  exp2_parts<V, N>(t, scale, poly);
  for (int i = 0; i < N; ++i) t[i] = V::fma(scale[i], poly[i], V::set(1.0));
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

template <class V>
inline V synapse_denominator(V a, V v, V b) {
  V t[1] = {V::fma(a, v, b)};
  denominators<V, 1>(t);
  return t[0];
}

// Where the kernels keep things in `scratch`, for a group of B blocks of L lanes. Plain
// pointers, not a reference to the Program: the vector stores may alias anything, and the
// compiler would reload every field after each of them.
template <int B, int L>
struct ScratchLayout {
  double* start_;  // [m][B][L]: a neuron's numerator before its chemical synapses
  double* fixed_;  // [m][3][B][L]: its constant-source sums (numerator, denominator, common)
  double* q_;      // [chemical][B][L]: the synapses' denominators
  ScratchLayout(const Program& p, double* scratch)
      : start_(scratch),
        fixed_(scratch + static_cast<long>(B) * p.integrated_count * L),
        q_(scratch + 4L * B * p.integrated_count * L) {}
  double* start(int j, int b) const { return start_ + (static_cast<long>(j) * B + b) * L; }
  double* fixed(int j, int part, int b) const {
    return fixed_ + ((static_cast<long>(j) * 3 + part) * B + b) * L;
  }
  double* q(int k, int b) const { return q_ + (static_cast<long>(k) * B + b) * L; }
};

// The denominators q of chemical synapses [begin, end), for every lane of B blocks.
template <class V, int B>
inline void store_denominators(const Program& p, const double* state,
                               const ScratchLayout<B, V::lanes>& at, int begin, int end) {
  const long block = static_cast<long>(p.neurons) * V::lanes;
  for (int k = begin; k < end; ++k) {
    const double* source = state + static_cast<long>(p.chem_src[k]) * V::lanes;
    const V a = V::set(p.chem_a[k]), bias = V::set(p.chem_b[k]);
    V t[B];
    for (int b = 0; b < B; ++b) t[b] = V::fma(a, V::load(source + b * block), bias);
    denominators<V, B>(t);
    for (int b = 0; b < B; ++b) V::store(at.q(k, b), t[b]);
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
// for all of them, and the blocks give the core independent work to overlap). Jacobi in two
// phases: the first reads the old potentials (every varying-source synapse's denominator q,
// long chains of operations but independent of each other, and each neuron's starting
// numerator with its gap junctions), the second writes the new ones (per neuron the short
// accumulations, then one division).
template <class V, int B>
inline void step_blocks(const Program& p, double* state, const ScratchLayout<B, V::lanes>& at) {
  constexpr int L = V::lanes;
  const long block = static_cast<long>(p.neurons) * L;
  for (int j = 0; j < p.integrated_count; ++j) {
    store_denominators<V, B>(p, state, at, p.chem_vary[j], p.chem_begin[j + 1]);
    const double* self = state + static_cast<long>(p.integrated[j]) * L;
    const V cm_dt = V::set(p.cm_dt[j]), leak = V::set(p.leak[j]);
    V num[B];
    for (int b = 0; b < B; ++b) num[b] = V::fma(cm_dt, V::load(self + b * block), leak);
    for (int k = p.gap_begin[j]; k < p.gap_begin[j + 1]; ++k) {
      const double* other = state + static_cast<long>(p.gap_other[k]) * L;
      const V w = V::set(p.gap_w[k]);
      for (int b = 0; b < B; ++b) num[b] = V::fma(w, V::load(other + b * block), num[b]);
    }
    for (int b = 0; b < B; ++b) V::store(at.start(j, b), num[b]);
  }
  for (int j = 0; j < p.integrated_count; ++j) {
    NeuronSums<V> s[B];
    for (int b = 0; b < B; ++b) {
      const V common = V::load(at.fixed(j, 2, b));
      s[b] = {V::fma(V::load(at.start(j, b)), common, V::load(at.fixed(j, 0, b))),
              V::load(at.fixed(j, 1, b)), common};
    }
    add_synapses<V, B>(p, at, p.chem_vary[j], p.chem_begin[j + 1], s);
    double* self = state + static_cast<long>(p.integrated[j]) * L;
    for (int b = 0; b < B; ++b) V::store(self + b * block, s[b].num / s[b].den);
  }
}

template <class V, int B>
inline void advance_group(const Program& program, double* state, double* scratch) {
  const Program p = program;  // a local copy: the stores below cannot alias it
  const ScratchLayout<B, V::lanes> at(p, scratch);
  store_fixed_sums<V, B>(p, state, at);
  for (int u = 0; u < p.unfolds; ++u) step_blocks<V, B>(p, state, at);
}

// Calls group(std::integral_constant<int, B>, first) for `blocks` blocks in groups of up to
// kMaxGroup blocks (one scratch serves every group in turn), `first` the group's first block.
template <class Group>
inline void in_groups(int blocks, Group&& group) {
  static_assert(kMaxGroup == 3);
  int b = 0;
  for (; blocks - b >= 3; b += 3) group(std::integral_constant<int, 3>{}, b);
  if (blocks - b == 2) group(std::integral_constant<int, 2>{}, b);
  if (blocks - b == 1) group(std::integral_constant<int, 1>{}, b);
}

// All unfolds of `blocks` blocks.
template <class V>
inline void advance(const Program& p, double* state, double* scratch, int blocks) {
  const long block = static_cast<long>(p.neurons) * V::lanes;
  in_groups(blocks, [&](auto group, int first) {
    advance_group<V, decltype(group)::value>(p, state + first * block, scratch);
  });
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
  static Scalar clamp(Scalar t, double c) {  // minsd, then maxsd; NaN gives c
    const double upper = t.x < c ? t.x : c;
    return {upper > -c ? upper : -c};
  }
  // nearbyint rounds in the current rounding mode, which ncp never changes from the default
  // round-to-nearest-even: the same value as roundeven (and as the SIMD kernels' round with
  // _MM_FROUND_TO_NEAREST_INT), without __builtin_roundeven, which clang 14 lacks.
  static Scalar fraction(Scalar a) { return {a.x - std::nearbyint(a.x)}; }
  static Scalar table_power(Scalar kd) {
    const auto n = __builtin_bit_cast(unsigned long long, kd.x);
    const auto bits = kExpTableBits.bits[n & 15] + (n << 48);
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
