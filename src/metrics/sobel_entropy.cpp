/* SPDX-License-Identifier: LGPL-2.1-or-later */
#include "autoexposure/metrics/sobel_entropy.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include <opencv2/core/hal/hal.hpp>

#include "../vector_clones.h"

namespace autoexposure {

namespace {

/* OpenCV's BORDER_REFLECT_101 (cv::Sobel's default): −1 → 1, n → n − 2. */
inline int reflect_101(int i, int n)
{
	if (n == 1)
		return 0;
	return i < 0 ? -i : (i >= n ? 2 * n - 2 - i : i);
}

/*
 * cv::Sobel's separable float passes, in its order of sums so that the
 * values are the same to the bit. The row pass of one input row: the
 * difference d = r[x+1] − r[x−1] (for g_x) and the smoothing
 * s = (r[x−1] + r[x+1]) + 2 r[x] (for g_y), columns @p l and @p r either side.
 */
inline __attribute__((always_inline)) void row_pass_at(const float *row, int l, int x, int r,
							float *d, float *s)
{
	d[x] = row[r] - row[l];
	s[x] = (row[l] + row[r]) + 2.0f * row[x];
}

AE_VECTOR_CLONES
void row_pass(const float *row, int n, float *__restrict__ d, float *__restrict__ s)
{
	row_pass_at(row, reflect_101(-1, n), 0, reflect_101(1, n), d, s);
	for (int x = 1; x < n - 1; x++)
		row_pass_at(row, x - 1, x, x + 1, d, s);
	if (n > 1)
		row_pass_at(row, n - 2, n - 1, reflect_101(n, n), d, s);
}

/* The column pass of one output row from the row passes of the rows above, at and below it. */
AE_VECTOR_CLONES
void column_pass(const float *d_up, const float *d_mid, const float *d_dn, const float *s_up,
		 const float *s_dn, int n, float *__restrict__ gx, float *__restrict__ gy)
{
	for (int x = 0; x < n; x++) {
		gx[x] = (d_up[x] + d_dn[x]) + 2.0f * d_mid[x];
		gy[x] = s_dn[x] - s_up[x];
	}
}

/* Bin indices of one row of magnitudes: floor(m · scale), clipped to @p last. */
AE_VECTOR_CLONES
void bin_row(const float *mag, int n, float scale, float last, std::int32_t *bin)
{
	for (int x = 0; x < n; x++) {
		const float v = mag[x] * scale;
		/* NaN (and negatives, none from a magnitude) go to bin 0. */
		bin[x] = static_cast<std::int32_t>(v > 0.0f ? std::min(v, last) : 0.0f);
	}
}

} /* namespace */

std::vector<double> sobel_gradient_histogram(const cv::Mat &luma01, int bins, double full_scale)
{
	std::vector<double> hist;
	sobel_gradient_histogram(luma01, bins, full_scale, &hist);
	return hist;
}

void sobel_gradient_histogram(const cv::Mat &luma01, int bins, double full_scale,
			      std::vector<double> *histogram)
{
	histogram->clear();
	if (luma01.empty() || luma01.type() != CV_32FC1 || bins < 1 || !(full_scale > 0.0))
		return;
	/*
	 * One pass over the rows: each row's derivatives, magnitudes and bins go
	 * through row buffers that stay in L1, instead of three image-sized
	 * buffers (two cv::Sobel passes and cv::magnitude). The magnitude is
	 * OpenCV's own row kernel, so the histogram is cv::Sobel + cv::magnitude's.
	 */
	const int rows = luma01.rows, cols = luma01.cols;
	const std::size_t w = static_cast<std::size_t>(cols);
	thread_local std::vector<float> buf;
	thread_local std::vector<std::int32_t> bin;
	buf.resize(9 * w);
	bin.resize(w);
	float *gx = buf.data(), *gy = gx + w, *mag = gy + w;
	/* The row passes of the last three input rows, at offset (row % 3) · w:
	 * each input row serves three output rows. */
	float *pass_d = mag + w, *pass_s = pass_d + 3 * w;
	int pass_row[3] = {-1, -1, -1};
	auto pass = [&](int row) {
		const int slot = row % 3;
		const std::size_t at = static_cast<std::size_t>(slot) * w;
		if (pass_row[slot] != row) {
			row_pass(luma01.ptr<float>(row), cols, pass_d + at, pass_s + at);
			pass_row[slot] = row;
		}
		return at;
	};

	/*
	 * Four interleaved histograms: consecutive pixels of a smooth region hit
	 * the same bin, and one counter would serialise on its increments. Most
	 * pixels of a frame are in bin 0 (its flat regions): a run of 8 of them
	 * is counted at once.
	 */
	constexpr int kRun = 8;
	const std::size_t nb = static_cast<std::size_t>(bins);
	thread_local std::vector<std::uint32_t> counts; /* no allocation per frame */
	counts.assign(4 * nb, 0);
	std::uint64_t zeros = 0;
	const float scale = static_cast<float>(bins / full_scale);
	const float last = static_cast<float>(bins - 1);
	for (int y = 0; y < rows; y++) {
		const std::size_t up = pass(reflect_101(y - 1, rows)), mid = pass(y),
				  dn = pass(reflect_101(y + 1, rows));
		column_pass(pass_d + up, pass_d + mid, pass_d + dn, pass_s + up, pass_s + dn, cols,
			    gx, gy);
		cv::hal::magnitude32f(gx, gy, mag, cols);
		bin_row(mag, cols, scale, last, bin.data());
		const std::int32_t *b = bin.data();
		int x = 0;
		for (; x + kRun <= cols; x += kRun) {
			std::int32_t any = 0;
			for (int k = 0; k < kRun; k++)
				any |= b[x + k];
			if (any == 0) {
				zeros += kRun;
				continue;
			}
			for (int k = 0; k < kRun; k += 4) {
				counts[static_cast<std::size_t>(b[x + k])]++;
				counts[nb + static_cast<std::size_t>(b[x + k + 1])]++;
				counts[2 * nb + static_cast<std::size_t>(b[x + k + 2])]++;
				counts[3 * nb + static_cast<std::size_t>(b[x + k + 3])]++;
			}
		}
		for (; x < cols; x++)
			counts[static_cast<std::size_t>(b[x])]++;
	}
	counts[0] += static_cast<std::uint32_t>(zeros);
	const double n = static_cast<double>(luma01.total());
	std::vector<double> &hist = *histogram;
	hist.resize(nb);
	for (std::size_t k = 0; k < nb; k++)
		hist[k] = (counts[k] + counts[nb + k] + counts[2 * nb + k] + counts[3 * nb + k]) / n;
}

double histogram_entropy(const std::vector<double> &histogram)
{
	double h = 0.0;
	for (double p : histogram)
		if (p > 0.0)
			h -= p * std::log2(p);
	return h;
}

double sobel_gradient_entropy(const cv::Mat &luma01, int bins, double full_scale)
{
	return histogram_entropy(sobel_gradient_histogram(luma01, bins, full_scale));
}

double bhattacharyya_coefficient(const std::vector<double> &p, const std::vector<double> &q)
{
	if (p.empty() || p.size() != q.size())
		return 0.0;
	double bc = 0.0;
	for (std::size_t u = 0; u < p.size(); u++)
		if (p[u] > 0.0 && q[u] > 0.0)
			bc += std::sqrt(p[u] * q[u]);
	return bc;
}

} /* namespace autoexposure */
