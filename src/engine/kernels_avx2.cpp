// AVX2 + FMA kernels (compiled with -mavx2 -mfma; called only after the CPU check).
#include <immintrin.h>

#include "engine/kernel_impl.hpp"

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

}  // namespace

void advance_avx2(const Program& program, double* state, double* scratch, int blocks) {
  advance<V256>(program, state, scratch, blocks);
}

void advance_lane_fma(const Program& program, double* state, double* scratch, int blocks) {
  advance<Scalar>(program, state, scratch, blocks);
}

}  // namespace ncp::engine
