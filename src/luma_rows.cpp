/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "luma_rows.h"
#include "metrics/avx2.h"
#include "pixel_layout.h"
#include "vector_clones.h"

namespace autoexposure {

namespace {

/* BT.601 luma in 8-bit fixed point, as ImageView::luma_row(): the sum is at
 * most 255 · 256 + 128, so 16 bits hold it. */
inline std::uint8_t luma(unsigned r, unsigned g, unsigned b)
{
	return static_cast<std::uint8_t>((77 * r + 150 * g + 29 * b + 128) >> 8);
}

void rgb_row_scalar(const std::uint8_t *p, int first, int n, int bpp, int r, int g, int b,
		    std::uint8_t *out)
{
	for (int x = first; x < n; x++) {
		const std::uint8_t *q = p + static_cast<std::ptrdiff_t>(bpp) * x;
		out[x] = luma(q[r], q[g], q[b]);
	}
}

#ifdef AE_AVX2_KERNELS
/*
 * Each pixel's bytes rearranged to B G R G and multiplied pairwise by
 * 29 99 77 51 (_mm256_maddubs_epi16 takes signed byte weights, ≤ 127, so
 * G's 150 is split in two): 29 B + 99 G and 77 R + 51 G are each at most
 * 255 · 128, inside its signed 16-bit result, and their sum, the luma
 * before the shift, fits 16 unsigned bits.
 */
AE_AVX2 inline __m256i pair_weights()
{
	return _mm256_set1_epi32(29 | 99 << 8 | 77 << 16 | 51 << 24);
}

/* The shuffle picking B G R G of each pixel in a 128-bit lane of pixels @p bpp apart. */
AE_AVX2 inline __m256i pixel_shuffle(int bpp, int r, int g, int b)
{
	alignas(32) std::int8_t s[32];
	for (int i = 0; i < 32; i++) {
		const int pixel = (i & 15) / 4;
		const int pick[4] = {b, g, r, g};
		s[i] = static_cast<std::int8_t>(pixel * bpp + pick[i % 4]);
	}
	return _mm256_load_si256(reinterpret_cast<const __m256i *>(s));
}

/*
 * 32 lumas from four vectors of 8 shuffled pixels each: pair sums added,
 * rounded and shifted, packed to bytes and put back in pixel order
 * (hadd and packus interleave the 128-bit lanes).
 */
AE_AVX2 inline __m256i lumas32(__m256i v0, __m256i v1, __m256i v2, __m256i v3)
{
	const __m256i w = pair_weights();
	const __m256i round = _mm256_set1_epi16(128);
	v0 = _mm256_maddubs_epi16(v0, w);
	v1 = _mm256_maddubs_epi16(v1, w);
	v2 = _mm256_maddubs_epi16(v2, w);
	v3 = _mm256_maddubs_epi16(v3, w);
	const __m256i a = _mm256_srli_epi16(_mm256_add_epi16(_mm256_hadd_epi16(v0, v1), round), 8);
	const __m256i b = _mm256_srli_epi16(_mm256_add_epi16(_mm256_hadd_epi16(v2, v3), round), 8);
	return _mm256_permutevar8x32_epi32(_mm256_packus_epi16(a, b),
					   _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7));
}

/* 8 pixels of 4 bytes, shuffled. */
AE_AVX2 inline __m256i load_rgbx(const std::uint8_t *q, __m256i shuffle)
{
	return _mm256_shuffle_epi8(_mm256_loadu_si256(reinterpret_cast<const __m256i *>(q)),
				   shuffle);
}

/* 8 pixels of 3 bytes, 4 to a lane, shuffled: 16 bytes read for 12 in each lane. */
AE_AVX2 inline __m256i load_rgb(const std::uint8_t *q, __m256i shuffle)
{
	const __m256i v = _mm256_inserti128_si256(
		_mm256_castsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i *>(q))),
		_mm_loadu_si128(reinterpret_cast<const __m128i *>(q + 12)), 1);
	return _mm256_shuffle_epi8(v, shuffle);
}

/* 4-byte pixels: 8 per vector. Returns the pixels done, a multiple of 32. */
AE_AVX2 int rgbx_row_avx2(const std::uint8_t *p, int n, int r, int g, int b, std::uint8_t *out)
{
	const __m256i shuffle = pixel_shuffle(4, r, g, b);
	int x = 0;
	for (; x + 32 <= n; x += 32) {
		const std::uint8_t *q = p + 4 * static_cast<std::ptrdiff_t>(x);
		_mm256_storeu_si256(reinterpret_cast<__m256i *>(out + x),
				    lumas32(load_rgbx(q, shuffle), load_rgbx(q + 32, shuffle),
					    load_rgbx(q + 64, shuffle), load_rgbx(q + 96, shuffle)));
	}
	return x;
}

/*
 * 3-byte pixels: 4 to a 128-bit lane, each lane loaded from the pixel it
 * starts at (16 bytes for 12). The last load reads 4 bytes past the 32nd
 * pixel, so the loop stops while those are still in the row.
 */
AE_AVX2 int rgb_row_avx2(const std::uint8_t *p, int n, int r, int g, int b, std::uint8_t *out)
{
	const __m256i shuffle = pixel_shuffle(3, r, g, b);
	int x = 0;
	for (; x + 34 <= n; x += 32) {
		const std::uint8_t *q = p + 3 * static_cast<std::ptrdiff_t>(x);
		_mm256_storeu_si256(reinterpret_cast<__m256i *>(out + x),
				    lumas32(load_rgb(q, shuffle), load_rgb(q + 24, shuffle),
					    load_rgb(q + 48, shuffle), load_rgb(q + 72, shuffle)));
	}
	return x;
}
#endif

/* The mean of each 2×2 cell, rounded: at most 4 · 255 + 2, 16 bits. */
AE_VECTOR_CLONES
void bayer_row(const std::uint8_t *a, const std::uint8_t *b, int n, std::uint8_t *out)
{
	for (int x = 0; x < n; x++)
		out[x] = static_cast<std::uint8_t>(
			static_cast<std::uint16_t>(a[2 * x] + a[2 * x + 1] + b[2 * x] + b[2 * x + 1] + 2) >>
			2);
}

} /* namespace */

bool luma_row8(const ImageView &view, int y, std::uint8_t *out)
{
	if (view.format == PixelFormat::Gray8 || view.format == PixelFormat::Gray16)
		return false;
	const int n = view.luma_width();
	if (view.format == PixelFormat::Bayer8) {
		bayer_row(view.row(2 * y), view.row(2 * y + 1), n, out);
		return true;
	}
	int r, g, b;
	rgb_offsets(view.format, &r, &g, &b);
	const int bpp = bytes_per_pixel(view.format);
	const std::uint8_t *p = view.row(y);
	int done = 0;
#ifdef AE_AVX2_KERNELS
	if (cpu_has_avx2())
		done = bpp == 4 ? rgbx_row_avx2(p, n, r, g, b, out) : rgb_row_avx2(p, n, r, g, b, out);
#endif
	rgb_row_scalar(p, done, n, bpp, r, g, b, out);
	return true;
}

} /* namespace autoexposure */
