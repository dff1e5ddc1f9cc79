/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/metrics/gradient_information.h"
#include "../vector_clones.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace autoexposure {

namespace {

/*
 * The row kernels are vectorised (see vector_clones.h). No libm call may sit
 * in the loops (errno keeps GCC from vectorising sqrtf/logf), hence the
 * polynomials below, accurate to a few float ulps, and no conditional float
 * expression (GCC does not if-convert those under -ftrapping-math).
 */

/* |g_x|, |g_y| ≤ 4 on a [0,1] image, so 4√2 bounds the Sobel magnitude. */
constexpr float kInvSobelBound = static_cast<float>(0.17677669529663687); /* 1 / (4√2) */

inline float bits_to_float(std::uint32_t b)
{
	float f;
	std::memcpy(&f, &b, sizeof(f));
	return f;
}

inline std::uint32_t float_to_bits(float f)
{
	std::uint32_t b;
	std::memcpy(&b, &f, sizeof(b));
	return b;
}

/*
 * Natural log of a positive normal float: ln x = e ln 2 + 2 atanh(s),
 * s = (y − 1) / (y + 1) for the mantissa y moved into [√½, √2], where the
 * series in s² up to s⁹ is good to float precision (|s| ≤ 0.172). ln 1 is
 * exactly 0.
 */
inline float log_poly(float x)
{
	const std::uint32_t bits = float_to_bits(x);
	int e = static_cast<int>(bits >> 23) - 127;
	float y = bits_to_float((bits & 0x007fffffu) | 0x3f800000u); /* [1, 2) */
	/* Arithmetic, not a select: see the note on the kernels above. */
	const int high = y > 1.41421356f;
	e += high;
	y *= 1.0f - 0.5f * static_cast<float>(high);
	const float t = (y - 1.0f) / (y + 1.0f);
	const float t2 = t * t;
	float p = 2.0f / 9.0f;
	p = p * t2 + 2.0f / 7.0f;
	p = p * t2 + 2.0f / 5.0f;
	p = p * t2 + 2.0f / 3.0f;
	p = p * t2 + 2.0f;
	return p * t + static_cast<float>(e) * 0.693147180559945f;
}

/*
 * 2^x (Cephes exp2f) for x ≤ 127; 0 for x < −127 down to −10⁵. The clamp is
 * on the exponent: clamping x itself lets GCC branch around the polynomial.
 */
inline float exp2_poly(float x)
{
	const float t = x + 0.5f;
	int n = static_cast<int>(t);
	const float truncated = static_cast<float>(n);
	n -= truncated > t; /* floor */
	const float f = x - static_cast<float>(n);
	n = std::min(std::max(n, -127), 127);
	float p = 1.535336188319500e-4f;
	p = p * f + 1.339887440266574e-3f;
	p = p * f + 9.618437357674640e-3f;
	p = p * f + 5.550332471162809e-2f;
	p = p * f + 2.402264791363012e-1f;
	p = p * f + 6.931472028550421e-1f;
	p = p * f + 1.0f;
	/* n = −127 gives a zero scale: 2^x underflows to 0 (p stays finite). */
	return p * bits_to_float(static_cast<std::uint32_t>(n + 127) << 23);
}

/*
 * √x for x ≥ 0 to float precision: Kadlec's bit-trick 1/√x (relative error
 * 6.5e-4), one Newton step on it, then one on √x itself. √0 = 0.
 */
inline float sqrt_poly(float x)
{
	float r = bits_to_float(0x5f1ffff9u - (float_to_bits(x) >> 1));
	r = 0.703952253f * r * (2.38924456f - x * r * r);
	r = r * (1.5f - 0.5f * x * r * r);
	const float m = x * r;
	return m + 0.5f * r * (x - m * m);
}

/* Shim's m̄ = log(λ(m − δ) + 1) / log(λ(1 − δ) + 1) for m ≥ δ, else 0. */
struct Mapping {
	float delta;
	float lambda;
	float inv_norm;
};

Mapping make_mapping(const GradientInformationParams &params)
{
	Mapping map;
	map.delta = static_cast<float>(params.delta);
	map.lambda = static_cast<float>(params.lambda);
	/* Without λ > 0 and δ < 1 the mapping has no range: everything maps to 0. */
	const double norm = std::log(params.lambda * (1.0 - params.delta) + 1.0);
	const bool valid = params.lambda > 0.0 && norm > 0.0 && std::isfinite(norm);
	map.inv_norm = valid ? static_cast<float>(1.0 / norm) : 0.0f;
	if (!valid)
		map.lambda = 0.0f; /* keeps log_poly()'s argument at 1 */
	return map;
}

/*
 * Squared Sobel magnitudes of the @p width pixels of a row from the rows
 * above, at and below it, each padded with one replicated pixel on either
 * side (index 0 and width + 1). The vertical [1 2 1] and [−1 0 1] sums of
 * each column are formed once and shared by the three pixels that use them.
 */
AE_VECTOR_CLONES
void sobel_row(const float *above, const float *centre, const float *below, int width,
	       float *smooth, float *diff, float *magnitude2)
{
	for (int i = 0; i < width + 2; i++) {
		smooth[i] = (above[i] + below[i]) + 2.0f * centre[i];
		diff[i] = below[i] - above[i];
	}
	for (int x = 0; x < width; x++) {
		const float gx = smooth[x + 2] - smooth[x];
		const float gy = (diff[x] + diff[x + 2]) + 2.0f * diff[x + 1];
		magnitude2[x] = gx * gx + gy * gy;
	}
}

/*
 * m̄ from the squared Sobel magnitude, in place. Two loops: fused, the
 * square root and the log need more vector registers than there are.
 */
AE_VECTOR_CLONES
void map_row(float *values, int width, const Mapping &map)
{
	for (int x = 0; x < width; x++)
		values[x] = std::max(sqrt_poly(values[x]) * kInvSobelBound, map.delta);
	/* m < δ became δ, which maps to log_poly(1), exactly 0. */
	for (int x = 0; x < width; x++)
		values[x] = log_poly(map.lambda * (values[x] - map.delta) + 1.0f) * map.inv_norm;
}

/* Eight running sums, so the loop vectorises without reassociating a float sum. */
AE_VECTOR_CLONES
double row_sum(const float *v, int n)
{
	float acc[8] = {};
	int x = 0;
	for (; x + 8 <= n; x += 8)
		for (int j = 0; j < 8; j++)
			acc[j] += v[x + j];
	double s = 0.0;
	for (int j = 0; j < 8; j++)
		s += acc[j];
	for (; x < n; x++)
		s += v[x];
	return s;
}

/* Writes @p value^γ for a row of log2(value) (γ > 0); log2 of 0 is very negative. */
AE_VECTOR_CLONES
void power_row(const float *log2_value, int width, float gamma, float *out)
{
	for (int x = 0; x < width; x++)
		out[x] = exp2_poly(gamma * log2_value[x]);
}

AE_VECTOR_CLONES
void log2_row(const float *value, int width, float *out)
{
	for (int x = 0; x < width; x++) {
		/*
		 * Values below the normal range count as 0: log2 −10⁴ powers to 0
		 * for γ ≥ 0.013. The clamp is on the bits, as in exp2_poly().
		 */
		const std::int32_t bits = static_cast<std::int32_t>(float_to_bits(value[x]));
		const std::int32_t normal = std::max(bits, std::int32_t{0x00800000});
		const int zero = bits < 0x00800000;
		const float l = log_poly(bits_to_float(static_cast<std::uint32_t>(normal))) *
				1.44269504088896341f;
		out[x] = l - static_cast<float>(zero) * 1e4f;
	}
}

/* Per-thread buffers, kept between calls: the working size rarely changes. */
struct Scratch {
	std::vector<float> ring; /* three padded rows of the (powered) image */
	std::vector<float> smooth, diff, mbar;
	std::vector<float> log2_image;
};

Scratch &scratch()
{
	thread_local Scratch s;
	return s;
}

/*
 * Calls @p row_done(y, m̄ row) for every row of the image whose padded rows
 * @p fill_row(y, out) writes (the width pixels at out[1 .. width]); rows are
 * kept in a ring of three and borders replicated.
 */
template<typename FillRow, typename RowDone>
void for_each_information_row(int width, int height, const Mapping &map, FillRow fill_row,
			      RowDone row_done)
{
	const std::size_t padded = static_cast<std::size_t>(width) + 2;
	Scratch &s = scratch();
	s.ring.resize(3 * padded);
	s.smooth.resize(padded);
	s.diff.resize(padded);
	s.mbar.resize(padded);

	auto load = [&](int y) {
		float *r = s.ring.data() + static_cast<std::size_t>(y % 3) * padded;
		fill_row(y, r + 1);
		r[0] = r[1];
		r[width + 1] = r[width];
		return r;
	};

	float *above = load(0);
	float *centre = above;
	for (int y = 0; y < height; y++) {
		float *below = y + 1 < height ? load(y + 1) : centre;
		sobel_row(above, centre, below, width, s.smooth.data(), s.diff.data(), s.mbar.data());
		map_row(s.mbar.data(), width, map);
		row_done(y, s.mbar.data());
		above = centre;
		centre = below;
	}
}

bool usable(const cv::Mat &luma01)
{
	return !luma01.empty() && luma01.type() == CV_32FC1 && luma01.dims == 2;
}

template<typename RowDone>
void for_each_information_row(const cv::Mat &luma01, const Mapping &map, RowDone row_done)
{
	const int width = luma01.cols;
	for_each_information_row(
		width, luma01.rows, map,
		[&](int y, float *out) {
			std::memcpy(out, luma01.ptr<float>(y), sizeof(float) * width);
		},
		row_done);
}

} /* namespace */

