#include "navforge/formats/half.h"

#include <cstring>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace navforge {
namespace {
void float_to_half_scalar(const float* in, uint16_t* out, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    _Float16 h = static_cast<_Float16>(in[i]);
    std::memcpy(&out[i], &h, 2);
  }
}

void half_to_float_scalar(const uint16_t* in, float* out, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    _Float16 h;
    std::memcpy(&h, &in[i], 2);
    out[i] = static_cast<float>(h);
  }
}

#if defined(__x86_64__)
__attribute__((target("avx,f16c"))) void float_to_half_f16c(const float* in, uint16_t* out, size_t n) {
  size_t i = 0;
  for (; i + 8 <= n; i += 8)
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + i),
                     _mm256_cvtps_ph(_mm256_loadu_ps(in + i), _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC));
  float_to_half_scalar(in + i, out + i, n - i);
}

__attribute__((target("avx,f16c"))) void half_to_float_f16c(const uint16_t* in, float* out, size_t n) {
  size_t i = 0;
  for (; i + 8 <= n; i += 8)
    _mm256_storeu_ps(out + i, _mm256_cvtph_ps(_mm_loadu_si128(reinterpret_cast<const __m128i*>(in + i))));
  half_to_float_scalar(in + i, out + i, n - i);
}

const bool kHasF16c = __builtin_cpu_supports("f16c") && __builtin_cpu_supports("avx");
#endif
}  // namespace

void float_to_half(const float* in, uint16_t* out, size_t n) {
#if defined(__x86_64__)
  if (kHasF16c) return float_to_half_f16c(in, out, n);
#endif
  float_to_half_scalar(in, out, n);
}

void half_to_float(const uint16_t* in, float* out, size_t n) {
#if defined(__x86_64__)
  if (kHasF16c) return half_to_float_f16c(in, out, n);
#endif
  half_to_float_scalar(in, out, n);
}

}  // namespace navforge
