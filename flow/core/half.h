// half.h — IEEE binary16 and bfloat16 to and from float32, bit-exact and without CPU extensions.
// The model file widens stored halves with these; the packed float16 weights (layers/half_matrix.h)
// are rounded with float_to_half, so both agree on every value.
#pragma once
#include <cstdint>

namespace flow {

float bits_to_float(uint32_t bits);
float half_to_float(uint16_t h);  // exact: subnormals, infinities and NaN included
uint16_t float_to_half(float f);  // round to nearest even; overflow gives infinity
uint16_t float_to_bf16(float f);  // round to nearest even; NaN stays NaN
inline float round_to_half(float f) { return half_to_float(float_to_half(f)); }

}  // namespace flow
