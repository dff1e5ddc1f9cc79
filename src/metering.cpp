/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/metering.h"
#include "autoexposure/metrics/reference_kernels.h"
#include "autoexposure/text_excerpt.h"
#include "luma_rows.h"
#include "vector_clones.h"

#include <algorithm>
#include <charconv>
#include <cmath>

namespace autoexposure {

bool NormalizedRect::valid(std::string *error) const
{
	const bool finite = std::isfinite(x) && std::isfinite(y) && std::isfinite(width) &&
			    std::isfinite(height);
	const double eps = 1e-9;
	if (!finite || width <= 0.0 || height <= 0.0 || x < 0.0 || y < 0.0 ||
	    x + width > 1.0 + eps || y + height > 1.0 + eps) {
		if (error)
			*error = "a region must lie inside the frame: x, y ≥ 0, width and "
				 "height > 0, x + width ≤ 1, y + height ≤ 1 (got " +
				 to_string() + ")";
		return false;
	}
	return true;
}

bool NormalizedRect::parse(const std::string &text, NormalizedRect *out, std::string *error)
{
	/* from_chars: a decimal point whatever the process locale says. */
	double v[4];
	const char *p = text.data();
	const char *end = text.data() + text.size();
	for (int i = 0; i < 4; i++) {
		while (p < end && *p == ' ')
			p++;
		auto [next, ec] = std::from_chars(p, end, v[i]);
		if (ec != std::errc()) {
			if (error)
				*error = "expected four numbers \"x,y,width,height\", got \"" +
					 text_excerpt(text) + "\"";
			return false;
		}
		p = next;
		while (p < end && *p == ' ')
			p++;
		if (i < 3) {
			if (p == end || *p != ',') {
				if (error)
					*error = "expected four comma-separated numbers "
						 "\"x,y,width,height\", got \"" + text_excerpt(text) + "\"";
				return false;
			}
			p++;
		}
	}
	if (p != end) {
		if (error)
			*error = "trailing characters after \"x,y,width,height\" in \"" +
				 text_excerpt(text) + "\"";
		return false;
	}
	NormalizedRect r{v[0], v[1], v[2], v[3]};
	if (!r.valid(error))
		return false;
	*out = r;
	return true;
}

std::string NormalizedRect::to_string() const
{
	std::string s;
	for (double v : {x, y, width, height}) {
		char buf[32];
		auto [end, ec] = std::to_chars(buf, buf + sizeof(buf), v);
		(void)ec;
		if (!s.empty())
			s += ',';
		s.append(buf, end);
	}
	return s;
}

bool WeightMask::valid(std::string *error) const
{
	if (cols <= 0 || rows <= 0 || weights.size() != static_cast<std::size_t>(cols) * rows) {
		if (error)
			*error = "a weight mask needs cols × rows weights";
		return false;
	}
	double total = 0.0;
	for (float w : weights) {
		if (!std::isfinite(w) || w < 0.0f) {
			if (error)
				*error = "mask weights must be finite and ≥ 0";
			return false;
		}
		total += w;
	}
	if (total <= 0.0) {
		if (error)
			*error = "a weight mask must have some weight";
		return false;
	}
	return true;
}

WeightMask WeightMask::centre_weighted()
{
	WeightMask m;
	m.cols = m.rows = 16;
	m.weights.resize(256);
	for (int r = 0; r < 16; r++) {
		for (int c = 0; c < 16; c++) {
			const double dx = (c + 0.5) / 16.0 - 0.5;
			const double dy = (r + 0.5) / 16.0 - 0.5;
			const double s = 0.25;
			m.weights[r * 16 + c] =
				static_cast<float>(std::exp(-(dx * dx + dy * dy) / (2 * s * s)));
		}
	}
	return m;
}

namespace {

struct CellSums {
	std::uint64_t sum = 0;
	std::uint64_t saturated = 0;
	std::uint64_t dark = 0;
	std::uint64_t count = 0;
};

/*
 * One run of samples into a cell. The inner loops work in blocks whose
 * partial sums fit the narrowest type (a byte count over 255 samples, a
 * 16-bit sum over 255 bytes), so the compiler vectorises them with byte and
 * word lanes instead of widening every sample to 64 bits; on x86-64 an AVX2
 * clone is picked at run time where the CPU has it.
 */

/*
 * Sums @p n samples, each clipped to @p max, and counts those ≥ @p hi and
 * ≤ @p lo. BlockSum and BlockCount are the narrowest types that cannot
 * overflow over kBlock samples; inlined into each clone below.
 */
template<typename T, typename BlockSum, typename BlockCount, int kBlock>
inline __attribute__((always_inline)) void
accumulate_blocks(const T *p, int n, unsigned lo, unsigned hi, unsigned max, CellSums *cell)
{
	const T lo_t = static_cast<T>(lo);
	const T hi_t = static_cast<T>(hi);
	const T max_t = static_cast<T>(max);
	std::uint64_t sum = 0, sat = 0, dark = 0;
	for (int x0 = 0; x0 < n; x0 += kBlock) {
		const int len = std::min(kBlock, n - x0);
		const T *q = p + x0;
		BlockSum block_sum = 0;
		BlockCount block_sat = 0, block_dark = 0;
		for (int x = 0; x < len; x++) {
			const T v = std::min(q[x], max_t);
			block_sum = static_cast<BlockSum>(block_sum + v);
			block_sat = static_cast<BlockCount>(block_sat + (v >= hi_t));
			block_dark = static_cast<BlockCount>(block_dark + (v <= lo_t));
		}
		sum += block_sum;
		sat += block_sat;
		dark += block_dark;
	}
	cell->sum += sum;
	cell->saturated += sat;
	cell->dark += dark;
	cell->count += static_cast<std::uint64_t>(n);
}

/* 255 bytes fit a 16-bit sum and 8-bit counts. */
AE_VECTOR_CLONES
void accumulate(const std::uint8_t *p, int n, unsigned lo, unsigned hi, CellSums *cell)
{
	accumulate_blocks<std::uint8_t, std::uint16_t, std::uint8_t, 255>(p, n, lo, hi, 255, cell);
}

/* 65535 words fit a 32-bit sum and 16-bit counts; samples above @p max (bits
 * beyond the bit depth) count as @p max, never wrap. */
AE_VECTOR_CLONES
void accumulate(const std::uint16_t *p, int n, unsigned lo, unsigned hi, unsigned max,
		CellSums *cell)
{
	accumulate_blocks<std::uint16_t, std::uint32_t, std::uint16_t, 65535>(p, n, lo, hi, max,
									      cell);
}

/* Pixel index range [first, last) whose centres fall in [a, b) of a side of n pixels. */
void pixel_range(double a, double b, int n, int *first, int *last)
{
	*first = std::clamp(static_cast<int>(std::ceil(a * n - 0.5)), 0, n);
	*last = std::clamp(static_cast<int>(std::ceil(b * n - 0.5)), 0, n);
	if (*last <= *first) {
		/* A region thinner than a pixel still meters the pixel it covers. */
		*first = std::clamp(static_cast<int>(std::floor((a + b) * 0.5 * n)), 0, n - 1);
		*last = *first + 1;
	}
}

/*
 * Sums over the luma pixels [x0,x1) × [y0,y1), split into cols × rows cells
 * of (nearly) equal size. The cells are the thread's own, overwritten by the
 * next call: no allocation per frame.
 */
const std::vector<CellSums> &sum_cells(const ImageView &img, int x0, int x1, int y0, int y1,
				       int cols, int rows)
{
	thread_local std::vector<CellSums> cells;
	thread_local std::vector<int> col_start;
	cells.assign(static_cast<std::size_t>(cols) * rows, CellSums{});
	col_start.resize(static_cast<std::size_t>(cols) + 1);
	for (int c = 0; c <= cols; c++)
		col_start[c] = x0 + static_cast<int>((static_cast<long>(x1 - x0) * c) / cols);

	const unsigned max = static_cast<unsigned>(img.luma_max());
	const unsigned hi = static_cast<unsigned>(std::ceil(0.98 * max));
	const unsigned lo = static_cast<unsigned>(std::floor(0.02 * max));

	thread_local std::vector<std::uint16_t> scratch;
	thread_local std::vector<std::uint8_t> scratch8;
	const bool direct8 = img.format == PixelFormat::Gray8;
	/* Aligned 16-bit rows can be read in place. */
	const bool direct16 = img.format == PixelFormat::Gray16 && img.stride_bytes % 2 == 0 &&
			      reinterpret_cast<std::uintptr_t>(img.data) % 2 == 0;
	/* Packed RGB and Bayer lumas are bytes: vectorised rows, summed as GRAY8's.
	 * The reference (and unaligned 16-bit) goes through luma_row(). */
	const bool rows8 = !direct8 && !direct16 && img.format != PixelFormat::Gray16 &&
			   !reference_kernels();
	if (rows8)
		scratch8.resize(static_cast<std::size_t>(img.luma_width()));
	else if (!direct8 && !direct16)
		scratch.resize(static_cast<std::size_t>(img.luma_width()));

	for (int y = y0; y < y1; y++) {
		const int r = static_cast<int>((static_cast<long>(y - y0) * rows) / (y1 - y0));
		CellSums *row_cells = &cells[static_cast<std::size_t>(r) * cols];
		if (direct8) {
			const std::uint8_t *p = img.row(y);
			for (int c = 0; c < cols; c++)
				accumulate(p + col_start[c], col_start[c + 1] - col_start[c], lo, hi,
					   &row_cells[c]);
		} else if (direct16) {
			const auto *p = reinterpret_cast<const std::uint16_t *>(img.row(y));
			for (int c = 0; c < cols; c++)
				accumulate(p + col_start[c], col_start[c + 1] - col_start[c], lo, hi,
					   max, &row_cells[c]);
		} else if (rows8) {
			luma_row8(img, y, scratch8.data());
			for (int c = 0; c < cols; c++)
				accumulate(scratch8.data() + col_start[c],
					   col_start[c + 1] - col_start[c], lo, hi, &row_cells[c]);
		} else {
			img.luma_row(y, scratch.data());
			for (int c = 0; c < cols; c++)
				accumulate(scratch.data() + col_start[c],
					   col_start[c + 1] - col_start[c], lo, hi, max, &row_cells[c]);
		}
	}
	return cells;
}

MeteringResult weigh(const std::vector<CellSums> &cells, const float *weights, unsigned max)
{
	double sum = 0.0, sat = 0.0, dark = 0.0, count = 0.0;
	for (std::size_t i = 0; i < cells.size(); i++) {
		const double w = weights ? weights[i] : 1.0;
		sum += w * static_cast<double>(cells[i].sum);
		sat += w * static_cast<double>(cells[i].saturated);
		dark += w * static_cast<double>(cells[i].dark);
		count += w * static_cast<double>(cells[i].count);
	}
	MeteringResult r;
	if (count <= 0.0)
		return r;
	r.mean = sum / (count * max);
	r.saturated_fraction = sat / count;
	r.dark_fraction = dark / count;
	r.weight = count;
	return r;
}

} /* namespace */

MeteringResult meter(const ImageView &image, const MeteringSpec &spec)
{
	if (!image.valid())
		return {};

	const int w = image.luma_width();
	const int h = image.luma_height();
	const unsigned max = static_cast<unsigned>(image.luma_max());

	switch (spec.mode) {
	case MeteringMode::FullFrame:
		return weigh(sum_cells(image, 0, w, 0, h, 1, 1), nullptr, max);
	case MeteringMode::Rectangle: {
		if (!spec.rect.valid())
			return {};
		int x0, x1, y0, y1;
		pixel_range(spec.rect.x, spec.rect.x + spec.rect.width, w, &x0, &x1);
		pixel_range(spec.rect.y, spec.rect.y + spec.rect.height, h, &y0, &y1);
		return weigh(sum_cells(image, x0, x1, y0, y1, 1, 1), nullptr, max);
	}
	case MeteringMode::CentreWeighted:
	case MeteringMode::Mask: {
		static const WeightMask centre = WeightMask::centre_weighted();
		const WeightMask &m = spec.mode == MeteringMode::Mask ? spec.mask : centre;
		if (!m.valid())
			return {};
		if (m.cols <= w && m.rows <= h)
			return weigh(sum_cells(image, 0, w, 0, h, m.cols, m.rows), m.weights.data(), max);
		/* A mask finer than the image: one cell per pixel, weighted by the
		 * mask cell under the pixel's centre. */
		const int cols = std::min(m.cols, w);
		const int rows = std::min(m.rows, h);
		thread_local std::vector<float> resampled;
		resampled.resize(static_cast<std::size_t>(cols) * rows);
		for (int r = 0; r < rows; r++)
			for (int c = 0; c < cols; c++) {
				const int mr = static_cast<int>((r + 0.5) * m.rows / rows);
				const int mc = static_cast<int>((c + 0.5) * m.cols / cols);
				resampled[static_cast<std::size_t>(r) * cols + c] =
					m.weights[static_cast<std::size_t>(mr) * m.cols + mc];
			}
		return weigh(sum_cells(image, 0, w, 0, h, cols, rows), resampled.data(), max);
	}
	}
	return {};
}

} /* namespace autoexposure */
