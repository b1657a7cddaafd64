#pragma once
// float32 <-> float16 (IEEE binary16, round to nearest even) for arrays. Uses the F16C
// instructions where the CPU has them (chosen at run time) and exact scalar conversion
// elsewhere; both give the same bits.
#include <cstddef>
#include <cstdint>

namespace navforge {

void float_to_half(const float* in, uint16_t* out, size_t n);
void half_to_float(const uint16_t* in, float* out, size_t n);

}  // namespace navforge
