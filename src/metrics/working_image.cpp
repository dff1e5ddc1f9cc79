/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/metrics/working_image.h"
#include "autoexposure/metrics/reference_kernels.h"
#include "../luma_rows.h"
#include "../vector_clones.h"
#include "block_sums.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace autoexposure {

namespace {

/* Vectorised row kernels: see vector_clones.h. */

struct Counts {
	std::uint64_t saturated = 0;
	std::uint64_t dark = 0;
};

/*
 * Adds one luma row into the column sums @p col and counts its samples
 * ≥ @p hi and ≤ @p lo; samples above @p max (bits beyond the bit depth) count
 * as @p max. The counts go through blocks of the narrowest counter that
 * cannot overflow, so the loop vectorises in byte or word lanes.
 */
template<typename T, typename Acc, typename BlockCount, int kBlock, bool kSum = true>
inline __attribute__((always_inline)) void
accumulate_row(const T *p, int n, T lo, T hi, T max, Acc *col, Counts *counts)
{
	std::uint64_t sat = 0, dark = 0;
	for (int x0 = 0; x0 < n; x0 += kBlock) {
		const int len = std::min(kBlock, n - x0);
		const T *q = p + x0;
		BlockCount block_sat = 0, block_dark = 0;
		for (int x = 0; x < len; x++) {
			const T v = std::min(q[x], max);
			if constexpr (kSum)
				col[x0 + x] = static_cast<Acc>(col[x0 + x] + v);
			block_sat = static_cast<BlockCount>(block_sat + (v >= hi));
			block_dark = static_cast<BlockCount>(block_dark + (v <= lo));
		}
		sat += block_sat;
		dark += block_dark;
	}
	counts->saturated += sat;
	counts->dark += dark;
}

/* Byte counters count at most 255: blocks of 7 whole 32-byte vectors, so that
 * a 640-px row leaves no samples to a scalar remainder loop. */
constexpr int kByteBlock = 224;

/* 8-bit rows into 16-bit column sums: at most 257 rows per output row. */
AE_VECTOR_CLONES
void accumulate(const std::uint8_t *p, int n, unsigned lo, unsigned hi, std::uint16_t *col,
		Counts *counts)
{
	accumulate_row<std::uint8_t, std::uint16_t, std::uint8_t, kByteBlock>(
		p, n, static_cast<std::uint8_t>(lo), static_cast<std::uint8_t>(hi), 255, col, counts);
}

AE_VECTOR_CLONES
void accumulate(const std::uint8_t *p, int n, unsigned lo, unsigned hi, std::uint32_t *col,
		Counts *counts)
{
	accumulate_row<std::uint8_t, std::uint32_t, std::uint8_t, kByteBlock>(
		p, n, static_cast<std::uint8_t>(lo), static_cast<std::uint8_t>(hi), 255, col, counts);
}

/* The counts of an 8-bit row alone, for halve() below. */
AE_VECTOR_CLONES
void count(const std::uint8_t *p, int n, unsigned lo, unsigned hi, Counts *counts)
{
	accumulate_row<std::uint8_t, std::uint16_t, std::uint8_t, kByteBlock, false>(
		p, n, static_cast<std::uint8_t>(lo), static_cast<std::uint8_t>(hi), 255, nullptr,
		counts);
}

/*
 * Factor 2 on 8-bit rows (640×480 to 320 px wide): an output row straight
 * from its two input rows @p a and @p b, without the column sums. The same
 * integer sums times the same float scale as reduce_columns(), so the same
 * values.
 */
AE_VECTOR_CLONES
void halve(const std::uint8_t *a, const std::uint8_t *b, int out_width, float scale, float *out)
{
	for (int x = 0; x < out_width; x++) {
		const std::uint16_t s = static_cast<std::uint16_t>(a[2 * x] + a[2 * x + 1] +
								   b[2 * x] + b[2 * x + 1]);
		out[x] = static_cast<float>(s) * scale;
	}
}

AE_VECTOR_CLONES
void accumulate(const std::uint16_t *p, int n, unsigned lo, unsigned hi, unsigned max,
		std::uint32_t *col, Counts *counts)
{
	accumulate_row<std::uint16_t, std::uint32_t, std::uint16_t, 65535>(
		p, n, static_cast<std::uint16_t>(lo), static_cast<std::uint16_t>(hi),
		static_cast<std::uint16_t>(max), col, counts);
}

template<typename Acc>
inline __attribute__((always_inline)) void
reduce_any(const Acc *col, int out_width, int factor, double scale, float *out)
{
	/* Column sums scaled to [0, 1]. */
	if (block_sums(col, out_width, factor, static_cast<float>(scale), out))
		return;
	for (int x = 0; x < out_width; x++) {
		const Acc *c = col + static_cast<std::ptrdiff_t>(x) * factor;
		std::uint64_t s = 0;
		for (int j = 0; j < factor; j++)
			s += c[j];
		out[x] = static_cast<float>(static_cast<double>(s) * scale);
	}
}

/* Clones are functions, not templates (Clang): one per column sum type. */
AE_VECTOR_CLONES
void reduce_columns(const std::uint16_t *col, int out_width, int factor, double scale, float *out)
{
	reduce_any(col, out_width, factor, scale, out);
}

AE_VECTOR_CLONES
void reduce_columns(const std::uint32_t *col, int out_width, int factor, double scale, float *out)
{
	reduce_any(col, out_width, factor, scale, out);
}

/*
 * One pass over the frame: each output row sums @p factor input rows into
 * column sums, the saturation counts see every input row (also the ones
 * below the last whole block), then factor columns are summed at once.
 */
template<typename Acc, typename AddRow>
void downsample(int luma_width, int luma_height, int factor, double scale, cv::Mat *luma,
		AddRow add_row)
{
	thread_local std::vector<Acc> col;
	col.resize(static_cast<std::size_t>(luma_width));
	for (int oy = 0; oy < luma->rows; oy++) {
		std::fill(col.begin(), col.end(), Acc{0});
		for (int k = 0; k < factor; k++)
			add_row(oy * factor + k, col.data());
		reduce_columns(col.data(), luma->cols, factor, scale, luma->ptr<float>(oy));
	}
	for (int y = luma->rows * factor; y < luma_height; y++)
		add_row(y, col.data());
}

} /* namespace */