double gradient_information(const cv::Mat &luma01, const GradientInformationParams &params)
{
	if (!usable(luma01))
		return 0.0;
	double sum = 0.0;
	for_each_information_row(luma01, make_mapping(params), [&](int, const float *mbar) {
		sum += row_sum(mbar, luma01.cols);
	});
	return sum / static_cast<double>(luma01.total());
}

std::vector<double> gradient_information_gamma(const cv::Mat &luma01,
					       const std::vector<double> &gammas,
					       const GradientInformationParams &params)
{
	std::vector<double> result;
	gradient_information_gamma(luma01, gammas, params, &result);
	return result;
}

void gradient_information_gamma(const cv::Mat &luma01, const std::vector<double> &gammas,
				const GradientInformationParams &params, std::vector<double> *result_out)
{
	std::vector<double> &result = *result_out;
	result.assign(gammas.size(), 0.0);
	if (!usable(luma01))
		return;

	/* log2 of the image once; each γ then costs one exp2 per pixel. */
	const int width = luma01.cols;
	const int height = luma01.rows;
	std::vector<float> &log2_image = scratch().log2_image;
	log2_image.resize(luma01.total());
	for (int y = 0; y < height; y++)
		log2_row(luma01.ptr<float>(y), width,
			 log2_image.data() + static_cast<std::size_t>(y) * width);

	const Mapping map = make_mapping(params);
	for (std::size_t i = 0; i < gammas.size(); i++) {
		/* Beyond 100, γ · log2 of a black pixel would overflow exp2_poly()'s int. */
		if (!(gammas[i] > 0.0 && gammas[i] <= 100.0))
			continue;
		const float gamma = static_cast<float>(gammas[i]);
		double sum = 0.0;
		auto done = [&](int, const float *mbar) { sum += row_sum(mbar, width); };
		auto powered_row = [&](int y, float *out) {
			const float *log2_row = log2_image.data() + static_cast<std::size_t>(y) * width;
			power_row(log2_row, width, gamma, out);
		};
		/* γ 1 reads the image itself: exact, and one exp2 pass less. */
		if (gammas[i] == 1.0)
			for_each_information_row(luma01, map, done);
		else
			for_each_information_row(width, height, map, powered_row, done);
		result[i] = sum / static_cast<double>(luma01.total());
	}
}

