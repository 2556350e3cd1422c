#pragma once
// Internal: the float32 kernels as templates over a SIMD type V of floats, included by each
// per-ISA translation unit after kernel_impl.hpp (anonymous namespace, as there).
//
// Each solver step is computed as a change of potential added to potentials kept in double:
//   v' - v = (r + sum g (E - v)) / (den0 + sum g),   r = G_leak V_leak + sum w_gj v_j - lin v,
// with lin = G_leak + sum w_gj (model.md's update less C_m/D v on both sides). Rounding errors
// are then relative to the currents, not to C_m/D v: a slow neuron (C_m/D >> G_leak), which
// a float potential would leave stuck short of its fixed point, converges as in
// double (iterated in float32, the update of model.md stops 1.2e-2 mV short of the fixed
// point of such a neuron with V_leak -60 mV). In the common-denominator sums (NeuronSums,
// kernel_impl.hpp) num holds sum g E and den holds sum g alone; the step is (Q r + num - v den) /
// (den0 Q + den).
//
// V provides what kernel_impl.hpp lists for doubles, on floats, plus fnma(a, b, c) = c - a b
// rounded once, load_double(p) = the doubles at p rounded to float, and add_to_double(p, d):
// p[i] += d[i] in double, returning the new values rounded to float.
#include "engine/kernel_impl.hpp"

