#include "navforge/formats/half.h"

#include <cstring>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

// clang before 15 (Debian 12's, which builds the fuzz targets) has neither _Float16 on x86 nor
// the "f16c" feature test: there the conversions are done in integer arithmetic (round to
// nearest even, the same results) and without the F16C path.
#if defined(__clang__) && __clang_major__ < 15
#define NAVFORGE_SOFT_HALF 1
#endif

namespace navforge {
namespace {
#if defined(NAVFORGE_SOFT_HALF)
void float_to_half_scalar(const float* in, uint16_t* out, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    uint32_t x;
    std::memcpy(&x, &in[i], 4);
    const uint16_t sign = uint16_t((x >> 16) & 0x8000);
    x &= 0x7fffffff;
    uint16_t h;
    if (x >= 0x7f800000) {  // infinity or NaN (kept quiet)
      h = uint16_t(0x7c00 | (x > 0x7f800000 ? 0x200 | ((x >> 13) & 0x3ff) : 0));
    } else if (x >= 0x477ff000) {  // rounds past 65504
      h = 0x7c00;
    } else if (x < 0x38800000) {  // a half subnormal: |v| * 2^24 rounded to nearest even
      float v;
      std::memcpy(&v, &x, 4);
      h = uint16_t(__builtin_rintf(v * 16777216.0f));
    } else {
      const uint32_t mant = x & 0x7fffff, rem = mant & 0x1fff;
      h = uint16_t((((x >> 23) - 127 + 15) << 10) | (mant >> 13));
      if (rem > 0x1000 || (rem == 0x1000 && (h & 1))) ++h;  // a carry into the exponent is right
    }
    out[i] = uint16_t(sign | h);
  }
}

void half_to_float_scalar(const uint16_t* in, float* out, size_t n) {
  for (size_t i = 0; i < n; ++i) {
    const uint32_t h = in[i], sign = (h & 0x8000) << 16, exp = (h >> 10) & 0x1f, mant = h & 0x3ff;
    uint32_t x;
    if (exp == 0) {
      float v = float(mant) * (1.0f / 16777216.0f);  // zero or subnormal, exact
      std::memcpy(&x, &v, 4);
      x |= sign;
    } else if (exp == 31) {
      x = sign | 0x7f800000 | (mant << 13) | (mant ? 0x400000u : 0u);  // NaNs come out quiet, as F16C makes them
    } else {
      x = sign | ((exp - 15 + 127) << 23) | (mant << 13);
    }
    std::memcpy(&out[i], &x, 4);
  }
}
#else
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
#endif

#if defined(__x86_64__) && !defined(NAVFORGE_SOFT_HALF)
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
#if defined(__x86_64__) && !defined(NAVFORGE_SOFT_HALF)
  if (kHasF16c) return float_to_half_f16c(in, out, n);
#endif
  float_to_half_scalar(in, out, n);
}

void half_to_float(const uint16_t* in, float* out, size_t n) {
#if defined(__x86_64__) && !defined(NAVFORGE_SOFT_HALF)
  if (kHasF16c) return half_to_float_f16c(in, out, n);
#endif
  half_to_float_scalar(in, out, n);
}

}  // namespace navforge