std::vector<double> gradient_information_cells(const cv::Mat &luma01, int cols, int rows,
					       const GradientInformationParams &params)
{
	std::vector<double> cells;
	gradient_information_cells(luma01, cols, rows, params, &cells);
	return cells;
}

void gradient_information_cells(const cv::Mat &luma01, int cols, int rows,
				const GradientInformationParams &params, std::vector<double> *out)
{
	std::vector<double> &cells = *out;
	if (cols <= 0 || rows <= 0) {
		cells.clear();
		return;
	}
	cells.assign(static_cast<std::size_t>(cols) * rows, 0.0);
	if (!usable(luma01))
		return;

	/* Cell c spans columns [col_start[c], col_start[c + 1]), rows likewise. */
	auto starts = [](int size, int parts, std::vector<int> *start) {
		start->resize(static_cast<std::size_t>(parts) + 1);
		for (int i = 0; i <= parts; i++)
			(*start)[i] = static_cast<int>(static_cast<long>(size) * i / parts);
	};
	thread_local std::vector<int> col_start, row_start;
	starts(luma01.cols, cols, &col_start);
	starts(luma01.rows, rows, &row_start);

	int r = 0;
	for_each_information_row(luma01, make_mapping(params), [&](int y, const float *mbar) {
		while (y >= row_start[r + 1])
			r++;
		double *row_cells = &cells[static_cast<std::size_t>(r) * cols];
		for (int c = 0; c < cols; c++)
			row_cells[c] += row_sum(mbar + col_start[c], col_start[c + 1] - col_start[c]);
	});

	for (int ri = 0; ri < rows; ri++) {
		for (int c = 0; c < cols; c++) {
			const double pixels = static_cast<double>(row_start[ri + 1] - row_start[ri]) *
					      (col_start[c + 1] - col_start[c]);
			double &v = cells[static_cast<std::size_t>(ri) * cols + c];
			v = pixels > 0.0 ? v / pixels : 0.0;
		}
	}
}

} /* namespace autoexposure */