namespace ncp::engine {
namespace {  // NOLINT: deliberately one private copy per kernel translation unit

// 2^x as 2^(n/16) 2^(f/16), as the double kernels, with float constants: the table rounded to
// float and a degree-3 polynomial (bench/exp_coefficients.py 3 16, rounded to float; 2.3e-9
// with float coefficients, far below float's 6e-8).
alignas(64) inline constexpr float kExpTableF32[kExpTableSize] = {
    0x1.000000p+0f, 0x1.0b5586p+0f, 0x1.172b84p+0f, 0x1.2387a6p+0f, 0x1.306fe0p+0f, 0x1.3dea64p+0f,
    0x1.4bfdaep+0f, 0x1.5ab07ep+0f, 0x1.6a09e6p+0f, 0x1.7a1148p+0f, 0x1.8ace54p+0f, 0x1.9c4918p+0f,
    0x1.ae89fap+0f, 0x1.c199bep+0f, 0x1.d5818ep+0f, 0x1.ea4afap+0f,
};
inline constexpr float kExpPolynomialF32[4] = {0x1.000000p+0f, 0x1.62e430p-5f, 0x1.ec00ccp-11f,
                                               0x1.c6add2p-17f};

// The argument is clamped to [-30, 30]: below, 1 + 2^x rounds to exactly 1 in float; above,
// the conductance is under 1e-9 w. Products of three such denominators stay below 2^92, so the
// sums are rescaled after every third synapse (float's largest power of two is 2^127).
inline constexpr float kExpClampF32 = 30.0f;
inline constexpr float kTableClampF32 = kExpClampF32 * kExpTableSize;
inline constexpr int kRescaleEveryF32 = 3;
inline constexpr float kRoundShifterF32 = 0x1.8p23f;

// As ExpTableBits: entry i less (i << 19), so that adding n << 19 (mod 2^32) adds n >> 4 to
// the exponent field (float's mantissa has 23 bits).
struct ExpTableBitsF32 {
  alignas(64) unsigned bits[kExpTableSize];
};
inline constexpr ExpTableBitsF32 kExpTableBitsF32 = [] {
  ExpTableBitsF32 t{};
  for (int i = 0; i < kExpTableSize; ++i)
    t.bits[i] = __builtin_bit_cast(unsigned, kExpTableF32[i]) - (static_cast<unsigned>(i) << 19);
  return t;
}();

// 2^x from t = 16 x for every lane of N vectors: scale and poly, 2^x = scale * poly.
template <class V, int N>
inline void exp2_parts_f32(V (&t)[N], V (&scale)[N], V (&poly)[N]) {
  constexpr const float* c = kExpPolynomialF32;
  V f[N];
  for (int i = 0; i < N; ++i) t[i] = V::clamp(t[i], kTableClampF32);
  for (int i = 0; i < N; ++i) f[i] = V::fraction(t[i]);
  for (int i = 0; i < N; ++i) poly[i] = V::fma(V::set(c[3]), f[i], V::set(c[2]));
  for (int i = 0; i < N; ++i) poly[i] = V::fma(poly[i], f[i], V::set(c[1]));
  for (int i = 0; i < N; ++i) poly[i] = V::fma(poly[i], f[i], V::set(c[0]));
  for (int i = 0; i < N; ++i) scale[i] = V::table_power(t[i] + V::set(kRoundShifterF32));
}

template <class V>
inline V exp2_f32(V x) {
  V t[1] = {x * V::set(static_cast<float>(kExpTableSize))}, scale[1], poly[1];
  exp2_parts_f32<V, 1>(t, scale, poly);
  return scale[0] * poly[0];
}

// q = 1 + 2^x from t = a v + b = 16 x; on return t holds q.
template <class V, int N>
inline void denominators_f32(V (&t)[N]) {
  V scale[N], poly[N];
  exp2_parts_f32<V, N>(t, scale, poly);
  for (int i = 0; i < N; ++i) t[i] = V::fma(scale[i], poly[i], V::set(1.0f));
}

// Scratch of a group of B blocks of L lanes, all floats.
template <int B, int L>
struct ScratchF32 {
  float* shadow_;  // [neurons][B][L]: the potentials rounded to float
  float* rest_;    // [m][B][L]: r of each integrated neuron, from the old potentials
  float* fixed_;   // [m][3][B][L]: its constant-source sums (num, den, common)
  float* q_;       // [chemical][B][L]
  ScratchF32(const ProgramF32& p, float* scratch)
      : shadow_(scratch),
        rest_(shadow_ + static_cast<long>(B) * p.neurons * L),
        fixed_(rest_ + static_cast<long>(B) * p.integrated_count * L),
        q_(fixed_ + 3L * B * p.integrated_count * L) {}
  float* shadow(int i, int b) const { return shadow_ + (static_cast<long>(i) * B + b) * L; }
  float* rest(int j, int b) const { return rest_ + (static_cast<long>(j) * B + b) * L; }
  float* fixed(int j, int part, int b) const {
    return fixed_ + ((static_cast<long>(j) * 3 + part) * B + b) * L;
  }
  float* q(int k, int b) const { return q_ + (static_cast<long>(k) * B + b) * L; }
};

// Where the kernels' numbers come from. SharedNumbersF32: one circuit's, the same in every lane
// (broadcast). LaneNumbersF32: each lane's own (a batch whose lanes run different circuits of
// one structure, laid out as lane_layout_f32() says). Both give every lane the numbers its own
// circuit has, so a lane's operations, and results, are those of its circuit run alone.
struct SharedNumbersF32 {
  const float* field[kFieldsF32];
  explicit SharedNumbersF32(const ProgramF32& p)
      : field{p.leak, p.den0, p.lin, p.chem_a, p.chem_b, p.chem_w, p.chem_we, p.gap_w} {}
  template <class V, int B>
  void get(int f, int i, V (&out)[B]) const {
    const V x = V::set(field[f][i]);
    for (int b = 0; b < B; ++b) out[b] = x;
  }
  // By value, as the circuit's own batch decides: we = w E is 0 for an excitatory synapse and
  // for an inhibitory one of weight 0.
  bool excitatory(const ProgramF32& p, int k) const { return p.chem_we[k] == 0.0f; }
};

struct LaneNumbersF32 {
  const float* first;  // the group's first block
  LaneLayoutF32 layout;
  template <class V, int B>
  void get(int f, int i, V (&out)[B]) const {
    const float* at = first + layout.offset[f] + static_cast<long>(i) * V::lanes;
    for (int b = 0; b < B; ++b) out[b] = V::load(at + b * layout.stride);
  }
  // By kind: an inhibitory synapse of weight 0 has we = -0 in its lane (lane_layout_f32), and
  // fma(num, q, -0 * common) is num * q exactly, the excitatory path's value.
  bool excitatory(const ProgramF32& p, int k) const { return p.chem_excitatory[k] != 0; }
};

template <class V, int B, class N>
inline void store_denominators_f32(const ProgramF32& p, const N& n,
                                   const ScratchF32<B, V::lanes>& at, int begin, int end) {
  for (int k = begin; k < end; ++k) {
    V a[B], bias[B];
    n.template get<V, B>(kFieldA, k, a);
    n.template get<V, B>(kFieldB, k, bias);
    V t[B];
    for (int b = 0; b < B; ++b) t[b] = V::fma(a[b], V::load(at.shadow(p.chem_src[k], b)), bias[b]);
    denominators_f32<V, B>(t);
    for (int b = 0; b < B; ++b) V::store(at.q(k, b), t[b]);
  }
}

template <class V, int B, class N>
inline void add_synapses_f32(const ProgramF32& p, const N& n, const ScratchF32<B, V::lanes>& at,
                             int begin, int end, NeuronSums<V> (&s)[B]) {
  for (int k = begin; k < end; ++k) {
    V w[B], we[B];
    n.template get<V, B>(kFieldW, k, w);
    n.template get<V, B>(kFieldWe, k, we);
    const bool excitatory = n.excitatory(p, k);
    for (int b = 0; b < B; ++b) add_synapse(s[b], V::load(at.q(k, b)), w[b], we[b], excitatory);
    if ((k - begin) % kRescaleEveryF32 == kRescaleEveryF32 - 1)
      for (int b = 0; b < B; ++b) rescale(s[b]);
  }
}

// Once per environment step: the sums over the constant-source synapses from (0, 0, 1),
// scaled so that the common denominator is in [1, 2).
template <class V, int B, class N>
inline void store_fixed_sums_f32(const ProgramF32& p, const N& n,
                                 const ScratchF32<B, V::lanes>& at) {
  for (int j = 0; j < p.integrated_count; ++j) {
    store_denominators_f32<V, B>(p, n, at, p.chem_begin[j], p.chem_vary[j]);
    NeuronSums<V> s[B];
    for (int b = 0; b < B; ++b) s[b] = {V::set(0.0f), V::set(0.0f), V::set(1.0f)};
    add_synapses_f32<V, B>(p, n, at, p.chem_begin[j], p.chem_vary[j], s);
    for (int b = 0; b < B; ++b) {
      rescale(s[b]);
      V::store(at.fixed(j, 0, b), s[b].num);
      V::store(at.fixed(j, 1, b), s[b].den);
      V::store(at.fixed(j, 2, b), s[b].common);
    }
  }
}

// One solver step of B blocks, in the two phases of step_blocks (kernel_impl.hpp).
template <class V, int B, class N>
inline void step_blocks_f32(const ProgramF32& p, const N& n, double* state,
                            const ScratchF32<B, V::lanes>& at) {
  constexpr int L = V::lanes;
  const long block = static_cast<long>(p.neurons) * L;
  for (int j = 0; j < p.integrated_count; ++j) {
    store_denominators_f32<V, B>(p, n, at, p.chem_vary[j], p.chem_begin[j + 1]);
    V r[B];
    n.template get<V, B>(kFieldLeak, j, r);
    for (int k = p.gap_begin[j]; k < p.gap_begin[j + 1]; ++k) {
      V w[B];
      n.template get<V, B>(kFieldGapW, k, w);
      for (int b = 0; b < B; ++b) r[b] = V::fma(w[b], V::load(at.shadow(p.gap_other[k], b)), r[b]);
    }
    V lin[B];
    n.template get<V, B>(kFieldLin, j, lin);
    for (int b = 0; b < B; ++b)
      V::store(at.rest(j, b), V::fnma(lin[b], V::load(at.shadow(p.integrated[j], b)), r[b]));
  }
  for (int j = 0; j < p.integrated_count; ++j) {
    NeuronSums<V> s[B];
    for (int b = 0; b < B; ++b)
      s[b] = {V::load(at.fixed(j, 0, b)), V::load(at.fixed(j, 1, b)), V::load(at.fixed(j, 2, b))};
    add_synapses_f32<V, B>(p, n, at, p.chem_vary[j], p.chem_begin[j + 1], s);
    V den0[B];
    n.template get<V, B>(kFieldDen0, j, den0);
    const int self = p.integrated[j];
    for (int b = 0; b < B; ++b) {
      const V v = V::load(at.shadow(self, b));
      const V numerator =
          V::fma(s[b].common, V::load(at.rest(j, b)), V::fnma(v, s[b].den, s[b].num));
      const V change = numerator / V::fma(den0[b], s[b].common, s[b].den);
      V::store(at.shadow(self, b),
               V::add_to_double(state + b * block + static_cast<long>(self) * L, change));
    }
  }
}

template <class V, int B, class N>
inline void advance_group_f32(const ProgramF32& program, const N& n, double* state,
                              float* scratch) {
  const ProgramF32 p = program;  // a local copy: the stores below cannot alias it
  constexpr int L = V::lanes;
  const long block = static_cast<long>(p.neurons) * L;
  const ScratchF32<B, L> at(p, scratch);
  for (int i = 0; i < p.neurons; ++i)
    for (int b = 0; b < B; ++b)
      V::store(at.shadow(i, b), V::load_double(state + b * block + static_cast<long>(i) * L));
  store_fixed_sums_f32<V, B>(p, n, at);
  for (int u = 0; u < p.unfolds; ++u) step_blocks_f32<V, B>(p, n, state, at);
}

template <class V>
inline void advance_f32(const ProgramF32& p, double* state, float* scratch, int blocks) {
  const long block = static_cast<long>(p.neurons) * V::lanes;
  const SharedNumbersF32 numbers(p);
  in_groups(blocks, [&](auto group, int first) {
    advance_group_f32<V, decltype(group)::value>(p, numbers, state + first * block, scratch);
  });
}

// `lane_numbers` as lane_layout_f32(p, V::lanes) lays them out, `blocks` blocks of them.
template <class V>
inline void advance_f32_lanes(const ProgramF32& p, const float* lane_numbers, double* state,
                              float* scratch, int blocks) {
  const long block = static_cast<long>(p.neurons) * V::lanes;
  const LaneLayoutF32 layout = lane_layout_f32(p, V::lanes);
  in_groups(blocks, [&](auto group, int first) {
    const LaneNumbersF32 numbers{lane_numbers + first * layout.stride, layout};
    advance_group_f32<V, decltype(group)::value>(p, numbers, state + first * block, scratch);
  });
}

// The scalar form, one lane.
struct ScalarF32 {
  static constexpr int lanes = 1;
  float x;
  static ScalarF32 set(float a) { return {a}; }
  static ScalarF32 load(const float* p) { return {*p}; }
  static void store(float* p, ScalarF32 a) { *p = a.x; }
  friend ScalarF32 operator+(ScalarF32 a, ScalarF32 b) { return {a.x + b.x}; }
  friend ScalarF32 operator*(ScalarF32 a, ScalarF32 b) { return {a.x * b.x}; }
  friend ScalarF32 operator/(ScalarF32 a, ScalarF32 b) { return {a.x / b.x}; }
  static ScalarF32 fma(ScalarF32 a, ScalarF32 b, ScalarF32 c) {
    return {__builtin_fmaf(a.x, b.x, c.x)};
  }
  static ScalarF32 fnma(ScalarF32 a, ScalarF32 b, ScalarF32 c) {
    return {__builtin_fmaf(-a.x, b.x, c.x)};
  }
  static ScalarF32 clamp(ScalarF32 t, float c) {  // minss, then maxss; NaN gives c
    const float upper = t.x < c ? t.x : c;
    return {upper > -c ? upper : -c};
  }
  static ScalarF32 fraction(ScalarF32 a) { return {a.x - std::nearbyint(a.x)}; }
  static ScalarF32 table_power(ScalarF32 kd) {
    const auto n = __builtin_bit_cast(unsigned, kd.x);
    return {__builtin_bit_cast(float, kExpTableBitsF32.bits[n & 15] + (n << 19))};
  }
  static ScalarF32 inverse_power_of_two(ScalarF32 q) {
    const auto bits = 0x7f000000u - (__builtin_bit_cast(unsigned, q.x) & 0x7f800000u);
    return {__builtin_bit_cast(float, bits)};
  }
  static ScalarF32 load_double(const double* p) { return {static_cast<float>(*p)}; }
  static ScalarF32 add_to_double(double* p, ScalarF32 change) {
    *p += static_cast<double>(change.x);
    return {static_cast<float>(*p)};
  }
};

}  // namespace
}  // namespace ncp::engine
