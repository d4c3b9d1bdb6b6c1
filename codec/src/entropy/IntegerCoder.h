// Entropy coding of signed integers (quantized residuals) with the range
// coder: zero / sign / Elias-gamma length in adaptive binary models, the
// bits below the leading one as bypass bits.  Contexts: the magnitude class
// of the previous value, so runs of zeros and of large values each learn
// their own statistics.  Not embedded: a stream decodes whole or not at all.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace awc {

std::vector<uint8_t> encodeIntegers(const int64_t* values, size_t n);
// Throws awc::Error (naming `what`) if the stream ends before n values.
void decodeIntegers(const uint8_t* data, size_t size, size_t n, int64_t* values, const std::string& what);

} // namespace awc
