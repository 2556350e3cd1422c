// AVX2 + FMA kernels (compiled with -mavx2 -mfma; called only after the CPU check).
#include <immintrin.h>

#include "engine/kernel_f32.hpp"

namespace ncp::engine {
namespace {

struct V256 {
  static constexpr int lanes = 4;
  __m256d x;
  static V256 set(double a) { return {_mm256_set1_pd(a)}; }
  static V256 load(const double* p) { return {_mm256_loadu_pd(p)}; }
  static void store(double* p, V256 a) { _mm256_storeu_pd(p, a.x); }
  friend V256 operator+(V256 a, V256 b) { return {_mm256_add_pd(a.x, b.x)}; }
  [[maybe_unused]] friend V256 operator-(V256 a, V256 b) { return {_mm256_sub_pd(a.x, b.x)}; }
  friend V256 operator*(V256 a, V256 b) { return {_mm256_mul_pd(a.x, b.x)}; }
  friend V256 operator/(V256 a, V256 b) { return {_mm256_div_pd(a.x, b.x)}; }
  static V256 fma(V256 a, V256 b, V256 c) { return {_mm256_fmadd_pd(a.x, b.x, c.x)}; }
  // min_pd returns its second operand when either is NaN: NaN gives c.
  static V256 clamp(V256 t, double c) {
    return {_mm256_max_pd(_mm256_min_pd(t.x, _mm256_set1_pd(c)), _mm256_set1_pd(-c))};
  }
  static V256 fraction(V256 a) {
    return {
        _mm256_sub_pd(a.x, _mm256_round_pd(a.x, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC))};
  }
  static V256 table_power(V256 kd) {
    const __m256i n = _mm256_castpd_si256(kd.x);
    const __m256i index = _mm256_and_si256(n, _mm256_set1_epi64x(kExpTableSize - 1));
    const __m256i table =
        _mm256_i64gather_epi64(reinterpret_cast<const long long*>(kExpTableBits.bits), index, 8);
    return {_mm256_castsi256_pd(_mm256_add_epi64(table, _mm256_slli_epi64(n, 48)))};
  }
  static V256 inverse_power_of_two(V256 q) {
    const __m256i exponent =
        _mm256_and_si256(_mm256_castpd_si256(q.x), _mm256_set1_epi64x(0x7ff0000000000000LL));
    return {
        _mm256_castsi256_pd(_mm256_sub_epi64(_mm256_set1_epi64x(0x7fe0000000000000LL), exponent))};
  }
};

// Eight floats.
struct V256F {
  static constexpr int lanes = 8;
  __m256 x;
  static V256F set(float a) { return {_mm256_set1_ps(a)}; }
  static V256F load(const float* p) { return {_mm256_loadu_ps(p)}; }
  static void store(float* p, V256F a) { _mm256_storeu_ps(p, a.x); }
  friend V256F operator+(V256F a, V256F b) { return {_mm256_add_ps(a.x, b.x)}; }
  friend V256F operator*(V256F a, V256F b) { return {_mm256_mul_ps(a.x, b.x)}; }
  friend V256F operator/(V256F a, V256F b) { return {_mm256_div_ps(a.x, b.x)}; }
  static V256F fma(V256F a, V256F b, V256F c) { return {_mm256_fmadd_ps(a.x, b.x, c.x)}; }
  static V256F fnma(V256F a, V256F b, V256F c) { return {_mm256_fnmadd_ps(a.x, b.x, c.x)}; }
  static V256F clamp(V256F t, float c) {  // as V256::clamp: NaN gives c
    return {_mm256_max_ps(_mm256_min_ps(t.x, _mm256_set1_ps(c)), _mm256_set1_ps(-c))};
  }
  static V256F fraction(V256F a) {
    return {
        _mm256_sub_ps(a.x, _mm256_round_ps(a.x, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC))};
  }
  // Entries n & 7 of both table halves, then the upper one where bit 3 of n is set.
  static V256F table_power(V256F kd) {
    const __m256i n = _mm256_castps_si256(kd.x);
    const auto* bits = reinterpret_cast<const __m256i*>(kExpTableBitsF32.bits);
    const __m256 low = _mm256_permutevar8x32_ps(_mm256_castsi256_ps(_mm256_load_si256(bits)), n);
    const __m256 high =
        _mm256_permutevar8x32_ps(_mm256_castsi256_ps(_mm256_load_si256(bits + 1)), n);
    const __m256 upper = _mm256_castsi256_ps(_mm256_slli_epi32(n, 28));  // bit 3 -> sign
    const __m256i table = _mm256_castps_si256(_mm256_blendv_ps(low, high, upper));
    return {_mm256_castsi256_ps(_mm256_add_epi32(table, _mm256_slli_epi32(n, 19)))};
  }
  static V256F inverse_power_of_two(V256F q) {
    const __m256i exponent =
        _mm256_and_si256(_mm256_castps_si256(q.x), _mm256_set1_epi32(0x7f800000));
    return {_mm256_castsi256_ps(_mm256_sub_epi32(_mm256_set1_epi32(0x7f000000), exponent))};
  }
  static V256F load_double(const double* p) {
    return {_mm256_set_m128(_mm256_cvtpd_ps(_mm256_loadu_pd(p + 4)),
                            _mm256_cvtpd_ps(_mm256_loadu_pd(p)))};
  }
  static V256F add_to_double(double* p, V256F change) {
    const __m256d low =
        _mm256_add_pd(_mm256_loadu_pd(p), _mm256_cvtps_pd(_mm256_castps256_ps128(change.x)));
    const __m256d high =
        _mm256_add_pd(_mm256_loadu_pd(p + 4), _mm256_cvtps_pd(_mm256_extractf128_ps(change.x, 1)));
    _mm256_storeu_pd(p, low);
    _mm256_storeu_pd(p + 4, high);
    return {_mm256_set_m128(_mm256_cvtpd_ps(high), _mm256_cvtpd_ps(low))};
  }
};

}  // namespace

void advance_f32_avx2(const ProgramF32& program, double* state, float* scratch, int blocks) {
  advance_f32<V256F>(program, state, scratch, blocks);
}

void advance_f32_lanes_avx2(const ProgramF32& program, const float* lane_numbers, double* state,
                            float* scratch, int blocks) {
  advance_f32_lanes<V256F>(program, lane_numbers, state, scratch, blocks);
}

void advance_f32_lane_fma(const ProgramF32& program, double* state, float* scratch, int blocks) {
  advance_f32<ScalarF32>(program, state, scratch, blocks);
}

void advance_avx2(const Program& program, double* state, double* scratch, int blocks) {
  advance<V256>(program, state, scratch, blocks);
}

void advance_lane_fma(const Program& program, double* state, double* scratch, int blocks) {
  advance<Scalar>(program, state, scratch, blocks);
}

}  // namespace ncp::engine
