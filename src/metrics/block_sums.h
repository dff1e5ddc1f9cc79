/* SPDX-License-Identifier: LGPL-2.1-or-later */
#pragma once

#include <cstdint>

namespace autoexposure {

/*
 * Sums of kFactor adjacent values, times @p scale: the working image's
 * column sums, gradient-ascent's clipped counts. A compile-time factor lets
 * the compiler vectorise the strided sums; the sums stay below 2^32 and,
 * for the small factors, below 2^24, so float holds them exactly.
 */
template<int kFactor, typename T>
inline __attribute__((always_inline)) void block_sums_fixed(const T *v, int out_width, float scale,
							     float *out)
{
	for (int x = 0; x < out_width; x++) {
		const T *c = v + x * kFactor;
		std::uint32_t s = 0;
		for (int j = 0; j < kFactor; j++)
			s += c[j];
		out[x] = static_cast<float>(s) * scale;
	}
}

/* block_sums_fixed() for the factors of the usual sizes; false for another factor. */
template<typename T>
inline __attribute__((always_inline)) bool block_sums(const T *v, int out_width, int factor,
						       float scale, float *out)
{
	switch (factor) {
	case 1:
		block_sums_fixed<1>(v, out_width, scale, out);
		return true;
	case 2:
		block_sums_fixed<2>(v, out_width, scale, out);
		return true;
	case 3:
		block_sums_fixed<3>(v, out_width, scale, out);
		return true;
	case 4:
		block_sums_fixed<4>(v, out_width, scale, out);
		return true;
	case 6:
		block_sums_fixed<6>(v, out_width, scale, out);
		return true;
	case 8:
		block_sums_fixed<8>(v, out_width, scale, out);
		return true;
	default:
		return false;
	}
}

} /* namespace autoexposure */
