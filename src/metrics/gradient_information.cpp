/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/metrics/gradient_information.h"
#include "autoexposure/metrics/reference_kernels.h"
#include "../vector_clones.h"
#include "avx2.h"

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
	/* Squared Sobel magnitudes below this map to exactly 0 (see make_mapping()). */
	float zero_below;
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
	/* sqrt_poly() is good to a few float ulps: 1e-4 below (4√2 δ)², its
	 * magnitude stays below δ, which map_row() maps to exactly 0. */
	const double edge = params.delta / kInvSobelBound;
	map.zero_below = static_cast<float>(edge * edge * (1.0 - 1e-4));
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

/*
 * Copies the 8-value blocks of @p m2 [0, @p n) (n a multiple of 8) that hold
 * a value not below @p zero_below (or a NaN) to @p dense, in order, and
 * returns how many values it copied. Without a branch: every block is
 * stored, the count only moves on over the kept ones.
 */
#ifdef AE_AVX2_KERNELS
AE_AVX2 int keep_blocks_avx2(const float *m2, int n, float zero_below, float *dense)
{
	const __m256 limit = _mm256_set1_ps(zero_below);
	int k = 0;
	for (int x = 0; x < n; x += 8) {
		const __m256 v = _mm256_loadu_ps(m2 + x);
		/* Not less than (NaN included). */
		const __m256 keep = _mm256_cmp_ps(v, limit, _CMP_NLT_UQ);
		_mm256_storeu_ps(dense + k, v);
		k += (_mm256_movemask_ps(keep) != 0) << 3;
	}
	return k;
}
#endif

int keep_blocks(const float *m2, int n, float zero_below, float *dense)
{
#ifdef AE_AVX2_KERNELS
	if (cpu_has_avx2())
		return keep_blocks_avx2(m2, n, zero_below, dense);
#endif
	int k = 0;
	for (int x = 0; x < n; x += 8) {
		int keep = 0;
		for (int j = 0; j < 8; j++)
			keep |= !(m2[x + j] < zero_below);
		std::memcpy(dense + k, m2 + x, 8 * sizeof(float));
		k += keep << 3;
	}
	return k;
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
	std::vector<float> ring; /* three padded rows of the (powered) image, per image */
	std::vector<float> smooth, diff, magnitude2, dense;
	std::vector<float> log2_image; /* the reference's; else one row */
	std::vector<std::size_t> gammas;
	std::vector<double> sums;
};

Scratch &scratch()
{
	thread_local Scratch s;
	return s;
}

void size_row_buffers(Scratch *s, std::size_t padded)
{
	s->smooth.resize(padded);
	s->diff.resize(padded);
	s->magnitude2.resize(padded);
	s->dense.resize(padded);
}

/* Replicates the border pixels of a padded row (its pixels at out[1 .. width]). */
void pad_row(float *out, int width)
{
	out[0] = out[1];
	out[width + 1] = out[width];
}

/*
 * Calls @p row_done(y, above, centre, below) with the padded rows around
 * every row y of the image whose rows @p fill_row(y, out) writes (the width
 * pixels at out[1 .. width]); rows are kept in a ring of three and borders
 * replicated.
 */
template<typename FillRow, typename RowDone>
void for_each_row(int width, int height, FillRow fill_row, RowDone row_done)
{
	const std::size_t padded = static_cast<std::size_t>(width) + 2;
	Scratch &s = scratch();
	s.ring.resize(3 * padded);
	size_row_buffers(&s, padded);

	auto load = [&](int y) {
		float *r = s.ring.data() + static_cast<std::size_t>(y % 3) * padded;
		fill_row(y, r + 1);
		pad_row(r, width);
		return r;
	};

	float *above = load(0);
	float *centre = above;
	for (int y = 0; y < height; y++) {
		float *below = y + 1 < height ? load(y + 1) : centre;
		row_done(y, above, centre, below);
		above = centre;
		centre = below;
	}
}

bool usable(const cv::Mat &luma01)
{
	return !luma01.empty() && luma01.type() == CV_32FC1 && luma01.dims == 2;
}

template<typename RowDone>
void for_each_row(const cv::Mat &luma01, RowDone row_done)
{
	const int width = luma01.cols;
	for_each_row(
		width, luma01.rows,
		[&](int y, float *out) {
			std::memcpy(out, luma01.ptr<float>(y), sizeof(float) * width);
		},
		row_done);
}

/*
 * Σ m̄ over the Sobel row of the padded rows @p above, @p centre, @p below.
 * The reference maps every pixel. Else only the 8-pixel blocks with a
 * magnitude at δ or above are mapped: the others map to exactly 0 and add
 * nothing to row_sum()'s eight running sums, so leaving them out changes no
 * sum. The kept blocks stay at multiples of 8, the lanes they were summed
 * in; the last width % 8 values are added one by one, as row_sum() does.
 */
double information_row_sum(const float *above, const float *centre, const float *below,
			   int width, const Mapping &map, bool reference)
{
	Scratch &s = scratch();
	float *m2 = s.magnitude2.data();
	sobel_row(above, centre, below, width, s.smooth.data(), s.diff.data(), m2);
	if (reference) {
		map_row(m2, width, map);
		return row_sum(m2, width);
	}
	const int whole = width / 8 * 8;
	const int tail = width - whole;
	float *dense = s.dense.data();
	const int k = keep_blocks(m2, whole, map.zero_below, dense);
	std::memcpy(dense + k, m2 + whole, sizeof(float) * static_cast<std::size_t>(tail));
	map_row(dense, k + tail, map);
	double sum = row_sum(dense, k);
	for (int x = 0; x < tail; x++)
		sum += dense[k + x];
	return sum;
}