bool make_working_image(const ImageView &image, int target_width, WorkingImage *out)
{
	out->saturated_fraction = 0.0;
	out->dark_fraction = 0.0;
	if (!image.valid()) {
		out->luma.release();
		out->source_width = out->source_height = 0;
		return false;
	}

	const int w = image.luma_width();
	const int h = image.luma_height();
	/* The smallest factor f with ⌊w / f⌋ ≤ target_width: rounding
	 * 752 / 320 = 2.35 to 2 gave 376 px, more than at 1280 × 800. */
	int factor = 1;
	if (target_width > 0)
		factor = w / (target_width + 1) + 1;
	factor = std::min({factor, w, h});

	out->source_width = w;
	out->source_height = h;
	out->luma.create(h / factor, w / factor, CV_32FC1);

	const unsigned max = static_cast<unsigned>(image.luma_max());
	/* The thresholds meter() uses, so both report the same clipping. */
	const unsigned hi = static_cast<unsigned>(std::ceil(0.98 * max));
	const unsigned lo = static_cast<unsigned>(std::floor(0.02 * max));
	const double scale = 1.0 / (static_cast<double>(factor) * factor * max);
	Counts counts;

	if (image.format == PixelFormat::Gray8 && factor == 2) {
		const float scale_f = static_cast<float>(scale);
		for (int oy = 0; oy < out->luma.rows; oy++) {
			const std::uint8_t *a = image.row(2 * oy), *b = image.row(2 * oy + 1);
			/* The next two rows are fetched meanwhile: a new frame is not in
			 * the cache, and the count loop waited on its loads. */
			if (2 * oy + 3 < h) {
				const std::uint8_t *next_a = image.row(2 * oy + 2);
				const std::uint8_t *next_b = image.row(2 * oy + 3);
				for (int x = 0; x < w; x += 64) {
					__builtin_prefetch(next_a + x);
					__builtin_prefetch(next_b + x);
				}
			}
			count(a, w, lo, hi, &counts);
			count(b, w, lo, hi, &counts);
			halve(a, b, out->luma.cols, scale_f, out->luma.ptr<float>(oy));
		}
		for (int y = out->luma.rows * 2; y < h; y++)
			count(image.row(y), w, lo, hi, &counts);
	} else if (image.format == PixelFormat::Gray8 && factor <= 257) {
		downsample<std::uint16_t>(w, h, factor, scale, &out->luma,
					  [&](int y, std::uint16_t *col) {
						  accumulate(image.row(y), w, lo, hi, col, &counts);
					  });
	} else if (image.format == PixelFormat::Gray8) {
		downsample<std::uint32_t>(w, h, factor, scale, &out->luma,
					  [&](int y, std::uint32_t *col) {
						  accumulate(image.row(y), w, lo, hi, col, &counts);
					  });
	} else if (image.format == PixelFormat::Gray16 && image.stride_bytes % 2 == 0 &&
		   reinterpret_cast<std::uintptr_t>(image.data) % 2 == 0) {
		/* Aligned 16-bit rows are read in place. */
		downsample<std::uint32_t>(
			w, h, factor, scale, &out->luma, [&](int y, std::uint32_t *col) {
				const auto *p = reinterpret_cast<const std::uint16_t *>(image.row(y));
				accumulate(p, w, lo, hi, max, col, &counts);
			});
	} else if (image.format != PixelFormat::Gray16 && factor <= 257 && !reference_kernels()) {
		/* Packed RGB and Bayer: byte lumas, vectorised, then as GRAY8. */
		thread_local std::vector<std::uint8_t> row8;
		row8.resize(static_cast<std::size_t>(w));
		downsample<std::uint16_t>(w, h, factor, scale, &out->luma,
					  [&](int y, std::uint16_t *col) {
						  luma_row8(image, y, row8.data());
						  accumulate(row8.data(), w, lo, hi, col, &counts);
					  });
	} else {
		thread_local std::vector<std::uint16_t> row;
		row.resize(static_cast<std::size_t>(w));
		downsample<std::uint32_t>(w, h, factor, scale, &out->luma,
					  [&](int y, std::uint32_t *col) {
						  image.luma_row(y, row.data());
						  accumulate(row.data(), w, lo, hi, max, col, &counts);
					  });
	}

	const double pixels = static_cast<double>(w) * h;
	out->saturated_fraction = static_cast<double>(counts.saturated) / pixels;
	out->dark_fraction = static_cast<double>(counts.dark) / pixels;
	return true;
}

} /* namespace autoexposure */
