// AVX-512 kernels (compiled with -mavx512f; called only after the CPU check).
#include <immintrin.h>

#include "engine/kernel_f32.hpp"

namespace ncp::engine {
namespace {

struct V512 {
  static constexpr int lanes = 8;
  __m512d x;
  static V512 set(double a) { return {_mm512_set1_pd(a)}; }
  static V512 load(const double* p) { return {_mm512_loadu_pd(p)}; }
  static void store(double* p, V512 a) { _mm512_storeu_pd(p, a.x); }
  friend V512 operator+(V512 a, V512 b) { return {_mm512_add_pd(a.x, b.x)}; }
  [[maybe_unused]] friend V512 operator-(V512 a, V512 b) { return {_mm512_sub_pd(a.x, b.x)}; }
  friend V512 operator*(V512 a, V512 b) { return {_mm512_mul_pd(a.x, b.x)}; }
  friend V512 operator/(V512 a, V512 b) { return {_mm512_div_pd(a.x, b.x)}; }
  static V512 fma(V512 a, V512 b, V512 c) { return {_mm512_fmadd_pd(a.x, b.x, c.x)}; }
  // vrangepd (AVX-512DQ), one instruction: min(|t|, c) with the sign of t; NaN gives c.
  static V512 clamp(V512 t, double c) {
    constexpr int kMinAbsoluteSignOfFirst = 0b0010;
    return {_mm512_range_pd(t.x, _mm512_set1_pd(c), kMinAbsoluteSignOfFirst)};
  }
  // vreducepd: t - round(t) in one instruction (AVX-512DQ), the same exact value.
  static V512 fraction(V512 a) {
    return {_mm512_reduce_pd(a.x, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC)};
  }
  static V512 table_power(V512 kd) {
    const __m512i n = _mm512_castpd_si512(kd.x);
    // vpermt2q picks by the low 4 bits of each index: n & 15.
    const __m512i table = _mm512_permutex2var_epi64(_mm512_load_si512(kExpTableBits.bits), n,
                                                    _mm512_load_si512(kExpTableBits.bits + 8));
    return {_mm512_castsi512_pd(_mm512_add_epi64(table, _mm512_slli_epi64(n, 48)))};
  }
  static V512 inverse_power_of_two(V512 q) {
    const __m512i exponent =
        _mm512_and_si512(_mm512_castpd_si512(q.x), _mm512_set1_epi64(0x7ff0000000000000LL));
    return {
        _mm512_castsi512_pd(_mm512_sub_epi64(_mm512_set1_epi64(0x7fe0000000000000LL), exponent))};
  }
};

// The zero-masked conversion: the plain intrinsic's undefined pass-through trips GCC 12's
// -Wuninitialized.
__m256 cvtpd_ps(__m512d a) {
  return _mm512_maskz_cvtpd_ps(0xff, a);
}

// Sixteen floats.
struct V512F {
  static constexpr int lanes = 16;
  __m512 x;
  static V512F set(float a) { return {_mm512_set1_ps(a)}; }
  static V512F load(const float* p) { return {_mm512_loadu_ps(p)}; }
  static void store(float* p, V512F a) { _mm512_storeu_ps(p, a.x); }
  friend V512F operator+(V512F a, V512F b) { return {_mm512_add_ps(a.x, b.x)}; }
  friend V512F operator*(V512F a, V512F b) { return {_mm512_mul_ps(a.x, b.x)}; }
  friend V512F operator/(V512F a, V512F b) { return {_mm512_div_ps(a.x, b.x)}; }
  static V512F fma(V512F a, V512F b, V512F c) { return {_mm512_fmadd_ps(a.x, b.x, c.x)}; }
  static V512F fnma(V512F a, V512F b, V512F c) { return {_mm512_fnmadd_ps(a.x, b.x, c.x)}; }
  static V512F clamp(V512F t, float c) {  // as V512::clamp
    constexpr int kMinAbsoluteSignOfFirst = 0b0010;
    return {_mm512_range_ps(t.x, _mm512_set1_ps(c), kMinAbsoluteSignOfFirst)};
  }
  static V512F fraction(V512F a) {
    return {_mm512_reduce_ps(a.x, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC)};
  }
  static V512F table_power(V512F kd) {
    const __m512i n = _mm512_castps_si512(kd.x);
    // vpermd picks by the low 4 bits of each index: n & 15.
    const __m512i table = _mm512_permutexvar_epi32(n, _mm512_load_si512(kExpTableBitsF32.bits));
    return {_mm512_castsi512_ps(_mm512_add_epi32(table, _mm512_slli_epi32(n, 19)))};
  }
  static V512F inverse_power_of_two(V512F q) {
    const __m512i exponent =
        _mm512_and_si512(_mm512_castps_si512(q.x), _mm512_set1_epi32(0x7f800000));
    return {_mm512_castsi512_ps(_mm512_sub_epi32(_mm512_set1_epi32(0x7f000000), exponent))};
  }
  static V512F load_double(const double* p) {
    const __m256 low = cvtpd_ps(_mm512_loadu_pd(p));
    const __m256 high = cvtpd_ps(_mm512_loadu_pd(p + 8));
    return {_mm512_insertf32x8(_mm512_castps256_ps512(low), high, 1)};
  }
  static V512F add_to_double(double* p, V512F change) {
    const __m512d low =
        _mm512_add_pd(_mm512_loadu_pd(p), _mm512_cvtps_pd(_mm512_castps512_ps256(change.x)));
    const __m512d high =
        _mm512_add_pd(_mm512_loadu_pd(p + 8), _mm512_cvtps_pd(_mm512_extractf32x8_ps(change.x, 1)));
    _mm512_storeu_pd(p, low);
    _mm512_storeu_pd(p + 8, high);
    return {_mm512_insertf32x8(_mm512_castps256_ps512(cvtpd_ps(low)), cvtpd_ps(high), 1)};
  }
};

__m512i load_index(const std::int64_t* p) {
  return _mm512_loadu_si512(p);
}

// Potentials of neurons 0-7 in `low`, 8-15 in `high`; picks one per lane by index.
V512 pick(__m512d low, const std::int64_t* index, __m512d high) {
  return {_mm512_permutex2var_pd(low, load_index(index), high)};
}

}  // namespace

void advance_f32_avx512(const ProgramF32& program, double* state, float* scratch, int blocks) {
  advance_f32<V512F>(program, state, scratch, blocks);
}

void advance_f32_lanes_avx512(const ProgramF32& program, const float* lane_numbers, double* state,
                              float* scratch, int blocks) {
  advance_f32_lanes<V512F>(program, lane_numbers, state, scratch, blocks);
}

void advance_avx512(const Program& program, double* state, double* scratch, int blocks) {
  advance<V512>(program, state, scratch, blocks);
}

// Calls kernel.operator()<K>() with K = count for the small counts, K = -1 otherwise: the
// float32 single-rollout kernel's loop over a neuron's varying-source synapses then unrolls,
// and keeps its rescale state in registers, for the circuits of the paper (TW: at most 4 such
// synapses). The float64 kernel, which rescales after every 8th, compiles well without it
// (measured: templated the same way it ran no faster).
template <class Kernel>
void with_small_count(int count, const Kernel& kernel) {
  switch (count) {
    case 1:
      return kernel.template operator()<1>();
    case 2:
      return kernel.template operator()<2>();
    case 3:
      return kernel.template operator()<3>();
    case 4:
      return kernel.template operator()<4>();
    case 5:
      return kernel.template operator()<5>();
    case 6:
      return kernel.template operator()<6>();
    default:
      return kernel.template operator()<-1>();
  }
}

// Lane j is integrated neuron j; its operations are those of step_blocks() for that neuron,
// in the same order, so the result is bit-identical to the batched kernels.
void advance_registers_avx512(const RegisterProgram& r, double* potentials) {
  __m512d low = _mm512_load_pd(potentials), high = _mm512_load_pd(potentials + 8);
  const V512 cm_dt = V512::load(r.self_weight), leak = V512::load(r.leak),
             den0 = V512::load(r.den0);
  const __m512i back_low = load_index(r.back_index), back_high = load_index(r.back_index + 8);
  const auto mask_low = static_cast<__mmask8>(r.back_mask & 0xffu);
  const auto mask_high = static_cast<__mmask8>(r.back_mask >> 8);
  const auto add_slots = [&](NeuronSums<V512>& sums, int begin, int end) {
    for (int s = begin; s < end; ++s) {
      const long at = static_cast<long>(s) * kRegisterLanes;
      const V512 q = synapse_denominator(
          V512::load(r.chem_a + at), pick(low, r.chem_index + at, high), V512::load(r.chem_b + at));
      add_synapse(sums, q, V512::load(r.chem_w + at), V512::load(r.chem_we + at), false);
      if ((s - begin) % kRescaleEvery == kRescaleEvery - 1) rescale(sums);
    }
  };
  // Constant sources, once per environment step, as store_fixed_sums() does.
  NeuronSums<V512> fixed{V512::set(0.0), V512::set(0.0), V512::set(1.0)};
  add_slots(fixed, 0, r.fixed_slots);
  fixed.den = V512::fma(den0, fixed.common, fixed.den);
  rescale(fixed);
  for (int u = 0; u < r.unfolds; ++u) {
    V512 num = V512::fma(cm_dt, pick(low, r.self_index, high), leak);
    for (int g = 0; g < r.gap_slots; ++g) {
      const long at = static_cast<long>(g) * kRegisterLanes;
      num = V512::fma(V512::load(r.gap_w + at), pick(low, r.gap_index + at, high), num);
    }
    NeuronSums<V512> sums{V512::fma(num, fixed.common, fixed.num), fixed.den, fixed.common};
    add_slots(sums, r.fixed_slots, r.chem_slots);
    const V512 next = sums.num / sums.den;
    low = _mm512_mask_permutexvar_pd(low, mask_low, back_low, next.x);
    high = _mm512_mask_permutexvar_pd(high, mask_high, back_high, next.x);
  }
  _mm512_store_pd(potentials, low);
  _mm512_store_pd(potentials + 8, high);
}

// Potentials (as floats) of neurons 0-15 in `low`, 16-31 in `high`; picks one per lane.
V512F pick_f32(__m512 low, const std::int32_t* index, __m512 high) {
  return {_mm512_permutex2var_ps(low, _mm512_loadu_si512(index), high)};
}

V512F to_floats(__m512d low, __m512d high) {
  return {_mm512_insertf32x8(_mm512_castps256_ps512(cvtpd_ps(low)), cvtpd_ps(high), 1)};
}

// Lane j is integrated neuron j; its operations are those of step_blocks_f32() for that neuron,
// in the same order (kernel_f32.hpp), so the result is bit-identical to the batched kernels.
// The lanes' own potentials are kept in double in two registers (lanes 0-7, 8-15); a circuit
// of at most 8 integrated neurons (TW, the parking circuits) needs only the first, which takes
// a lane extraction, a conversion and an insertion off each unfold's critical path.
// kVarying, the varying-source slots, is a constant where it is small, so that the unfold's
// synapse loop unrolls and keeps its state in registers (-1: read from the program).
template <bool kUpperLanes, int kVarying>
void advance_registers_f32(const RegisterProgramF32& r, double* potentials) {
  __m512 low = to_floats(_mm512_load_pd(potentials), _mm512_load_pd(potentials + 8)).x;
  __m512 high = to_floats(_mm512_load_pd(potentials + 16), _mm512_load_pd(potentials + 24)).x;
  const __m256i self_low = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r.self_index));
  const __m256i self_high = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(r.self_index + 8));
  __m512d own_low = _mm512_mask_i32gather_pd(_mm512_setzero_pd(), 0xff, self_low, potentials, 8);
  __m512d own_high = _mm512_setzero_pd();
  if constexpr (kUpperLanes)
    own_high = _mm512_mask_i32gather_pd(_mm512_setzero_pd(), 0xff, self_high, potentials, 8);
  const V512F lin = V512F::load(r.self_weight), leak = V512F::load(r.leak),
              den0 = V512F::load(r.den0);
  const __m512i back_low = _mm512_loadu_si512(r.back_index);
  const __m512i back_high = _mm512_loadu_si512(r.back_index + 16);
  const auto mask_low = static_cast<__mmask16>(r.back_mask & 0xffffu);
  const auto mask_high = static_cast<__mmask16>(r.back_mask >> 16);
  // A rescale due after a synapse is folded into the next one: with s a power of two,
  // (den s) q + w (common s) = den (q s) + w (common s) exactly, so the sums are those of
  // rescale() bit for bit and the den chain waits for no multiplication by s.
  const auto add_slots = [&](NeuronSums<V512F>& sums, int begin, int end) {
    bool pending = false;
    V512F scale = V512F::set(1.0f);
#pragma GCC unroll 8
    for (int s = begin; s < end; ++s) {
      const long at = static_cast<long>(s) * kRegisterLanesF32;
      V512F t[1] = {V512F::fma(V512F::load(r.chem_a + at), pick_f32(low, r.chem_index + at, high),
                               V512F::load(r.chem_b + at))};
      denominators_f32<V512F, 1>(t);
      const V512F w = V512F::load(r.chem_w + at), we = V512F::load(r.chem_we + at);
      if (pending) {  // add_synapse() after rescale(), as said above
        const V512F q = t[0] * scale, common = sums.common * scale;
        sums.den = V512F::fma(sums.den, q, w * common);
        sums.num = V512F::fma(sums.num, q, we * common);
        sums.common = sums.common * q;
        pending = false;
      } else {
        add_synapse(sums, t[0], w, we, false);
      }
      if ((s - begin) % kRescaleEveryF32 == kRescaleEveryF32 - 1) {
        scale = V512F::inverse_power_of_two(sums.common);
        pending = true;
      }
    }
    if (pending) {
      sums.num = sums.num * scale;
      sums.den = sums.den * scale;
      sums.common = sums.common * scale;
    }
  };
  NeuronSums<V512F> fixed{V512F::set(0.0f), V512F::set(0.0f), V512F::set(1.0f)};
  add_slots(fixed, 0, r.fixed_slots);
  rescale(fixed);
  for (int u = 0; u < r.unfolds; ++u) {
    const V512F v = pick_f32(low, r.self_index, high);
    V512F rest = leak;
    for (int g = 0; g < r.gap_slots; ++g) {
      const long at = static_cast<long>(g) * kRegisterLanesF32;
      rest = V512F::fma(V512F::load(r.gap_w + at), pick_f32(low, r.gap_index + at, high), rest);
    }
    rest = V512F::fnma(lin, v, rest);
    NeuronSums<V512F> sums = fixed;
    add_slots(sums, r.fixed_slots, kVarying < 0 ? r.chem_slots : r.fixed_slots + kVarying);
    const V512F numerator = V512F::fma(sums.common, rest, V512F::fnma(v, sums.den, sums.num));
    const V512F change = numerator / V512F::fma(den0, sums.common, sums.den);
    own_low = _mm512_add_pd(own_low, _mm512_cvtps_pd(_mm512_castps512_ps256(change.x)));
    __m512 next;
    if constexpr (kUpperLanes) {
      own_high = _mm512_add_pd(own_high, _mm512_cvtps_pd(_mm512_extractf32x8_ps(change.x, 1)));
      next = to_floats(own_low, own_high).x;
    } else {
      next = _mm512_castps256_ps512(cvtpd_ps(own_low));  // lanes 8-15 are never read
    }
    low = _mm512_mask_permutexvar_ps(low, mask_low, back_low, next);
    high = _mm512_mask_permutexvar_ps(high, mask_high, back_high, next);
  }
  const auto lanes_low = static_cast<__mmask8>(r.lane_mask & 0xffu);
  const auto lanes_high = static_cast<__mmask8>((r.lane_mask >> 8) & 0xffu);
  _mm512_mask_i32scatter_pd(potentials, lanes_low, self_low, own_low, 8);
  if constexpr (kUpperLanes)
    _mm512_mask_i32scatter_pd(potentials, lanes_high, self_high, own_high, 8);
}

void advance_registers_f32_avx512(const RegisterProgramF32& r, double* potentials) {
  with_small_count(r.chem_slots - r.fixed_slots, [&]<int kVarying>() {
    if (r.lane_mask > 0xffu)
      advance_registers_f32<true, kVarying>(r, potentials);
    else
      advance_registers_f32<false, kVarying>(r, potentials);
  });
}

}  // namespace ncp::engine