/* The reference: log2 of the whole image, then one pass over it per γ. */
void gamma_sums_reference(const cv::Mat &luma01, const std::vector<double> &gammas,
			  const Mapping &map, std::vector<double> *result)
{
	const int width = luma01.cols;
	const int height = luma01.rows;
	std::vector<float> &log2_image = scratch().log2_image;
	log2_image.resize(luma01.total());
	for (int y = 0; y < height; y++)
		log2_row(luma01.ptr<float>(y), width,
			 log2_image.data() + static_cast<std::size_t>(y) * width);

	for (std::size_t i = 0; i < gammas.size(); i++) {
		/* Beyond 100, γ · log2 of a black pixel would overflow exp2_poly()'s int. */
		if (!(gammas[i] > 0.0 && gammas[i] <= 100.0))
			continue;
		const float gamma = static_cast<float>(gammas[i]);
		double sum = 0.0;
		auto done = [&](int, const float *above, const float *centre, const float *below) {
			sum += information_row_sum(above, centre, below, width, map, true);
		};
		auto powered_row = [&](int y, float *out) {
			const float *log2_row = log2_image.data() + static_cast<std::size_t>(y) * width;
			power_row(log2_row, width, gamma, out);
		};
		/* γ 1 reads the image itself: exact, and one exp2 pass less. */
		if (gammas[i] == 1.0)
			for_each_row(luma01, done);
		else
			for_each_row(width, height, powered_row, done);
		(*result)[i] = sum / static_cast<double>(luma01.total());
	}
}

/*
 * The same sums in one pass over the image: each row's log2 once, powered
 * into a ring of three rows per γ, whose Sobel rows follow at once. The
 * same operations on the same values per γ as gamma_sums_reference(), and
 * the rows summed in the same order, so the same sums; the image's log2 is
 * never stored, and the rows stay in the cache at any size.
 */
void gamma_sums(const cv::Mat &luma01, const std::vector<double> &gammas, const Mapping &map,
		std::vector<double> *result)
{
	const int width = luma01.cols;
	const int height = luma01.rows;
	const std::size_t padded = static_cast<std::size_t>(width) + 2;
	Scratch &s = scratch();
	s.gammas.clear();
	for (std::size_t i = 0; i < gammas.size(); i++)
		if (gammas[i] > 0.0 && gammas[i] <= 100.0) /* as the reference */
			s.gammas.push_back(i);
	const std::size_t n = s.gammas.size();
	s.ring.resize(3 * padded * n);
	s.log2_image.resize(static_cast<std::size_t>(width));
	s.sums.assign(n, 0.0);
	size_row_buffers(&s, padded);

	auto slot = [&](std::size_t g, int y) {
		return s.ring.data() + (3 * g + static_cast<std::size_t>(y % 3)) * padded;
	};
	auto load = [&](int y) {
		const float *row = luma01.ptr<float>(y);
		bool logged = false;
		for (std::size_t g = 0; g < n; g++) {
			float *r = slot(g, y);
			const double gamma = gammas[s.gammas[g]];
			if (gamma == 1.0) {
				std::memcpy(r + 1, row, sizeof(float) * width);
			} else {
				if (!logged)
					log2_row(row, width, s.log2_image.data());
				logged = true;
				power_row(s.log2_image.data(), width, static_cast<float>(gamma), r + 1);
			}
			pad_row(r, width);
		}
	};

	load(0);
	for (int y = 0; y < height; y++) {
		if (y + 1 < height)
			load(y + 1);
		for (std::size_t g = 0; g < n; g++) {
			const float *centre = slot(g, y);
			const float *above = y > 0 ? slot(g, y - 1) : centre;
			const float *below = y + 1 < height ? slot(g, y + 1) : centre;
			s.sums[g] += information_row_sum(above, centre, below, width, map, false);
		}
	}
	for (std::size_t g = 0; g < n; g++)
		(*result)[s.gammas[g]] = s.sums[g] / static_cast<double>(luma01.total());
}

} /* namespace */

double gradient_information(const cv::Mat &luma01, const GradientInformationParams &params)
{
	if (!usable(luma01))
		return 0.0;
	const Mapping map = make_mapping(params);
	const bool reference = reference_kernels();
	double sum = 0.0;
	for_each_row(luma01, [&](int, const float *above, const float *centre, const float *below) {
		sum += information_row_sum(above, centre, below, luma01.cols, map, reference);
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
	result_out->assign(gammas.size(), 0.0);
	if (!usable(luma01))
		return;
	/* log2 of the image once; each γ then costs one exp2 per pixel. */
	if (reference_kernels())
		gamma_sums_reference(luma01, gammas, make_mapping(params), result_out);
	else
		gamma_sums(luma01, gammas, make_mapping(params), result_out);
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
	const Mapping map = make_mapping(params);
	Scratch &s = scratch();
	for_each_row(luma01, [&](int y, const float *above, const float *centre, const float *below) {
		float *mbar = s.magnitude2.data();
		sobel_row(above, centre, below, luma01.cols, s.smooth.data(), s.diff.data(), mbar);
		map_row(mbar, luma01.cols, map);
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
